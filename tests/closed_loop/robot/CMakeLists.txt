# Robot closed loops (host): the hil scenarios as tests with thresholds, Lyapunov checks.
fw_add_host_test(robot_closed_loop_test SOURCES robot_closed_loop_test.cpp LIBS sim_scen_robot LABELS closed_loop)
# Adaptation on vs frozen in the shipped adaptation scenarios (docs/robot.md).
fw_add_host_test(robot_adaptation_test SOURCES robot_adaptation_test.cpp LIBS sim_scen_robot LABELS closed_loop)
