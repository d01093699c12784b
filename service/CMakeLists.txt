# dualposed, the service: configuration, transports, body registry, status (CONTRACT section 6).
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Everything but main(), so that tests link the same code (tests/service).
add_library(dualposed_lib STATIC
  config_toml.cpp config_validate.cpp config_print.cpp command_line.cpp
  stats.cpp registry.cpp pipeline.cpp dds_sink.cpp twist_source.cpp service.cpp lcm_bridge.cpp write_coalescer.cpp)
target_include_directories(dualposed_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualposed_lib PUBLIC dualpose::dds dualpose::lcm spdlog::spdlog tomlplusplus::tomlplusplus CLI11::CLI11 Threads::Threads)
dualpose_set_warnings(dualposed_lib)

add_executable(dualposed main.cpp)
target_link_libraries(dualposed PRIVATE dualposed_lib)
dualpose_set_warnings(dualposed)
install(TARGETS dualposed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
