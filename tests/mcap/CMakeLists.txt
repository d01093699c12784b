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
dualpose_compile_in_batches(dualpose_mcap_tests)
gtest_discover_tests(dualpose_mcap_tests PROPERTIES LABELS mcap TIMEOUT 60 DISCOVERY_TIMEOUT 60)

# record, play, integrate --input and mcap info with the real dualposed over real Cyclone DDS, inside
# the loopback-only namespace (they skip elsewhere); domains 210 and up:
#   bash tools/netns.sh ctest --test-dir build -L mcap --output-on-failure
if(COMMAND dualpose_add_process_tests)
  # The recording layout alone (schemas, CDR, frames, topics): no network.
  add_executable(dualpose_recording_tests recording_test.cpp)
  target_link_libraries(dualpose_recording_tests PRIVATE dualpose::recording GTest::gtest GTest::gtest_main)
  dualpose_set_warnings(dualpose_recording_tests)
  gtest_discover_tests(dualpose_recording_tests PROPERTIES LABELS mcap TIMEOUT 60 DISCOVERY_TIMEOUT 60)
  dualpose_add_process_tests(dualpose_mcap_process_tests record_play_test.cpp)
  target_link_libraries(dualpose_mcap_process_tests PRIVATE dualpose::recording)
  gtest_discover_tests(dualpose_mcap_process_tests PROPERTIES LABELS mcap TIMEOUT 120 DISCOVERY_TIMEOUT 60)
  # dualposed --record, the service's flight recorder: domains 224 and up.
  dualpose_add_process_tests(dualpose_flight_recorder_tests flight_recorder_test.cpp)
  target_link_libraries(dualpose_flight_recorder_tests PRIVATE dualpose::recording)
  gtest_discover_tests(dualpose_flight_recorder_tests PROPERTIES LABELS mcap TIMEOUT 120 DISCOVERY_TIMEOUT 60)
endif()

# The reference TypeScript libraries (package.json / package-lock.json here, installed by
# tools/setup.sh with `npm ci`): every file the project writes read with @mcap/core and
# @mcap/support and decoded with @foxglove/omgidl-serialization / rosmsg2-serialization, and files
# of @mcap/core's writer read by play and integrate (node's test runner, inside tools/netns.sh).
find_program(NODE_EXECUTABLE node)
set(mcap_node_ready FALSE)
if(NODE_EXECUTABLE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
  set(mcap_node_ready TRUE)
endif()
# dualpose_mcap_node_test(<name> <labels> <command>...): a node test, or, without node or the
# packages, a test that fails and says what is missing (never skipped silently).
function(dualpose_mcap_node_test name labels)
  if(mcap_node_ready)
    add_test(NAME mcap.${name} COMMAND ${NODE_EXECUTABLE} ${ARGN})
  else()
    add_test(NAME mcap.${name} COMMAND ${CMAKE_COMMAND} -E echo
      "node or tests/mcap/node_modules missing: run bash tools/setup.sh (npm ci in tests/mcap)")
    set_tests_properties(mcap.${name} PROPERTIES WILL_FAIL ON)
  endif()
  set_tests_properties(mcap.${name} PROPERTIES LABELS "${labels}" TIMEOUT 240)
endfunction()
# The committed conformance inputs are upstream's bytes (tests/data/mcap/conformance/README.md).
dualpose_mcap_node_test(conformance_inputs "mcap;lint" ${CMAKE_CURRENT_SOURCE_DIR}/conformance_inputs.mjs --check)
if(TARGET dualposed)
  foreach(name record_read reference_writer ros2_record flight_recorder)
    dualpose_mcap_node_test(${name} "mcap;network"
      --test --test-reporter=spec ${CMAKE_CURRENT_SOURCE_DIR}/${name}.test.mjs)
    set_tests_properties(mcap.${name} PROPERTIES ENVIRONMENT
      "DUALPOSED_PATH=$<TARGET_FILE:dualposed>;DUALPOSE_CLI_PATH=$<TARGET_FILE:dualpose>;DUALPOSE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
