# Robot arm node (header-only): fw/app/robot_node.hpp.
add_library(fw_app_robot INTERFACE)
target_link_libraries(fw_app_robot INTERFACE fw_app fw_control_robot hal_if)
