cmake_minimum_required(VERSION 3.25)
# Fails when an ELF links an allocator or exception machinery (DESIGN.md: the link-time
# check is the proof that the cores do not use the heap).
#   cmake -DNM=arm-none-eabi-nm -DELF=x.elf -P check_no_heap.cmake
set(forbidden
    malloc _malloc_r free _free_r calloc _calloc_r realloc _realloc_r memalign _memalign_r
    _sbrk _sbrk_r sbrk
    _Znwj _Znaj _Znwm _Znam _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZdlPvm _ZdaPvm _ZnwjRKSt9nothrow_t
    __cxa_allocate_exception __cxa_throw __cxa_begin_catch __cxa_end_catch __cxa_rethrow
    __gxx_personality_v0 _Unwind_Resume __cxa_get_exception_ptr)
execute_process(COMMAND ${NM} ${ELF} OUTPUT_VARIABLE syms RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "nm failed on ${ELF}")
endif()
string(REPLACE "\n" ";" lines "${syms}")
set(found "")
foreach(line IN LISTS lines)
  string(REGEX MATCH "[^ \t]+$" sym "${line}")
  if(sym IN_LIST forbidden)
    list(APPEND found ${sym})
  endif()
endforeach()
if(found)
  list(REMOVE_DUPLICATES found)
  string(REPLACE ";" " " found "${found}")
  message(STATUS "forbidden symbols in ${ELF}: ${found}")
  message(FATAL_ERROR "no-heap check FAILED")
endif()
message(STATUS "no-heap check passed: ${ELF}")
