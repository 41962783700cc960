# Robot arm controllers (thesis chapter 2): header-only, scalar-generic.
add_library(fw_control_robot INTERFACE)
target_include_directories(fw_control_robot INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fw_control_robot INTERFACE fw_core)
