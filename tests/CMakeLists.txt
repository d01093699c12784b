find_package(GTest REQUIRED)
include(GoogleTest)
set(DUALPOSE_VECTORS_DIR "${PROJECT_SOURCE_DIR}/../shared/vectors" CACHE PATH "Reference vectors (shared/vectors)")

# Unit and property tests of the header-only core (also run under ASan/UBSan in CI).
file(GLOB DUALPOSE_CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(dualpose_core_tests ${DUALPOSE_CORE_TEST_SOURCES})
target_link_libraries(dualpose_core_tests PRIVATE dualpose::core GTest::gtest GTest::gtest_main)
target_compile_definitions(dualpose_core_tests PRIVATE DUALPOSE_VECTORS_DIR="${DUALPOSE_VECTORS_DIR}")
dualpose_set_warnings(dualpose_core_tests)
gtest_discover_tests(dualpose_core_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
if(DUALPOSE_BUILD_SERVICE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()
