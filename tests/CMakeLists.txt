find_package(GTest REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
include(GoogleTest)
# Reference vectors of an independent implementation (tests/data/vectors/README.md). A plain
# variable, not a cache entry, so that a build tree configured before they moved into the
# repository does not keep pointing at the old place.
set(DUALPOSE_VECTORS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data/vectors")
# What the code itself gave before a change that must keep those bits (tests/data/baseline/README.md).
set(DUALPOSE_BASELINE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data/baseline")

# Unit and property tests of the header-only core (also run under ASan/UBSan in CI).
file(GLOB DUALPOSE_CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(dualpose_core_tests ${DUALPOSE_CORE_TEST_SOURCES})
target_link_libraries(dualpose_core_tests PRIVATE dualpose::core GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(dualpose_core_tests PRIVATE DUALPOSE_VECTORS_DIR="${DUALPOSE_VECTORS_DIR}"
                                                      DUALPOSE_BASELINE_DIR="${DUALPOSE_BASELINE_DIR}")
dualpose_set_warnings(dualpose_core_tests)
# Each file instantiates much of Eigen and the core again: compiled in batches (unity build), the
# core's tests build in about half the time (most of a clean build, twice in CI with the sanitizers).
# -DDUALPOSE_UNITY=OFF compiles them one by one, quicker after editing a single test.
# alloc_counter.cpp replaces the global operator new: kept out of the batches.
dualpose_compile_in_batches(dualpose_core_tests SIZE 7 SKIP ${CMAKE_CURRENT_SOURCE_DIR}/core/alloc_counter.cpp)
gtest_discover_tests(dualpose_core_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

add_subdirectory(repo)  # the repository stands alone; every vector file is used
add_subdirectory(cli)
add_subdirectory(client)
add_subdirectory(lint)  # formatting, layering and naming of the tree itself
if(DUALPOSE_BUILD_SERVICE)
  # A test binary that runs dualposed and dualpose as processes with tests/integration's harness.
  function(dualpose_add_process_tests target)
    add_executable(${target} ${ARGN})
    target_link_libraries(${target} PRIVATE dualpose_test_harness dualpose::dds dualpose::json GTest::gtest
                                            GTest::gtest_main)
    target_compile_definitions(${target} PRIVATE
      DUALPOSED_PATH="$<TARGET_FILE:dualposed>" DUALPOSE_CLI_PATH="$<TARGET_FILE:dualpose>"
      DUALPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${target} dualposed dualpose)
    dualpose_set_warnings(${target})
  endfunction()
  # The suites of the service, its transports and the processes (each folder says how to run it).
  foreach(suite integration lcm service recovery security hosts ros2 foxglove python)
    add_subdirectory(${suite})
  endforeach()
endif()
add_subdirectory(mcap)  # MCAP recordings: the format library, and (with the service) record and play
