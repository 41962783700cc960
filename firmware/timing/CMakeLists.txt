add_library(fw_timing INTERFACE)
target_include_directories(fw_timing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fw_timing INTERFACE fw_core)
