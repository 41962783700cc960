# hal_linux (host only): SocketCAN port, the node-side CAN link and the HAL devices over it.
add_library(hal_linux STATIC src/socketcan.cpp src/node_bus.cpp)
target_include_directories(hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hal_linux PUBLIC hal_can hal_if PRIVATE fw_warnings)
