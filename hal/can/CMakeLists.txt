# hal_can: frame type, protocol table, codec. Header-only core plus a small compiled unit so
# the library exists as a real archive on both host and target (-Werror, no heap, no OS).
add_library(hal_can STATIC src/codec.cpp)
target_include_directories(hal_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hal_can PUBLIC hal_if PRIVATE fw_warnings)
