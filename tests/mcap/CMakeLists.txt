# MCAP recordings (issue 21, docs/mcap.md). The format library's own tests (client/mcap: writer,
# indexed reader, scan, recovery, recorder, and upstream's conformance inputs) need no network:
#   ctest --test-dir build -L mcap
add_executable(dualpose_mcap_tests
  crc32_compression_test.cpp writer_reader_test.cpp bad_file_test.cpp recorder_test.cpp conformance_test.cpp)
target_link_libraries(dualpose_mcap_tests PRIVATE dualpose::mcap GTest::gtest GTest::gtest_main
                                                  nlohmann_json::nlohmann_json)
target_compile_definitions(dualpose_mcap_tests PRIVATE
  DUALPOSE_CONFORMANCE_DIR="${PROJECT_SOURCE_DIR}/tests/data/mcap/conformance")
dualpose_set_warnings(dualpose_mcap_tests)
gtest_discover_tests(dualpose_mcap_tests PROPERTIES LABELS mcap TIMEOUT 60 DISCOVERY_TIMEOUT 60)
