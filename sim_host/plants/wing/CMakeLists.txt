add_library(sim_plant_wing STATIC wing_plant.cpp)
target_include_directories(sim_plant_wing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sim_plant_wing PUBLIC sim_common hal_if fw_control_wing PRIVATE fw_warnings)
