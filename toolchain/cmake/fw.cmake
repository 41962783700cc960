# Project-wide compile settings and helper functions.

# Warnings for everything we compile.
set(FW_WARNINGS -Wall -Wextra -Wconversion -Wsign-conversion -Wshadow -Wnon-virtual-dtor
    -Wno-psabi)
if(FW_TARGET)
  list(APPEND FW_WARNINGS -Wdouble-promotion)
endif()
if(FW_WERROR)
  list(APPEND FW_WARNINGS -Werror)
endif()

add_library(fw_warnings INTERFACE)
target_compile_options(fw_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:${FW_WARNINGS}>)

# A controller core (firmware/control/<sys>): scalar-generic headers in include/. On the target an
# INTERFACE library, the node's unit compiles the core inline; on the host a static library of
# its instantiations for the host's scalars, src/instances.cpp (fw/core/core_instances.hpp).
function(fw_add_core name)
  if(FW_TARGET)
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${name} INTERFACE fw_core)
  else()
    add_library(${name} STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/instances.cpp)
    target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${name} PUBLIC fw_core PRIVATE fw_warnings)
  endif()
endfunction()

# Eigen configuration shared by everything (see firmware/core/include/fw/core/eigen.hpp).
add_library(fw_eigen INTERFACE)
target_link_libraries(fw_eigen INTERFACE Eigen3::Eigen)
target_compile_definitions(fw_eigen INTERFACE EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=10000
                                              EIGEN_DONT_PARALLELIZE)
if(FW_TARGET)
  target_compile_definitions(fw_eigen INTERFACE EIGEN_NO_MALLOC EIGEN_MAX_STATIC_ALIGN_BYTES=0
                                                EIGEN_NO_IO EIGEN_NO_DEBUG)
else()
  target_compile_definitions(fw_eigen INTERFACE EIGEN_RUNTIME_NO_MALLOC)
endif()
# Eigen is a system header: its own warnings are not ours.
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(fw_eigen SYSTEM INTERFACE ${_eigen_inc})

if(NOT FW_TARGET AND FW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# fw_system_enabled(<sys> <outvar>)
function(fw_system_enabled sys out)
  if(sys IN_LIST FW_SYSTEMS)
    set(${out} ON PARENT_SCOPE)
  else()
    set(${out} OFF PARENT_SCOPE)
  endif()
endfunction()

# ---------------------------------------------------------------------------------------
# Target images
# ---------------------------------------------------------------------------------------
# fw_add_image(<name> SOURCES ... LIBS ... [TEST])
#   Builds <name>.elf and its flash-style outputs: .bin, .hex, .map, <name>.size.txt
#   (arm-none-eabi-size), <name>.stack.txt (worst stack path from -fcallgraph-info, with
#   -fstack-usage .su files beside the objects), and runs the no-heap symbol check after linking (a failure fails
#   the build). Node images are linked against the realistic MCU budget (1 MiB flash,
#   192 KiB RAM); TEST images against the board's full memories.
function(fw_add_image name)
  cmake_parse_arguments(I "TEST;NO_HEAP_CHECK" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${I_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE ${I_LIBS} hal_board fw_warnings)
  if(I_TEST)
    set(FLASH_KB 4096)
    set(RAM_KB 4096)
    set(STACK_KB 64)
  else()
    set(FLASH_KB 1024)
    set(RAM_KB 192)
    set(STACK_KB 16)
  endif()
  set(_ld ${CMAKE_CURRENT_BINARY_DIR}/${name}.ld)
  configure_file(${PROJECT_SOURCE_DIR}/toolchain/ld/mps2.ld.in ${_ld} @ONLY)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/${name})
  target_link_options(${name} PRIVATE -T${_ld} -Wl,-Map=${_out}.map -Wl,--print-memory-usage)
  set_target_properties(${name} PROPERTIES LINK_DEPENDS ${_ld})
  set(_post
      COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${name}> ${_out}.bin
      COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${name}> ${_out}.hex
      COMMAND ${CMAKE_COMMAND} -DSIZE=${CMAKE_SIZE} -DELF=$<TARGET_FILE:${name}> -DOUT=${_out}.size.txt
              -P ${PROJECT_SOURCE_DIR}/toolchain/cmake/size_report.cmake)
  list(APPEND _post COMMAND ${FW_PYTHON} ${PROJECT_SOURCE_DIR}/toolchain/stack_report.py $<TARGET_FILE:${name}>
       ${CMAKE_NM} ${_out}.stack.txt ${_out}.map ${CMAKE_CURRENT_BINARY_DIR})
  if(NOT I_NO_HEAP_CHECK)
    list(APPEND _post COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:${name}>
         -P ${PROJECT_SOURCE_DIR}/toolchain/cmake/check_no_heap.cmake)
  endif()
  add_custom_command(TARGET ${name} POST_BUILD ${_post} VERBATIM)
endfunction()

# Target test: an image of the sources + the mini test runner, run under QEMU by CTest.
function(fw_add_target_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  fw_add_image(${name} TEST SOURCES ${T_SOURCES} ${PROJECT_SOURCE_DIR}/tests/common/mini_runner.cpp
               ${PROJECT_SOURCE_DIR}/tests/common/mini_io_semihost.cpp LIBS ${T_LIBS} fwtest_if)
  target_compile_definitions(${name} PRIVATE FWTEST_TARGET)
  add_test(NAME ${name}@${FW_BOARD}
           COMMAND ${PROJECT_SOURCE_DIR}/toolchain/qemu-run.sh ${FW_BOARD} $<TARGET_FILE:${name}>)
  set_tests_properties(${name}@${FW_BOARD} PROPERTIES LABELS "target;qemu;${FW_BOARD};${T_LABELS}" TIMEOUT 600)
endfunction()

# Host GoogleTest.
function(fw_add_host_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} fwtest_if GTest::gtest GTest::gtest_main fw_warnings)
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "host;${T_LABELS}" TIMEOUT ${T_TIMEOUT}
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# The same test source on host (GoogleTest) and on the target board (QEMU).
function(fw_add_dual_test name)
  if(FW_TARGET)
    fw_add_target_test(${name} ${ARGN})
  else()
    fw_add_host_test(${name} ${ARGN})
  endif()
endfunction()
