# fw::app::ControlLoop semantics on a scripted node (host).
if(NOT FW_TARGET)
  fw_add_host_test(app_loop_test SOURCES loop_test.cpp LIBS fw_app LABELS app)
endif()
# Recovery after a failed step, every controller (needs all three systems).
if(NOT FW_TARGET AND TARGET fw_app_robot AND TARGET fw_app_wing AND TARGET fw_app_uuv)
  fw_add_host_test(app_recovery_test SOURCES recovery_test.cpp LIBS fw_app_robot fw_app_wing fw_app_uuv fw_timing LABELS app)
endif()
# Worst-status reporting of the nodes' read() (host).
if(NOT FW_TARGET AND TARGET fw_app_wing)
  fw_add_host_test(app_node_read_test SOURCES node_read_test.cpp LIBS fw_app_wing fw_timing LABELS app)
endif()
# The step contract of the three controller cores: the same StepStatus for the same refusal,
# nothing committed by a refused step (host).
if(NOT FW_TARGET AND TARGET fw_control_robot AND TARGET fw_control_wing AND TARGET fw_control_uuv)
  fw_add_host_test(app_step_contract_test SOURCES step_contract_test.cpp LIBS fw_control_robot fw_control_wing fw_control_uuv LABELS app)
endif()
