# Robot arm controllers (thesis chapter 2): scalar-generic headers; on the host the
# controllers are compiled once per scalar in src/instances.cpp (fw/core/core_instances.hpp).
if(FW_TARGET)
  add_library(fw_control_robot INTERFACE)
  target_include_directories(fw_control_robot INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fw_control_robot INTERFACE fw_core)
else()
  add_library(fw_control_robot STATIC src/instances.cpp)
  target_include_directories(fw_control_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fw_control_robot PUBLIC fw_core PRIVATE fw_warnings)
endif()
