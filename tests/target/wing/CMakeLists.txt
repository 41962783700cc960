# Float controller step test under QEMU (cortex-m4f): same inputs as the host reference.
fw_add_target_test(wing_target_test SOURCES wing_target_test.cpp LIBS fw_control_wing fw_timing)
target_include_directories(wing_target_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The node image links (no heap) for the board: the float node on in-image devices.
fw_add_image(wing_node_image SOURCES wing_node_image.cpp LIBS fw_app_wing)
add_test(NAME wing_node_image@${FW_BOARD}
         COMMAND ${PROJECT_SOURCE_DIR}/toolchain/qemu-run.sh ${FW_BOARD} $<TARGET_FILE:wing_node_image>)
set_tests_properties(wing_node_image@${FW_BOARD} PROPERTIES LABELS "target;qemu;${FW_BOARD}" TIMEOUT 600)

# The fixed-point node (fw::WingFixed, Q15.16) on the FPU-less Cortex-M3: flash/RAM and the same
# closed loop on in-image devices (docs/fixed/wing.md).
if(FW_BOARD STREQUAL "mps2-an385")
  fw_add_image(wing_fixed_node_image SOURCES wing_node_image.cpp LIBS fw_app_wing)
  target_compile_definitions(wing_fixed_node_image PRIVATE WING_IMAGE_SCALAR=fw::WingFixed)
  add_test(NAME wing_fixed_node_image@${FW_BOARD}
           COMMAND ${PROJECT_SOURCE_DIR}/toolchain/qemu-run.sh ${FW_BOARD} $<TARGET_FILE:wing_fixed_node_image>)
  set_tests_properties(wing_fixed_node_image@${FW_BOARD} PROPERTIES LABELS "target;qemu;${FW_BOARD}" TIMEOUT 600)
endif()
