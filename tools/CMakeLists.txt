file(GLOB_RECURSE WAVELUX_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(wavelux ${WAVELUX_TOOL_SOURCES})
target_include_directories(wavelux PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wavelux PRIVATE wavelux_warnings wavelux::core wavelux::clustering
                      wavelux::radiance wavelux::pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
# `wavelux view` copies the viewer page (viewer/src) and the three.js build npm installed
# (viewer/node_modules) from here; WAVELUX_VIEWER_DIR in the environment overrides it.
target_compile_definitions(wavelux PRIVATE WAVELUX_VIEWER_DIR="${PROJECT_SOURCE_DIR}/viewer")
