# UUV closed-loop tests: the thesis scenario through plant, HAL backends, node and loop.
fw_add_host_test(uuv_closed_loop_test SOURCES closed_loop_test.cpp
  LIBS fw_control_uuv fw_app_uuv sim_plant_uuv sim_scen_uuv LABELS closed_loop TIMEOUT 900)
target_include_directories(uuv_closed_loop_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/uuv)
# The practical configuration on the real vehicle's limits (quick: 40 s of the trajectory).
fw_add_host_test(uuv_practical_test SOURCES practical_test.cpp
  LIBS fw_control_uuv fw_app_uuv sim_plant_uuv sim_scen_uuv LABELS closed_loop TIMEOUT 120)
