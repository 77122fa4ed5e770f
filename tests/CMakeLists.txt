find_package(Catch2 2 CONFIG REQUIRED)
include(Catch)
file(GLOB WAVELUX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The generated scenes of `wavelux generate` (tools/) serve the tests too.
add_executable(wavelux_tests ${WAVELUX_TEST_SOURCES}
               ${PROJECT_SOURCE_DIR}/tools/large_scene_generator.cpp)
target_include_directories(wavelux_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(wavelux_tests PRIVATE wavelux_warnings wavelux::core wavelux::clustering
                      wavelux::radiance wavelux::pipeline Catch2::Catch2WithMain nlohmann_json::nlohmann_json
                      meshoptimizer::meshoptimizer)
target_compile_definitions(wavelux_tests PRIVATE
  WAVELUX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# -w NoAssertions: a test that checks nothing fails; a discovered name that matches no test
# case (e.g. one split at a ';') fails too, instead of passing with nothing run (Catch2 v2
# takes one -w, so that one is caught from its message).
# The fast default set, and the slow ones (tagged [slow]: statistical and closed-form checks of
# whole solves, seconds each) with the ctest label "slow": `ctest -LE slow` runs the fast set,
# `ctest -L slow` the slow one.
set(WAVELUX_NO_MATCH "No test cases matched")
catch_discover_tests(wavelux_tests TEST_SPEC "~[slow]" EXTRA_ARGS -w NoAssertions
                     PROPERTIES FAIL_REGULAR_EXPRESSION "${WAVELUX_NO_MATCH}")
catch_discover_tests(wavelux_tests TEST_SPEC "[slow]" TEST_PREFIX "slow: " EXTRA_ARGS -w NoAssertions
                     PROPERTIES LABELS slow FAIL_REGULAR_EXPRESSION "${WAVELUX_NO_MATCH}")
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:wavelux>)
# The glTF export in the Khronos validator and the viewer in headless Chromium (label
# "browser"; needs what scripts/install-deps.sh installs: node, chromium, viewer/node_modules).
add_test(NAME viewer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh $<TARGET_FILE:wavelux>)
set_tests_properties(viewer PROPERTIES LABELS browser)
