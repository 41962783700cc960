add_library(sim_hil_support STATIC run_support.cpp)
target_include_directories(sim_hil_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sim_hil_support PUBLIC sim_common fw_warnings)
target_compile_definitions(sim_hil_support PRIVATE SIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SIM_PYTHON="${FW_PYTHON}")
# --bus vcan:IF|vm|auto (sim_host/can)
if(TARGET sim_can_hil)
  target_link_libraries(sim_hil_support PUBLIC sim_can_hil)
  target_compile_definitions(sim_hil_support PRIVATE SIM_HAS_CAN)
endif()

add_executable(hil main.cpp)
target_link_libraries(hil PRIVATE sim_hil_support ${SIM_SCENARIO_LIBS} fw_warnings)
if(TARGET sim_can_hil)
  target_compile_definitions(hil PRIVATE SIM_HAS_CAN)  # --fault specs are checked by sim::can::FaultSpec
endif()
foreach(sys IN LISTS FW_ALL_SYSTEMS)
  if(TARGET sim_scen_${sys})
    string(TOUPPER ${sys} _SYS)
    target_compile_definitions(hil PRIVATE SIM_HAS_${_SYS})
  endif()
endforeach()

if(TARGET can_hil)
  add_dependencies(hil can_hil)  # hil --bus vcan|vm|auto starts can_hil
endif()

# The main job: every scenario, summary table (the `demo` workflow runs this test).
add_test(NAME demo_all_scenarios COMMAND hil demo --out ${PROJECT_BINARY_DIR}/demo --bus auto)
set_tests_properties(demo_all_scenarios PROPERTIES LABELS "demo" TIMEOUT 1800)
