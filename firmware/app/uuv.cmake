# UUV node (thesis chapter 4): navigation sensor -> RobustTracking::step -> thrusters.
add_library(fw_app_uuv INTERFACE)
target_link_libraries(fw_app_uuv INTERFACE fw_app fw_control_uuv)
