add_library(sim_scen_wing STATIC register.cpp wing_scenario.cpp wing_analysis.cpp wing_sweep.cpp)
target_include_directories(sim_scen_wing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sim_scen_wing PUBLIC sim_plant_wing sim_hil_support sim_can fw_app_wing fw_timing PRIVATE fw_warnings)
