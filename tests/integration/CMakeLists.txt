# Integration tests: dualposed and dualpose run as separate processes and talk over real
# Cyclone DDS, each test on its own domain id so that parallel ctest jobs do not see each other.
# They must run inside the private loopback-only network namespace (they skip otherwise):
#   bash tools/netns.sh ctest --test-dir build -L integration --output-on-failure
#
# The process harness (scratch directories, the binaries as children, JSON-lines files) is a library
# of its own: tests/lcm's process tests link it too.
# What the tests read of a running service is its counters (service_counters.hpp), over DDS.
add_library(dualpose_test_harness STATIC harness.cpp service_counters.cpp)
target_include_directories(dualpose_test_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_test_harness PUBLIC dualpose::process dualpose::json dualpose::dds GTest::gtest)
target_compile_definitions(dualpose_test_harness PRIVATE
  DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_CLI_PATH="$<TARGET_FILE:dualpose>"
  DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dualpose_set_warnings(dualpose_test_harness)

add_executable(dualpose_integration_tests service_test.cpp state_test.cpp expiry_test.cpp)
dualpose_compile_in_batches(dualpose_integration_tests)
target_link_libraries(dualpose_integration_tests PRIVATE
  dualpose_test_harness dualpose::dds dualpose::json GTest::gtest GTest::gtest_main)
add_dependencies(dualpose_integration_tests dualposed dualpose)
dualpose_set_warnings(dualpose_integration_tests)
gtest_discover_tests(dualpose_integration_tests TEST_FILTER "-Expiry.*"
  PROPERTIES LABELS integration TIMEOUT 120 DISCOVERY_TIMEOUT 60)
# The churn tests measure dualposed's RSS and count every pose of 10^5 bodies: alone, not beside
# other tests that load the 2 cores (their queues, not a leak, would grow the RSS). Label `alone`:
# tools/test.sh runs them after everything else, when no other work is on the machine (even work in
# the idle scheduling class beside a test slows it enough, through the caches, to move its RSS).
gtest_discover_tests(dualpose_integration_tests TEST_FILTER "Expiry.*"
  PROPERTIES LABELS alone TIMEOUT 300 RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
