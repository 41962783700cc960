# Fixed-point scalar (issue 8): dual tests, GoogleTest on host and the same source under QEMU
# on the target board (mps2-an385 = Cortex-M3 without FPU is the one that matters).
fw_add_dual_test(fixed_test SOURCES fixed_test.cpp LIBS fw_core)
