cmake_minimum_required(VERSION 3.22)
project(dualpose VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Rigid-body kinematics on the wire: dual twists in, poses out")

option(DUALPOSE_BUILD_TESTS   "Build the GoogleTest suites"                    ON)
option(DUALPOSE_BUILD_BENCH   "Build the Google Benchmark binaries"            ON)
option(DUALPOSE_BUILD_SERVICE "Build the DDS/LCM service and the client CLI"  ON)
option(DUALPOSE_SANITIZE      "Build with AddressSanitizer and UBSan"          OFF)
option(DUALPOSE_BUILD_PYTHON  "Build the Python module (import dualpose; needs the service's DDS client)" ON)
option(DUALPOSE_BUILD_FUZZ    "Build the libFuzzer harnesses (clang; own build dir)" OFF)
# Targets whose files each parse the same heavy headers again (the core's tests: Eigen; the CLI:
# CLI11 and nlohmann::json) compile in batches; OFF compiles file by file, quicker after editing one.
option(DUALPOSE_UNITY         "Compile the heaviest targets in batches (unity build)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # compile_commands.json, for tools/tidy.sh
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

include(GNUInstallDirs)
include(cmake/Warnings.cmake)
include(cmake/Batches.cmake)
if(DUALPOSE_BUILD_FUZZ)
  include(cmake/Fuzz.cmake)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# ---- the math core: header-only, Eigen only -------------------------------------------------
add_library(dualpose_core INTERFACE)
add_library(dualpose::core ALIAS dualpose_core)
target_include_directories(dualpose_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dualpose_core INTERFACE Eigen3::Eigen)
target_compile_features(dualpose_core INTERFACE cxx_std_17)
set_target_properties(dualpose_core PROPERTIES EXPORT_NAME core)

if(DUALPOSE_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(client)
if(DUALPOSE_BUILD_SERVICE)
  add_subdirectory(idl)
  add_subdirectory(service)
  if(DUALPOSE_BUILD_PYTHON)
    add_subdirectory(python)
  endif()
endif()
if(DUALPOSE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(DUALPOSE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DUALPOSE_BUILD_TESTS OR DUALPOSE_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)  # libFuzzer harnesses, and their corpora replayed as tests
endif()

# ---- install and package config ---------------------------------------------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/dualpose DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS dualpose_core EXPORT dualposeTargets)
install(EXPORT dualposeTargets NAMESPACE dualpose:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dualpose)
configure_package_config_file(cmake/dualposeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/dualposeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dualpose)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dualposeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dualposeConfig.cmake ${PROJECT_BINARY_DIR}/dualposeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dualpose)
