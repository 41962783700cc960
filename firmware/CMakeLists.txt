# firmware/: scalar-generic cores (headers; on the host compiled once per scalar), control loop, timing, nodes.
add_library(fw_core INTERFACE)
target_include_directories(fw_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/core/include)
target_link_libraries(fw_core INTERFACE fw_eigen)
if(NOT FW_TARGET)
  # The host compiles each controller core once per scalar (fw/core/core_instances.hpp).
  target_compile_definitions(fw_core INTERFACE FW_CORES_EXPLICIT)
endif()

add_subdirectory(timing)

foreach(sys IN LISTS FW_ALL_SYSTEMS)
  fw_system_enabled(${sys} _on)
  if(_on AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/control/${sys}/CMakeLists.txt)
    add_subdirectory(control/${sys})
  endif()
endforeach()

add_subdirectory(app)
add_subdirectory(images)
