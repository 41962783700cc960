# UUV scenarios: uuv-track (thesis simulation, fig. 4.1) and uuv-sweep (gain sweep).
add_library(sim_scen_uuv STATIC register.cpp track.cpp)
target_include_directories(sim_scen_uuv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_scen_uuv PUBLIC sim_plant_uuv fw_app_uuv sim_hil_support sim_can PRIVATE fw_warnings)
