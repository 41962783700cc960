# Host tools of the target replay: timing_record. Built by the host presets, and by
# the target presets as an ExternalProject (tests/target/common/CMakeLists.txt) so that the
# Cortex-M build can generate its replay recordings at build time.
set(_rec_sources record_main.cpp fixture_record.cpp)
set(_rec_libs sim_common fw_app fw_timing fw_core hal_if hal_can)
foreach(sys IN LISTS FW_ALL_SYSTEMS)
  if(TARGET sim_scen_${sys} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sys}_record.cpp)
    list(APPEND _rec_sources ${sys}_record.cpp)
    list(APPEND _rec_libs sim_scen_${sys})
    string(TOUPPER ${sys} _SYS)
    list(APPEND _rec_defs SIM_TIMING_HAS_${_SYS})
  endif()
endforeach()
list(REMOVE_ITEM _rec_sources record_main.cpp)
add_library(sim_timing_record STATIC ${_rec_sources})
target_include_directories(sim_timing_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sim_timing_record PUBLIC ${_rec_libs} PRIVATE fw_warnings)
target_compile_definitions(sim_timing_record PUBLIC ${_rec_defs})
add_executable(timing_record record_main.cpp)
target_link_libraries(timing_record PRIVATE sim_timing_record fw_warnings)

# 1 kHz clock_nanosleep loop jitter next to cyclictest (reported, never gated).
add_executable(timing_jitter jitter_main.cpp)
target_link_libraries(timing_jitter PRIVATE fw_timing sim_common fw_warnings)
