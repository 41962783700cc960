fw_add_host_test(wing_closed_loop_test SOURCES wing_closed_loop_test.cpp LIBS sim_scen_wing LABELS closed_loop)
# zero estimates, ideal actuator, known-sign box, adaptation on vs frozen (docs/wing.md sec. 9)
fw_add_host_test(wing_adaptation_test SOURCES wing_adaptation_test.cpp LIBS sim_scen_wing LABELS closed_loop)
