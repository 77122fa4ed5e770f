find_package(Catch2 2 CONFIG REQUIRED)
include(Catch)
file(GLOB WAVELUX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(wavelux_tests ${WAVELUX_TEST_SOURCES})
target_link_libraries(wavelux_tests PRIVATE wavelux_warnings wavelux::core wavelux::clustering
                      wavelux::radiance Catch2::Catch2WithMain nlohmann_json::nlohmann_json)
target_compile_definitions(wavelux_tests PRIVATE
  WAVELUX_SOURCE_DIR="${PROJECT_SOURCE_DIR}" WAVELUX_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
# -w NoTests: a discovered name that matches no test case (e.g. one split at a ';') fails
# instead of passing with nothing run.
catch_discover_tests(wavelux_tests EXTRA_ARGS -w NoTests)
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:wavelux>)
