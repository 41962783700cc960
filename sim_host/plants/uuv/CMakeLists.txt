# UUV plant (thesis (4.1)-(4.5), (4.43)-(4.46)), double precision, with its navigation
# sensor and actuator models.
add_library(sim_plant_uuv STATIC plant.cpp)
target_include_directories(sim_plant_uuv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_plant_uuv PUBLIC fw_core fw_control_uuv hal_if sim_common PRIVATE fw_warnings)
