# Robot unit tests. The model / field / NF checks are dual (GoogleTest on host, the same
# source under QEMU on target); controller and node tests are host GoogleTests.
fw_add_dual_test(robot_math_test
  SOURCES model_test.cpp field_test.cpp nf_test.cpp
  LIBS fw_control_robot)

if(NOT FW_TARGET)
  fw_add_host_test(robot_controller_test SOURCES controller_test.cpp LIBS fw_control_robot)
  fw_add_host_test(robot_node_test SOURCES node_test.cpp LIBS fw_app_robot fw_timing)
  fw_add_host_test(robot_config_test SOURCES robot_config_test.cpp
    LIBS fw_app_robot fw_app_wing fw_app_uuv sim_plant_robot sim_scen_robot)
endif()

if(NOT FW_TARGET)
  fw_add_host_test(robot_target_reference_test SOURCES target_reference_test.cpp LIBS fw_control_robot)
  target_include_directories(robot_target_reference_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/target/robot)
endif()
