# Restart without loss and hot standby (issue 9; README "State and recovery"): the checkpoint file's
# format (no network), and dualposed processes killed with SIGKILL mid-stream over real Cyclone DDS
# (inside tools/netns.sh only; they skip elsewhere). Domains 160 and up (recovery_test.cpp).
add_executable(dualpose_recovery_tests recovery_test.cpp recovery_support.cpp checkpoint_file_test.cpp standby_test.cpp
  shard_test.cpp)
target_link_libraries(dualpose_recovery_tests PRIVATE dualpose_test_harness dualposed_lib dualpose::dds dualpose::json
  GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_recovery_tests PRIVATE
  DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_CLI_PATH="$<TARGET_FILE:dualpose>")
add_dependencies(dualpose_recovery_tests dualposed dualpose)
dualpose_set_warnings(dualpose_recovery_tests)
gtest_discover_tests(dualpose_recovery_tests PROPERTIES LABELS "recovery;integration" TIMEOUT 300 DISCOVERY_TIMEOUT 60)
