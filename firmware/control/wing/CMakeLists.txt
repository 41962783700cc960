# Wing section with trailing-edge flap (thesis ch. 3): output-feedback model, K-filters,
# adaptive backstepping, flap actuator extension. Header-only, scalar-generic.
add_library(fw_control_wing INTERFACE)
target_include_directories(fw_control_wing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fw_control_wing INTERFACE fw_core)
