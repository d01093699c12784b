// dualposed: docs/protocol.md §Service. A bad configuration is one line on stderr and exit status 2;
// a failure after start (DDS setup) is one line and status 1.
#include "app/service.hpp"
#include "config/config.hpp"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  using namespace dualpose::service;
  CommandLine cl;
  try {
    cl = parse_command_line(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dualposed: configuration error: %s\n", e.what());
    return 2;
  }
  if (cl.exit_now) return cl.exit_code;
  try {
    return run(cl.config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dualposed: %s\n", e.what());
    return 1;
  }
}
