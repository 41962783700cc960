# Host-in-the-loop over real SocketCAN (issue 6): native vcan when the kernel has it, else the
# VM (sim_host/vm). Label "hil"; one VM boot runs the whole suite (tests/hil/hil_suite.py).
# Not under sanitizers: the VM needs the statically linked can_hil (ASan cannot link -static).
if(NOT FW_TARGET AND NOT FW_SANITIZE AND TARGET can_hil AND TARGET hil)
  add_test(NAME hil_can_suite
           COMMAND ${FW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hil_suite.py ${PROJECT_BINARY_DIR}
                   ${PROJECT_BINARY_DIR}/hil_can_suite --bus auto)
  set_tests_properties(hil_can_suite PROPERTIES LABELS "hil" TIMEOUT 2700)
endif()
