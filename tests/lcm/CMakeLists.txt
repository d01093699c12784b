# LCM types and adapters: fingerprints against the contract (docs/protocol.md §LCM; C++ and
# Java), checked decoding, wire <-> core conversions, and publish/subscribe over real liblcm
# (memq://, and udpm:// when run inside tools/netns.sh, as tools/test.sh runs ctest).
if(NOT TARGET dualpose_lcm)
  return()
endif()
file(GLOB DUALPOSE_LCM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dualpose_lcm_tests ${DUALPOSE_LCM_TEST_SOURCES})
dualpose_compile_in_batches(dualpose_lcm_tests)
target_link_libraries(dualpose_lcm_tests PRIVATE dualpose::lcm GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_lcm_tests PRIVATE
  DUALPOSE_JAVA="${Java_JAVA_EXECUTABLE}"
  DUALPOSE_LCM_SPY_CLASSPATH="${DUALPOSE_LCM_SPY_CLASSPATH}"
  DUALPOSE_FINGERPRINT_JAVA="${CMAKE_CURRENT_SOURCE_DIR}/PrintFingerprints.java"
  DUALPOSE_PROTOCOL_DOC="${PROJECT_SOURCE_DIR}/docs/protocol.md")
add_dependencies(dualpose_lcm_tests dualpose_lcm_jar)  # the Java fingerprint test loads the jar
dualpose_set_warnings(dualpose_lcm_tests)
gtest_discover_tests(dualpose_lcm_tests PROPERTIES LABELS lcm DISCOVERY_TIMEOUT 60)

# The bridge inside the service (service/lcm_bridge.*): its pose ring, and a Pipeline fed and read
# over real udpm (inside tools/netns.sh only), each test on its own port.
if(TARGET dualposed_app)
  add_executable(dualpose_lcm_bridge_tests bridge/bridge_test.cpp)
  target_link_libraries(dualpose_lcm_bridge_tests PRIVATE dualposed_app dualpose::lcm GTest::gtest GTest::gtest_main)
  dualpose_set_warnings(dualpose_lcm_bridge_tests)
  gtest_discover_tests(dualpose_lcm_bridge_tests PROPERTIES LABELS lcm TIMEOUT 60 DISCOVERY_TIMEOUT 60)
endif()

# dualposed --lcm and the CLI as processes, with the real lcm-logger and lcm-logplayer (label lcm;
# inside tools/netns.sh only). Links tests/integration's process harness and the CLI's library (its
# LCM pose decoding).
find_program(LCM_LOGGER_EXECUTABLE lcm-logger)
find_program(LCM_LOGPLAYER_EXECUTABLE lcm-logplayer)
if(TARGET dualpose_test_harness AND TARGET dualpose_cli_lib AND LCM_LOGGER_EXECUTABLE AND LCM_LOGPLAYER_EXECUTABLE)
  add_executable(dualpose_lcm_process_tests process/lcm_service_test.cpp)
  target_link_libraries(dualpose_lcm_process_tests PRIVATE
    dualpose_test_harness dualpose_cli_lib dualpose::lcm dualpose::dds dualpose::json GTest::gtest GTest::gtest_main)
  target_compile_definitions(dualpose_lcm_process_tests PRIVATE
    LCM_LOGGER_PATH="${LCM_LOGGER_EXECUTABLE}" LCM_LOGPLAYER_PATH="${LCM_LOGPLAYER_EXECUTABLE}")
  add_dependencies(dualpose_lcm_process_tests dualposed dualpose)
  dualpose_set_warnings(dualpose_lcm_process_tests)
  # RUN_SERIAL: lcm-logger dispatches through liblcm's default per-subscription queue (30 messages,
  # not configurable in the tool), so a logger starved of CPU by parallel tests drops poses.
  gtest_discover_tests(dualpose_lcm_process_tests PROPERTIES LABELS lcm TIMEOUT 120 RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
endif()
