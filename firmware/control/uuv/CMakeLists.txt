# UUV robust position tracking (thesis chapter 4): scalar-generic headers; on the host the
# controller is compiled once per scalar in src/instances.cpp (fw/core/core_instances.hpp).
if(FW_TARGET)
  add_library(fw_control_uuv INTERFACE)
  target_include_directories(fw_control_uuv INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fw_control_uuv INTERFACE fw_core)
else()
  add_library(fw_control_uuv STATIC src/instances.cpp)
  target_include_directories(fw_control_uuv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fw_control_uuv PUBLIC fw_core PRIVATE fw_warnings)
endif()
