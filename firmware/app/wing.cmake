# Wing node (included by firmware/app/CMakeLists.txt when FW_SYSTEMS has wing).
add_library(fw_app_wing INTERFACE)
target_link_libraries(fw_app_wing INTERFACE fw_app fw_control_wing)
