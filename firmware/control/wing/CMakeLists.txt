# Wing section with trailing-edge flap (thesis ch. 3): output-feedback model, K-filters,
# adaptive backstepping, flap actuator extension. Scalar-generic headers; on the host the
# controller is compiled once per scalar in src/instances.cpp (fw/core/core_instances.hpp).
if(FW_TARGET)
  add_library(fw_control_wing INTERFACE)
  target_include_directories(fw_control_wing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fw_control_wing INTERFACE fw_core)
else()
  add_library(fw_control_wing STATIC src/instances.cpp)
  target_include_directories(fw_control_wing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fw_control_wing PUBLIC fw_core PRIVATE fw_warnings)
endif()
