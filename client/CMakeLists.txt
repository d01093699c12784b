# The client side: libraries other programs link (JSON forms, DDS and LCM adapters) and the
# `dualpose` CLI. Each library globs its own folder so that a new file needs no edit here.
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# JSON forms of CONTRACT section 1 and 3 (poses, twists), with input validation.
file(GLOB DUALPOSE_JSON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/json/*.cpp)
add_library(dualpose_json STATIC ${DUALPOSE_JSON_SOURCES})
add_library(dualpose::json ALIAS dualpose_json)
target_include_directories(dualpose_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_json PUBLIC dualpose::core nlohmann_json::nlohmann_json)
dualpose_set_warnings(dualpose_json)

# Reference motions with closed-form twists and poses: `dualpose send --motion`, and bench/'s twist
# streams and ground truth.
file(GLOB DUALPOSE_MOTIONS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/motions/*.cpp)
add_library(dualpose_motions STATIC ${DUALPOSE_MOTIONS_SOURCES})
add_library(dualpose::motions ALIAS dualpose_motions)
target_include_directories(dualpose_motions PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_motions PUBLIC dualpose::core)
dualpose_set_warnings(dualpose_motions)

# Child processes (posix_spawn, owned) and the stop flag of SIGINT/SIGTERM: the CLI, the process
# tests and the benchmarks that run the real binaries.
find_package(Threads REQUIRED)
file(GLOB DUALPOSE_PROCESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/process/*.cpp)
add_library(dualpose_process STATIC ${DUALPOSE_PROCESS_SOURCES})
add_library(dualpose::process ALIAS dualpose_process)
target_include_directories(dualpose_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_process PUBLIC Threads::Threads)
dualpose_set_warnings(dualpose_process)

if(DUALPOSE_BUILD_SERVICE)
  # DDS adapters (RAII wrappers, wire <-> core conversions, twist publisher, pose subscriber).
  file(GLOB DUALPOSE_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dds/*.cpp)
  if(DUALPOSE_DDS_SOURCES)
    add_library(dualpose_dds STATIC ${DUALPOSE_DDS_SOURCES})
    add_library(dualpose::dds ALIAS dualpose_dds)
    target_include_directories(dualpose_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(dualpose_dds PUBLIC dualpose::core dualpose::idl_dds)
    dualpose_set_warnings(dualpose_dds)
  endif()
  # LCM adapters (RAII lcm_t, wire <-> core conversions).
  file(GLOB DUALPOSE_LCM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lcm/*.cpp)
  if(DUALPOSE_LCM_SOURCES)
    add_library(dualpose_lcm STATIC ${DUALPOSE_LCM_SOURCES})
    add_library(dualpose::lcm ALIAS dualpose_lcm)
    target_include_directories(dualpose_lcm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(dualpose_lcm PUBLIC dualpose::core dualpose::idl_lcm)
    dualpose_set_warnings(dualpose_lcm)
  endif()
endif()

# The CLI: cli/main.cpp dispatches to one cli/cmd_<name>.cpp per subcommand. Everything but main()
# is a library, so that tests link the same code (the LCM process tests decode with its
# cli/lcm_transport.hpp).
file(GLOB DUALPOSE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM DUALPOSE_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
if(DUALPOSE_CLI_SOURCES AND DUALPOSE_BUILD_SERVICE)
  add_library(dualpose_cli_lib STATIC ${DUALPOSE_CLI_SOURCES})
  target_include_directories(dualpose_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(dualpose_cli_lib PUBLIC dualpose::json dualpose::motions dualpose::process CLI11::CLI11
    $<TARGET_NAME_IF_EXISTS:dualpose_dds> $<TARGET_NAME_IF_EXISTS:dualpose_lcm>)
  dualpose_set_warnings(dualpose_cli_lib)
  add_executable(dualpose cli/main.cpp)
  target_link_libraries(dualpose PRIVATE dualpose_cli_lib)
  dualpose_set_warnings(dualpose)
  install(TARGETS dualpose RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
