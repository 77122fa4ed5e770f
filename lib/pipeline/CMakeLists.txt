# The solve pipeline: typed settings, auto rules, module wiring and reports, above the core and
# the modules (clustering/, radiance/); the core includes neither it nor the modules.
file(GLOB WAVELUX_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(wavelux_pipeline STATIC ${WAVELUX_PIPELINE_SOURCES})
add_library(wavelux::pipeline ALIAS wavelux_pipeline)
target_link_libraries(wavelux_pipeline
  PUBLIC wavelux::core wavelux::clustering wavelux::radiance nlohmann_json::nlohmann_json
  PRIVATE wavelux_warnings)
