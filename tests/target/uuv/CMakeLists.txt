# UUV target test (QEMU mps2-an386, Cortex-M4F): the float node steps the recorded navigation
# messages of the thesis run and is compared with the host's float/double outputs
# (uuv_reference.hpp, kept current by the host test uuv_target_reference_test).
fw_add_target_test(uuv_target_test SOURCES uuv_target_test.cpp LIBS fw_app_uuv)
target_include_directories(uuv_target_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Same single-precision arithmetic as the host (x86-64 without -march has no FMA).
target_compile_options(uuv_target_test PRIVATE -ffp-contract=off)

# The node image links (no heap) on the MCU budget and runs 1600 periods of recorded messages.
fw_add_image(uuv_node_image SOURCES uuv_node_image.cpp LIBS fw_app_uuv)
target_include_directories(uuv_node_image PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME uuv_node_image@${FW_BOARD}
         COMMAND ${PROJECT_SOURCE_DIR}/toolchain/qemu-run.sh ${FW_BOARD} $<TARGET_FILE:uuv_node_image>)
set_tests_properties(uuv_node_image@${FW_BOARD} PROPERTIES LABELS "target;qemu;${FW_BOARD}" TIMEOUT 600)

# The same node in fixed point on the FPU-less Cortex-M3: flash/RAM of the fixed node.
if(FW_BOARD STREQUAL "mps2-an385")
  fw_add_image(uuv_fixed_node_image SOURCES uuv_node_image.cpp LIBS fw_app_uuv)
  target_include_directories(uuv_fixed_node_image PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${PROJECT_SOURCE_DIR}/tests/unit/fixed)
  target_compile_definitions(uuv_fixed_node_image PRIVATE UUV_IMAGE_SCALAR=fw::UuvFixed UUV_IMAGE_TRACK)
  add_test(NAME uuv_fixed_node_image@${FW_BOARD}
           COMMAND ${PROJECT_SOURCE_DIR}/toolchain/qemu-run.sh ${FW_BOARD} $<TARGET_FILE:uuv_fixed_node_image>)
  set_tests_properties(uuv_fixed_node_image@${FW_BOARD} PROPERTIES LABELS "target;qemu;${FW_BOARD}" TIMEOUT 600)
endif()
