# Tests of the small client libraries that no other suite covers on its own: the reference motions
# (client/motions) and child processes and stop signals (client/process). No network. Label: client.
add_executable(dualpose_client_tests motions_test.cpp child_process_test.cpp stop_signal_test.cpp)
target_link_libraries(dualpose_client_tests PRIVATE dualpose::motions dualpose::process GTest::gtest GTest::gtest_main)
dualpose_set_warnings(dualpose_client_tests)
gtest_discover_tests(dualpose_client_tests PROPERTIES LABELS client DISCOVERY_TIMEOUT 60)

# The DDS adapters' wire <-> core conversions (client/dds): exact copies, row-major tensors, NaN for
# the JSON nulls. No network either.
if(TARGET dualpose_dds)
  add_executable(dualpose_client_dds_tests dds_convert_test.cpp)
  target_link_libraries(dualpose_client_dds_tests PRIVATE dualpose::dds GTest::gtest GTest::gtest_main)
  dualpose_set_warnings(dualpose_client_dds_tests)
  gtest_discover_tests(dualpose_client_dds_tests PROPERTIES LABELS client DISCOVERY_TIMEOUT 60)
endif()
