# Robot target tests (QEMU): float controllers in a closed loop vs host-computed numbers.
fw_add_target_test(robot_target_test SOURCES robot_target_test.cpp LIBS fw_control_robot)
target_include_directories(robot_target_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The node image links (no heap) for the board: the float node on fake devices.
fw_add_image(robot_node_image SOURCES robot_node_image.cpp LIBS fw_app_robot)
add_test(NAME robot_node_image@${FW_BOARD}
         COMMAND ${PROJECT_SOURCE_DIR}/toolchain/qemu-run.sh ${FW_BOARD} $<TARGET_FILE:robot_node_image>)
set_tests_properties(robot_node_image@${FW_BOARD} PROPERTIES LABELS "target;qemu;${FW_BOARD}" TIMEOUT 600)
