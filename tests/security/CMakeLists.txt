# DDS Security (issue 10, item 1; issue 19, item 12): dualposed, the CLI and a ROS 2 node with the
# identities of deploy/security/make-pki.sh, over Cyclone's security plugins (label security;
# inside tools/netns.sh only, which needs no root). The PKI is made at test time into the build
# tree by the fixture security.pki (make_test_pki.sh; no private key is ever committed):
#   bash tools/netns.sh ctest --test-dir build -L security --output-on-failure
find_program(OPENSSL_EXECUTABLE openssl)
if(NOT TARGET dualposed OR NOT TARGET dualpose OR NOT OPENSSL_EXECUTABLE)
  message(STATUS "tests/security: skipped (needs dualposed, dualpose and openssl)")
  return()
endif()
set(DUALPOSE_TEST_PKI ${CMAKE_CURRENT_BINARY_DIR}/pki)
set(DUALPOSE_TEST_FOREIGN_PKI ${CMAKE_CURRENT_BINARY_DIR}/pki-foreign)  # another CA: its identities must be refused

# security_test.cpp: the DDS service and its clients; features_test.cpp: the state topic (standby,
# shards), the ROS 2 profile (a ROS 2 node of tests/ros2), LCM and Foxglove, each under its grant.
dualpose_add_process_tests(dualpose_security_tests security_test.cpp features_test.cpp)
target_link_libraries(dualpose_security_tests PRIVATE dualpose_recovery_support dualpose_ros2_test_node)
target_compile_definitions(dualpose_security_tests PRIVATE
  DUALPOSE_TEST_PKI_DIR="${DUALPOSE_TEST_PKI}" DUALPOSE_TEST_FOREIGN_PKI_DIR="${DUALPOSE_TEST_FOREIGN_PKI}")

add_test(NAME security.pki COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_test_pki.sh
  ${DUALPOSE_TEST_PKI} ${DUALPOSE_TEST_FOREIGN_PKI} ${PROJECT_SOURCE_DIR}/deploy/security/make-pki.sh)
set_tests_properties(security.pki PROPERTIES FIXTURES_SETUP dualpose_pki LABELS security TIMEOUT 120)
add_test(NAME security.pki_documents COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pki_test.sh
  ${DUALPOSE_TEST_PKI} ${PROJECT_SOURCE_DIR}/deploy/security/make-pki.sh)
set_tests_properties(security.pki_documents PROPERTIES FIXTURES_REQUIRED dualpose_pki LABELS security TIMEOUT 60)
gtest_discover_tests(dualpose_security_tests
  PROPERTIES LABELS security FIXTURES_REQUIRED dualpose_pki TIMEOUT 120 DISCOVERY_TIMEOUT 60)
