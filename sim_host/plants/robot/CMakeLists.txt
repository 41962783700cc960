# 2-link WAM plant (double, RK4 substeps), its encoder and motor models.
add_library(sim_plant_robot STATIC plant.cpp)
target_include_directories(sim_plant_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_plant_robot PUBLIC sim_common hal_if PRIVATE fw_warnings)
