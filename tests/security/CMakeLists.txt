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

dualpose_add_process_tests(dualpose_security_tests security_test.cpp)
target_compile_definitions(dualpose_security_tests PRIVATE
  DUALPOSE_TEST_PKI_DIR="${DUALPOSE_TEST_PKI}" DUALPOSE_TEST_FOREIGN_PKI_DIR="${DUALPOSE_TEST_FOREIGN_PKI}")

add_test(NAME security.pki COMMAND sh -c "rm -rf \"$0\" \"$1\" && bash \"$2\" \"$0\" && ORG=outsider bash \"$2\" \"$1\""
  ${DUALPOSE_TEST_PKI} ${DUALPOSE_TEST_FOREIGN_PKI} ${PROJECT_SOURCE_DIR}/deploy/security/make-pki.sh)
set_tests_properties(security.pki PROPERTIES FIXTURES_SETUP dualpose_pki LABELS security TIMEOUT 120)
add_test(NAME security.pki_documents COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pki_test.sh
  ${DUALPOSE_TEST_PKI} ${PROJECT_SOURCE_DIR}/deploy/security/make-pki.sh)
set_tests_properties(security.pki_documents PROPERTIES FIXTURES_REQUIRED dualpose_pki LABELS security TIMEOUT 60)
gtest_discover_tests(dualpose_security_tests
  PROPERTIES LABELS security FIXTURES_REQUIRED dualpose_pki TIMEOUT 120 DISCOVERY_TIMEOUT 60)
