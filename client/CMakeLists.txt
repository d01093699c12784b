# The client side: libraries other programs link (JSON forms, DDS and LCM adapters) and the
# `dualpose` CLI. Each library globs its own folder so that a new file needs no edit here.
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# Wire limits, defaults and the names of enumerations (header-only): shared by every library below,
# the CLI and the service.
add_library(dualpose_wire INTERFACE)
add_library(dualpose::wire ALIAS dualpose_wire)
target_include_directories(dualpose_wire INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_wire INTERFACE dualpose::core)

# JSON forms of CONTRACT section 1 and 3 (poses, twists), with input validation.
file(GLOB DUALPOSE_JSON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/json/*.cpp)
add_library(dualpose_json STATIC ${DUALPOSE_JSON_SOURCES})
add_library(dualpose::json ALIAS dualpose_json)
target_include_directories(dualpose_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_json PUBLIC dualpose::wire nlohmann_json::nlohmann_json)
dualpose_set_warnings(dualpose_json)

if(DUALPOSE_BUILD_SERVICE)
  # DDS adapters (RAII wrappers, wire <-> core conversions, twist publisher, pose subscriber).
  file(GLOB DUALPOSE_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dds/*.cpp)
  if(DUALPOSE_DDS_SOURCES)
    add_library(dualpose_dds STATIC ${DUALPOSE_DDS_SOURCES})
    add_library(dualpose::dds ALIAS dualpose_dds)
    target_include_directories(dualpose_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(dualpose_dds PUBLIC dualpose::wire dualpose::idl_dds)
    dualpose_set_warnings(dualpose_dds)
  endif()
  # LCM adapters (RAII lcm_t, wire <-> core conversions).
  file(GLOB DUALPOSE_LCM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lcm/*.cpp)
  if(DUALPOSE_LCM_SOURCES)
    add_library(dualpose_lcm STATIC ${DUALPOSE_LCM_SOURCES})
    add_library(dualpose::lcm ALIAS dualpose_lcm)
    target_include_directories(dualpose_lcm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(dualpose_lcm PUBLIC dualpose::wire dualpose::idl_lcm)
    dualpose_set_warnings(dualpose_lcm)
  endif()
endif()

# The CLI: cli/main.cpp dispatches to one cli/cmd_<name>.cpp per subcommand.
file(GLOB DUALPOSE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(DUALPOSE_CLI_SOURCES AND DUALPOSE_BUILD_SERVICE)
  add_executable(dualpose ${DUALPOSE_CLI_SOURCES})
  target_link_libraries(dualpose PRIVATE dualpose::json CLI11::CLI11
    $<TARGET_NAME_IF_EXISTS:dualpose_dds> $<TARGET_NAME_IF_EXISTS:dualpose_lcm>)
  dualpose_set_warnings(dualpose)
  install(TARGETS dualpose RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
