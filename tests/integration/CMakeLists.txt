# Integration tests (issue 4): dualposed and dualpose run as separate processes and talk over real
# Cyclone DDS, each test on its own domain id so that parallel ctest jobs do not see each other.
# They must run inside the private loopback-only network namespace (they skip otherwise):
#   bash tools/netns.sh ctest --test-dir build -L integration --output-on-failure
add_executable(dualpose_integration_tests
  harness.cpp service_test.cpp ${PROJECT_SOURCE_DIR}/client/cli/process.cpp)
target_include_directories(dualpose_integration_tests PRIVATE ${PROJECT_SOURCE_DIR}/client ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_integration_tests PRIVATE
  dualpose::dds dualpose::json GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_integration_tests PRIVATE
  DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_CLI_PATH="$<TARGET_FILE:dualpose>"
  DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dualpose_integration_tests dualposed dualpose)
dualpose_set_warnings(dualpose_integration_tests)
gtest_discover_tests(dualpose_integration_tests PROPERTIES LABELS integration TIMEOUT 120 DISCOVERY_TIMEOUT 60)
