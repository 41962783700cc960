# Board support for the QEMU mps2 boards: startup, vector table, semihosting.
add_library(hal_board STATIC ${PROJECT_SOURCE_DIR}/toolchain/startup/startup.cpp)
target_include_directories(hal_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hal_board PUBLIC hal_if PRIVATE fw_warnings)
