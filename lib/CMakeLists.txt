# The core: everything in lib/ but the pipeline, which sits above the modules
# (lib/pipeline/CMakeLists.txt, added after clustering/ and radiance/).
file(GLOB_RECURSE WAVELUX_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER WAVELUX_CORE_SOURCES EXCLUDE REGEX "/lib/pipeline/")
add_library(wavelux_core STATIC ${WAVELUX_CORE_SOURCES})
add_library(wavelux::core ALIAS wavelux_core)
target_include_directories(wavelux_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wavelux_core
  PUBLIC fmt::fmt TBB::tbb Threads::Threads
  PRIVATE wavelux_warnings embree OpenEXR::OpenEXR Imath::Imath tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF
          nlohmann_json::nlohmann_json PNG::PNG Eigen3::Eigen meshoptimizer::meshoptimizer)
