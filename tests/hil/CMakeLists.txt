# Host-in-the-loop over real SocketCAN: native vcan when the kernel has it, else the
# VM (sim_host/vm). Label "hil"; one VM boot runs the whole suite (tests/hil/hil_suite.py).
# Not under sanitizers: the VM needs the statically linked can_hil (ASan cannot link -static).
if(NOT FW_TARGET AND NOT FW_SANITIZE AND TARGET can_hil AND TARGET hil)
  add_test(NAME hil_can_suite
           COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hil_suite.py ${PROJECT_BINARY_DIR}
                   ${PROJECT_BINARY_DIR}/hil_can_suite --bus auto)
  set_tests_properties(hil_can_suite PROPERTIES LABELS "hil" TIMEOUT 2700 FIXTURES_SETUP hil_suite_out)
  # The suite's checks can fail: a copy of its outputs broken as faulty nodes would break them
  # (a command 1 LSB off, a column lost, a missing trace, a torque while safe; a node-kill run
  # that exits 0, a late rejoin, an unsafe tick after a plant kill) must be reported.
  add_test(NAME hil_suite_bites
           COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hil_suite.py ${PROJECT_BINARY_DIR}
                   ${PROJECT_BINARY_DIR}/hil_can_suite --bites)
  set_tests_properties(hil_suite_bites PROPERTIES LABELS "hil" TIMEOUT 600 FIXTURES_REQUIRED hil_suite_out)
  # The spinning receive waits (--wait spin) on a VM with two vCPUs, which the suite's one-vCPU
  # VM does not use: the traces must equal the in-process ones and every side must have spun.
  add_test(NAME hil_vm_spin
           COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hil_suite.py ${PROJECT_BINARY_DIR}
                   ${PROJECT_BINARY_DIR}/hil_vm_spin --spin)
  set_tests_properties(hil_vm_spin PROPERTIES LABELS "hil" TIMEOUT 1200)
endif()

# Processor in the loop: the flash images of the cortex-m4f (float) and cortex-m3 (fixed point)
# trees close the loop over the kernel's slcan in the CAN VM, held against the in-process runs
# (tests/hil/pil_suite.py). The images exist when the board trees are built: in the ci
# superbuild, which builds them before any test runs.
if(NOT FW_TARGET AND NOT FW_SANITIZE AND FW_CI_SUPERBUILD AND TARGET can_hil AND TARGET hil)
  add_test(NAME pil_suite
           COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/pil_suite.py ${PROJECT_BINARY_DIR}
                   ${PROJECT_BINARY_DIR}/pil_suite
                   --runs robot-vfc:float:2,robot-vfc:fixed:2,wing-u20:float:2,wing-u20:fixed:2,uuv-track:float:5,uuv-track:fixed:5
                   --fault-runs robot-vfc:float:4:1000:10)
  set_tests_properties(pil_suite PROPERTIES LABELS "hil;pil" TIMEOUT 1800)
endif()

# The outputs of one CAN run (robot-vfc over the VM's vcan, 0.5 s) read by the field's tools:
# python-can reads can.log, canmatrix decodes it against the DBC and the values equal the
# trace, canplayer's replay recorded by candump in the VM equals it, tshark reads it as a
# SocketCAN pcap (tests/hil/interop_test.py). interop_bites breaks one frame or value per copy
# of those outputs and passes only if each check reports it.
if(NOT FW_TARGET AND NOT FW_SANITIZE AND TARGET can_hil)
  add_test(NAME can_interop
           COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.py --can-hil $<TARGET_FILE:can_hil>
                   --vm-cache ${PROJECT_SOURCE_DIR}/build/vmcache --out ${PROJECT_BINARY_DIR}/can_interop)
  set_tests_properties(can_interop PROPERTIES LABELS "hil;can" TIMEOUT 700 FIXTURES_SETUP can_interop_out)
  add_test(NAME can_interop_bites
           COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.py --out ${PROJECT_BINARY_DIR}/can_interop --bites)
  set_tests_properties(can_interop_bites PROPERTIES LABELS "hil;can" TIMEOUT 120 FIXTURES_REQUIRED can_interop_out)
endif()

# The VM runner's accelerator watchdog: a fake qemu-system-x86_64 that hangs under KVM must
# be rejected within VM_KVM_BOOT_S and the run completed under TCG (tests/hil/vm_accel_test.sh).
if(NOT FW_TARGET AND NOT FW_SANITIZE)
  add_test(NAME vm_accel_fallback
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/vm_accel_test.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_SOURCE_DIR}/build/vmcache ${PROJECT_BINARY_DIR}/vm_accel_test)
  set_tests_properties(vm_accel_fallback PROPERTIES LABELS "hil" TIMEOUT 900)
endif()

# Command-line values and argument passing of hil and can_hil (tests/hil/cli_test.sh).
if(NOT FW_TARGET AND TARGET can_hil AND TARGET hil)
  add_test(NAME runner_cli_bad_input
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:hil> $<TARGET_FILE:can_hil>
                   ${PROJECT_BINARY_DIR}/runner_cli_test)
  set_tests_properties(runner_cli_bad_input PROPERTIES LABELS "host;can" TIMEOUT 120)
endif()
