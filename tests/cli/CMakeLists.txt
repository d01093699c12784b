# Tests of the JSON codecs (client/json) and, when the CLI is built, of `dualpose convert` and
# `dualpose tangent` run as processes over the reference vectors (tests/data/vectors). Label: cli.
file(GLOB DUALPOSE_CLI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/codec_*.cpp)
if(TARGET dualpose)  # only with DUALPOSE_BUILD_SERVICE
  file(GLOB DUALPOSE_CLI_PROCESS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/process_*.cpp)
  list(APPEND DUALPOSE_CLI_TEST_SOURCES ${DUALPOSE_CLI_PROCESS_TEST_SOURCES})
endif()
add_executable(dualpose_cli_tests ${DUALPOSE_CLI_TEST_SOURCES})
dualpose_compile_in_batches(dualpose_cli_tests)
target_link_libraries(dualpose_cli_tests PRIVATE dualpose::json GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_cli_tests PRIVATE DUALPOSE_VECTORS_DIR="${DUALPOSE_VECTORS_DIR}"
                                                     DUALPOSE_BASELINE_DIR="${DUALPOSE_BASELINE_DIR}")
if(TARGET dualpose)
  target_compile_definitions(dualpose_cli_tests PRIVATE DUALPOSE_CLI="$<TARGET_FILE:dualpose>")
  add_dependencies(dualpose_cli_tests dualpose)
endif()
dualpose_set_warnings(dualpose_cli_tests)
gtest_discover_tests(dualpose_cli_tests PROPERTIES LABELS cli DISCOVERY_TIMEOUT 60)
