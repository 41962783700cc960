# Timing statistics (dual: host GoogleTest + QEMU), counting scalar (host).
fw_add_dual_test(timing_stats_test SOURCES stats_test.cpp LIBS fw_timing)
