file(GLOB_RECURSE WAVELUX_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(wavelux ${WAVELUX_TOOL_SOURCES})
target_include_directories(wavelux PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wavelux PRIVATE wavelux_warnings wavelux::core wavelux::clustering
                      wavelux::radiance wavelux::pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
