# dualposed's parts, one test binary per folder of service/ (tests/service/<folder>/), each linking
# that folder's library alone: a part that needed another folder than it declares would not link.
# No network, but for app/ (run() and the process itself: inside tools/netns.sh only). Label: service.

# dualposed_unit_tests(<folder> [LIBS <target>...]): every *_test.cpp of <folder>/ against
# dualposed_<folder> and LIBS.
function(dualposed_unit_tests folder)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  add_executable(dualposed_${folder}_tests ${sources})
  target_link_libraries(dualposed_${folder}_tests PRIVATE dualposed_${folder} ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(dualposed_${folder}_tests PRIVATE DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  dualpose_set_warnings(dualposed_${folder}_tests)
  gtest_discover_tests(dualposed_${folder}_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)
endfunction()

dualposed_unit_tests(config)
dualposed_unit_tests(pipeline)
dualposed_unit_tests(state)
dualposed_unit_tests(shard)  # the state topic's record codec through the shard library's DEPENDS
dualposed_unit_tests(dds_transport)
# The flight recorder's file read back as `dualpose integrate --input` reads it.
dualposed_unit_tests(flight_recorder LIBS dualpose::integrate)

# app/: the stop signals and run()'s setup failures (one case joins DDS: inside tools/netns.sh),
# and a loopback test of the process (starts dualposed, talks to it over Cyclone on lo).
add_executable(dualposed_app_tests app/signals_test.cpp)
target_link_libraries(dualposed_app_tests PRIVATE dualposed_app GTest::gtest GTest::gtest_main)
target_compile_definitions(dualposed_app_tests PRIVATE DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dualpose_set_warnings(dualposed_app_tests)
gtest_discover_tests(dualposed_app_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)
add_executable(dualpose_service_loopback_test app/loopback_test.cpp)
target_link_libraries(dualpose_service_loopback_test PRIVATE dualpose::dds GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_service_loopback_test PRIVATE
  DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dualpose_service_loopback_test dualposed)
dualpose_set_warnings(dualpose_service_loopback_test)
gtest_discover_tests(dualpose_service_loopback_test PROPERTIES LABELS "service;network" TIMEOUT 60 DISCOVERY_TIMEOUT 60)
