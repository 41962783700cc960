if(FW_TARGET)
  return()  # host-only suites (the QEMU step test is tests/target/wing)
endif()
fw_add_host_test(wing_model_test SOURCES model_test.cpp LIBS fw_control_wing sim_plant_wing sim_scen_wing)
fw_add_host_test(wing_control_test SOURCES control_test.cpp target_reference_test.cpp LIBS fw_control_wing sim_plant_wing fw_app_wing)
target_include_directories(wing_control_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/target/wing)
target_compile_definitions(wing_control_test PRIVATE WING_REFERENCE_FILE="${PROJECT_SOURCE_DIR}/tests/target/wing/wing_reference.inc")
# The scaled formulation (the implementation) equals the original one (ReferenceBackstepping)
# in double over both scenarios' full closed-loop runs (docs/fixed/wing.md).
fw_add_host_test(wing_scaled_equivalence_test SOURCES scaled_equivalence_test.cpp kfilter_fixed_test.cpp LIBS fw_control_wing sim_plant_wing sim_scen_wing)
# The wing node's configuration (fw/app/wing_config.hpp) is what the simulator's scenarios run.
fw_add_host_test(wing_config_test SOURCES wing_config_test.cpp LIBS fw_app_wing sim_plant_wing sim_scen_wing)
