# Host-only: plants (double), scenarios with in-process HAL backends, the hil runner.
add_library(sim_common INTERFACE)
target_include_directories(sim_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common/include
                                                     ${PROJECT_SOURCE_DIR}/hal/linux/include)
target_link_libraries(sim_common INTERFACE fw_core)

set(SIM_SCENARIO_LIBS "")
foreach(sys IN LISTS FW_ALL_SYSTEMS)
  fw_system_enabled(${sys} _on)
  if(_on AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plants/${sys}/CMakeLists.txt)
    add_subdirectory(plants/${sys})
  endif()
  if(_on AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/${sys}/CMakeLists.txt)
    add_subdirectory(scenarios/${sys})
    list(APPEND SIM_SCENARIO_LIBS sim_scen_${sys})
  endif()
endforeach()

# CAN host-in-the-loop: plant/firmware node executables, vcan/VM orchestration.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/can/CMakeLists.txt)
  add_subdirectory(can)
endif()

add_subdirectory(hil)
# Replay recordings are produced by the plain host/target builds; not needed under sanitizers.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/timing/CMakeLists.txt AND NOT FW_SANITIZE)
  add_subdirectory(timing)  # timing_record (target replay recordings)
endif()
