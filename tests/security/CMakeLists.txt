# DDS Security (issue 10, item 1): dualposed and the CLI with the identities of
# deploy/security/make-pki.sh, over Cyclone's security plugins (label security; inside
# tools/netns.sh only). The PKI is made at test time into the build tree by the fixture
# security.pki (no private key is ever committed):
#   bash tools/netns.sh ctest --test-dir build -L security --output-on-failure
find_program(OPENSSL_EXECUTABLE openssl)
if(NOT TARGET dualposed OR NOT TARGET dualpose OR NOT OPENSSL_EXECUTABLE)
  message(STATUS "tests/security: skipped (needs dualposed, dualpose and openssl)")
  return()
endif()
set(DUALPOSE_TEST_PKI ${CMAKE_CURRENT_BINARY_DIR}/pki)
set(DUALPOSE_TEST_FOREIGN_PKI ${CMAKE_CURRENT_BINARY_DIR}/pki-foreign)  # another CA: its identities must be refused

add_executable(dualpose_security_tests security_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/integration/harness.cpp ${PROJECT_SOURCE_DIR}/client/cli/process.cpp)
target_include_directories(dualpose_security_tests PRIVATE ${PROJECT_SOURCE_DIR}/client ${PROJECT_SOURCE_DIR}/tests/integration)
target_link_libraries(dualpose_security_tests PRIVATE dualpose::dds dualpose::json GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_security_tests PRIVATE
  DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_CLI_PATH="$<TARGET_FILE:dualpose>"
  DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DUALPOSE_TEST_PKI_DIR="${DUALPOSE_TEST_PKI}" DUALPOSE_TEST_FOREIGN_PKI_DIR="${DUALPOSE_TEST_FOREIGN_PKI}")
add_dependencies(dualpose_security_tests dualposed dualpose)
dualpose_set_warnings(dualpose_security_tests)

add_test(NAME security.pki COMMAND sh -c "rm -rf \"$0\" \"$1\" && bash \"$2\" \"$0\" && ORG=outsider bash \"$2\" \"$1\""
  ${DUALPOSE_TEST_PKI} ${DUALPOSE_TEST_FOREIGN_PKI} ${PROJECT_SOURCE_DIR}/deploy/security/make-pki.sh)
set_tests_properties(security.pki PROPERTIES FIXTURES_SETUP dualpose_pki LABELS security TIMEOUT 120)
gtest_discover_tests(dualpose_security_tests
  PROPERTIES LABELS security FIXTURES_REQUIRED dualpose_pki TIMEOUT 120 DISCOVERY_TIMEOUT 60)
