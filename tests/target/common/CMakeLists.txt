# Target-only timing tests and the target replay (issue 7). Run under QEMU by CTest.
if(FW_TARGET)
  fw_add_target_test(systick_calibration_test SOURCES systick_calibration_test.cpp
                     LIBS fw_timing hal_board LABELS timing)
endif()
