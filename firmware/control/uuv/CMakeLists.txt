# UUV robust position tracking (thesis chapter 4): header-only, scalar-generic.
add_library(fw_control_uuv INTERFACE)
target_include_directories(fw_control_uuv INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fw_control_uuv INTERFACE fw_core)
