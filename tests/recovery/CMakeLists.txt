# Restart without loss and hot standby (docs/state-and-recovery.md): the checkpoint file's
# format (no network), and dualposed processes killed with SIGKILL mid-stream over real Cyclone DDS
# (inside tools/netns.sh only; they skip elsewhere). Domains 160 and up (recovery_test.cpp).
# What the recovery and the several-host tests watch (recovery_support.hpp): the recorded twists,
# the poses with their writers, the comparisons with `dualpose integrate`.
add_library(dualpose_recovery_support STATIC recovery_support.cpp)
target_include_directories(dualpose_recovery_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_recovery_support PUBLIC dualpose_test_harness dualposed_app dualpose::dds dualpose::json
  GTest::gtest)
target_compile_definitions(dualpose_recovery_support PRIVATE DUALPOSE_CLI_PATH="$<TARGET_FILE:dualpose>")
dualpose_set_warnings(dualpose_recovery_support)

add_executable(dualpose_recovery_tests recovery_test.cpp checkpoint_file_test.cpp standby_test.cpp shard_test.cpp)
dualpose_compile_in_batches(dualpose_recovery_tests)
target_link_libraries(dualpose_recovery_tests PRIVATE dualpose_recovery_support GTest::gtest_main)
target_compile_definitions(dualpose_recovery_tests PRIVATE
  DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_CLI_PATH="$<TARGET_FILE:dualpose>")
add_dependencies(dualpose_recovery_tests dualposed dualpose)
dualpose_set_warnings(dualpose_recovery_tests)
# One label each: gtest_discover_tests (CMake 3.25) applies only the first of a list ("recovery;integration").
gtest_discover_tests(dualpose_recovery_tests PROPERTIES LABELS recovery TIMEOUT 300 DISCOVERY_TIMEOUT 60)

# No stall behind a dead reader: a keep-all `dualpose send` across a shard's and an active instance's
# kill -9 (domains 150..159: a binary of its own, apart from the recovery tests' 160..179). Three
# shards and 10 000 twists/s fill both cores: run serially, so that no other test's load stretches
# a shard's stall past the lease.
add_executable(dualpose_dead_reader_tests dead_reader_test.cpp)
target_link_libraries(dualpose_dead_reader_tests PRIVATE dualpose_recovery_support GTest::gtest_main)
target_compile_definitions(dualpose_dead_reader_tests PRIVATE
  DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_CLI_PATH="$<TARGET_FILE:dualpose>")
add_dependencies(dualpose_dead_reader_tests dualposed dualpose)
dualpose_set_warnings(dualpose_dead_reader_tests)
gtest_discover_tests(dualpose_dead_reader_tests PROPERTIES LABELS recovery TIMEOUT 300 RUN_SERIAL TRUE
  DISCOVERY_TIMEOUT 60)
