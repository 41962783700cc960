# Timing statistics (dual: host GoogleTest + QEMU), counting scalar (host).
fw_add_dual_test(timing_stats_test SOURCES stats_test.cpp LIBS fw_timing)
if(NOT FW_TARGET)
  fw_add_host_test(counting_scalar_test SOURCES counting_scalar_test.cpp LIBS fw_core)
endif()
if(NOT FW_TARGET)
  fw_add_host_test(timing_json_test SOURCES timing_json_test.cpp LIBS fw_app sim_common)
endif()
