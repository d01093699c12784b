# dualposed, the service: configuration, transports, body registry, status (docs/protocol.md §Service).
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(foxglove)

# The configuration alone (file, flags, validation, printing): what the config fuzzer needs, without
# the transports (tests/fuzz builds it with clang and the sanitizers).
add_library(dualposed_config STATIC
  config_toml.cpp config_validate.cpp config_print.cpp command_line.cpp ros2/names.cpp)
target_include_directories(dualposed_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualposed_config PUBLIC dualpose::dds spdlog::spdlog tomlplusplus::tomlplusplus CLI11::CLI11)
dualpose_set_warnings(dualposed_config)

# Everything but main(), so that tests link the same code (tests/service).
add_library(dualposed_lib STATIC
  stats.cpp registry.cpp pipeline.cpp checkpoint.cpp state_topic.cpp recovery.cpp shard.cpp dds_sink.cpp twist_source.cpp
  service.cpp lcm_bridge.cpp lcm_udpm_input.cpp write_coalescer.cpp)
# The ROS 2 profile (issue 11): its own folder, globbed so that a new file needs no edit here.
file(GLOB DUALPOSE_ROS2_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros2/*.cpp)
list(REMOVE_ITEM DUALPOSE_ROS2_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ros2/names.cpp)  # in dualposed_config
target_sources(dualposed_lib PRIVATE ${DUALPOSE_ROS2_SOURCES})
target_include_directories(dualposed_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualposed_lib PUBLIC dualposed_config dualpose_foxglove dualpose::dds dualpose::lcm dualpose::idl_ros2 spdlog::spdlog tomlplusplus::tomlplusplus CLI11::CLI11 Threads::Threads)
dualpose_set_warnings(dualposed_lib)
# The main loop's wakeups and stop signals (service/signals.hpp).
target_sources(dualposed_lib PRIVATE signals.cpp)

add_executable(dualposed main.cpp)
target_link_libraries(dualposed PRIVATE dualposed_lib)
dualpose_set_warnings(dualposed)
install(TARGETS dualposed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
