# dualposed's own tests (issue 4): configuration, wire conversions, latency histogram, the
# receive pipeline with a fake sink (no network), and a loopback smoke test of the process.
add_executable(dualpose_service_tests config_test.cpp config_fuzz_regressions_test.cpp convert_test.cpp pipeline_test.cpp
  write_coalescer_test.cpp shard_test.cpp)
target_link_libraries(dualpose_service_tests PRIVATE dualposed_lib GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_service_tests PRIVATE DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dualpose_set_warnings(dualpose_service_tests)
# Stop signals and the main loop's waker; one case runs dualpose::service::run (inside
# tools/netns.sh only).
target_sources(dualpose_service_tests PRIVATE signals_test.cpp)
gtest_discover_tests(dualpose_service_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)

# Networked: starts dualposed and talks to it over Cyclone on lo. Run inside tools/netns.sh
# (it skips elsewhere, so that no packet leaves a developer's machine).
add_executable(dualpose_service_loopback_test loopback_test.cpp)
target_link_libraries(dualpose_service_loopback_test PRIVATE dualpose::dds GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_service_loopback_test PRIVATE
  DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dualpose_service_loopback_test dualposed)
dualpose_set_warnings(dualpose_service_loopback_test)
gtest_discover_tests(dualpose_service_loopback_test PROPERTIES LABELS "service;network" TIMEOUT 60 DISCOVERY_TIMEOUT 60)
