# dualposed, the service (docs/design.md): one static library per folder, each with the folders it
# may use written out below. A header of service/ is included as "<folder>/<file>.hpp"; a folder's
# files include only their own folder's headers and those of the folders it DEPENDS on
# (tools/check_tree.py reads the DEPENDS lists here and enforces them; the link enforces them too,
# as each library links only what it declares). Only app/ sees everything.
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# dualposed_library(<folder> [DEPENDS <folder>...] [LIBS <target>...] [PRIVATE_LIBS <target>...]
#                   [SOURCES <extra source>...]): the static library dualposed_<folder> of every .cpp
# in <folder>/ (but main.cpp) and SOURCES, linking the libraries of the DEPENDS folders and LIBS
# publicly, PRIVATE_LIBS privately.
function(dualposed_library folder)
  cmake_parse_arguments(ARG "" "" "DEPENDS;LIBS;PRIVATE_LIBS;SOURCES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/${folder}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "/main\\.cpp$")
  add_library(dualposed_${folder} STATIC ${sources} ${ARG_SOURCES})
  target_include_directories(dualposed_${folder} PUBLIC ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  list(TRANSFORM ARG_DEPENDS PREPEND dualposed_ OUTPUT_VARIABLE depends)
  target_link_libraries(dualposed_${folder} PUBLIC ${depends} ${ARG_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  dualpose_set_warnings(dualposed_${folder})
  dualpose_compile_in_batches(dualposed_${folder})
endfunction()

# The configuration alone (file, flags, validation, printing): what the config fuzzer needs.
dualposed_library(config
  LIBS dualpose::core dualpose::wire dualpose::dds spdlog::spdlog tomlplusplus::tomlplusplus CLI11::CLI11)
# The receive path, transport-agnostic: admission, the body registry, integration, the sinks'
# interface, catch-up and idle expiry, counters.
dualposed_library(pipeline LIBS dualpose::core dualpose::wire spdlog::spdlog Threads::Threads)
# What survives: the checkpoint file, the state topic, restart replay, the hot standby.
dualposed_library(state DEPENDS pipeline config LIBS dualpose::dds)
# Several instances splitting the bodies over the state topic.
dualposed_library(shard DEPENDS pipeline state config LIBS dualpose::dds)
# The transports: each turns its wire into the pipeline's calls and back, and knows nothing of the others.
dualposed_library(dds_transport DEPENDS pipeline LIBS dualpose::dds)
dualposed_library(lcm_transport DEPENDS pipeline LIBS dualpose::lcm dualpose::dds)
dualposed_library(ros2 DEPENDS pipeline LIBS dualpose::dds dualpose::idl_ros2)
add_subdirectory(foxglove)  # dualposed_foxglove: DEPENDS pipeline (the web view and schemas embedded)
# The ROS 2 profile's messages (tf, odometry as CDR) as Foxglove channels: where the two meet.
dualposed_library(foxglove_ros2 DEPENDS foxglove ros2)
# The flight recorder (`--record`): what the pipeline integrated and published, into MCAP files
# of `dualpose record`'s layout (client/recording).
dualposed_library(flight_recorder DEPENDS pipeline config LIBS dualpose::recording)
# The process: assembly of the parts, the main loop, signals, status.
dualposed_library(app
  DEPENDS config pipeline state shard dds_transport lcm_transport ros2 foxglove foxglove_ros2 flight_recorder
  LIBS dualpose::dds dualpose::lcm)

add_executable(dualposed app/main.cpp)
target_link_libraries(dualposed PRIVATE dualposed_app)
dualpose_set_warnings(dualposed)
install(TARGETS dualposed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
