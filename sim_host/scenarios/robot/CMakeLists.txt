# Robot scenarios: the one scenario definition (sim/robot/definition.hpp), its in-process runs,
# and its registration with hil and can_hil.
add_library(sim_scen_robot STATIC scenario.cpp register.cpp)
target_include_directories(sim_scen_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_scen_robot PUBLIC sim_plant_robot fw_app_robot fw_timing sim_hil_support sim_can sim_common
                      PRIVATE fw_warnings)
