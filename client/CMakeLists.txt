# The client side: libraries other programs link (JSON forms, DDS and LCM adapters, reference
# motions, child processes) and the `dualpose` CLI. Each library globs its own folder so that a new
# file needs no edit here.
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# dualpose_client_library(<folder> <libraries>...): the static library dualpose_<folder> (alias
# dualpose::<folder>) of every .cpp in <folder>/, its headers included as "<folder>/name.hpp",
# linking <libraries> publicly.
function(dualpose_client_library folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  add_library(dualpose_${folder} STATIC ${sources})
  add_library(dualpose::${folder} ALIAS dualpose_${folder})
  target_include_directories(dualpose_${folder} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(dualpose_${folder} PUBLIC ${ARGN})
  dualpose_set_warnings(dualpose_${folder})
  dualpose_compile_in_batches(dualpose_${folder})
endfunction()

# Wire limits, defaults and the names of enumerations (header-only): shared by every library below,
# the CLI and the service.
add_library(dualpose_wire INTERFACE)
add_library(dualpose::wire ALIAS dualpose_wire)
target_include_directories(dualpose_wire INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_wire INTERFACE dualpose::core)

# JSON forms of docs/protocol.md §JSON forms and §Twist samples (poses, twists), with input validation.
file(GLOB DUALPOSE_JSON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/json/*.cpp)
add_library(dualpose_json STATIC ${DUALPOSE_JSON_SOURCES})
add_library(dualpose::json ALIAS dualpose_json)
target_include_directories(dualpose_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualpose_json PUBLIC dualpose::wire nlohmann_json::nlohmann_json)
dualpose_set_warnings(dualpose_json)

# Reference motions with closed-form twists and poses: `dualpose send --motion`, and bench/'s twist
# streams and ground truth.
dualpose_client_library(motions dualpose::core)

# The computation of `dualpose integrate`, line by line: the CLI and the Python module (python/).
dualpose_client_library(integrate dualpose::json)

# Child processes (posix_spawn, owned) and the stop flag of SIGINT/SIGTERM: the CLI, the process
# tests and the benchmarks that run the real binaries.
dualpose_client_library(process Threads::Threads)

# MCAP files (mcap.dev/spec, docs/mcap.md): writer, indexed reader, linear scan, recovery and the
# recorder's queue and writer thread; chunks compressed with Debian's libzstd and liblz4.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
dualpose_client_library(mcap PkgConfig::ZSTD PkgConfig::LZ4 Threads::Threads)
target_compile_definitions(dualpose_mcap PRIVATE DUALPOSE_VERSION="${PROJECT_VERSION}")

if(DUALPOSE_BUILD_SERVICE)
  # DDS adapters (RAII wrappers, wire <-> core conversions, twist publisher, pose subscriber).
  dualpose_client_library(dds dualpose::wire dualpose::idl_dds)
  # LCM adapters (RAII lcm_t, wire <-> core conversions).
  dualpose_client_library(lcm dualpose::wire dualpose::idl_lcm)
  # MCAP recordings of the DDS topics (docs/mcap.md): the layout (topics, schemas, the frames
  # channel), raw CDR readers and writers, capture, play, and a recording's inputs for integrate.
  include(${CMAKE_CURRENT_SOURCE_DIR}/recording/embed_text.cmake)
  file(GLOB DUALPOSE_ROS2_MSGS RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/idl/ros2/msg/*/msg/*.msg)
  dualpose_embed_text(OUT ${CMAKE_CURRENT_BINARY_DIR}/recording_embedded_text.cpp
                      FILES idl/dualpose.idl client/recording/schemas/FrameTransforms.json ${DUALPOSE_ROS2_MSGS})
  dualpose_client_library(recording dualpose::mcap dualpose::dds dualpose::json dualpose::idl_ros2)
  target_sources(dualpose_recording PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/recording_embedded_text.cpp)
  # frames.cpp specializes frames_of<Msg> after its declaration, which a batch would instantiate first.
  dualpose_compile_in_batches(dualpose_recording SKIP ${CMAKE_CURRENT_SOURCE_DIR}/recording/frames.cpp)
endif()

# The CLI: cli/main.cpp dispatches to one cli/cmd_<name>.cpp per subcommand. Everything but main()
# is a library, so that tests link the same code (the LCM process tests decode with its
# cli/lcm_transport.hpp).
file(GLOB DUALPOSE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM DUALPOSE_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
if(DUALPOSE_CLI_SOURCES AND DUALPOSE_BUILD_SERVICE)
  add_library(dualpose_cli_lib STATIC ${DUALPOSE_CLI_SOURCES})
  target_include_directories(dualpose_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(dualpose_cli_lib PUBLIC dualpose::json dualpose::integrate dualpose::motions dualpose::process CLI11::CLI11
    $<TARGET_NAME_IF_EXISTS:dualpose_dds> $<TARGET_NAME_IF_EXISTS:dualpose_lcm>
    $<TARGET_NAME_IF_EXISTS:dualpose_recording>)
  dualpose_set_warnings(dualpose_cli_lib)
  # Each subcommand's file parses CLI11 and nlohmann::json again (about 12 s of CPU each, most of
  # the CLI's build): in batches it builds in about a third of the time.
  dualpose_compile_in_batches(dualpose_cli_lib)
  add_executable(dualpose cli/main.cpp)
  target_link_libraries(dualpose PRIVATE dualpose_cli_lib)
  dualpose_set_warnings(dualpose)
  install(TARGETS dualpose RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
