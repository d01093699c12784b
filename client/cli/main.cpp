// dualpose: the client CLI. Dispatches to the subcommands listed in commands.hpp.
#include <exception>
#include <iostream>

#include "cli/commands.hpp"

int main(int argc, char** argv) {
  // Everything inside the try: declaring the options can throw too (CLI11 refuses a bad
  // declaration), and an exception leaving main() ends the process without a message.
  try {
    CLI::App app{"dualpose: rigid-body poses and twists as JSON lines (see docs/protocol.md §CLI)"};
    app.require_subcommand(1);
#define DUALPOSE_CLI_REGISTER(name) dualpose::cli::register_##name(app);
    DUALPOSE_CLI_COMMANDS(DUALPOSE_CLI_REGISTER)
#undef DUALPOSE_CLI_REGISTER
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
  } catch (const std::exception& e) {
    std::cerr << "dualpose: error: " << e.what() << '\n';
    return 2;
  } catch (...) {
    std::cerr << "dualpose: error: an unknown exception\n";
    return 2;
  }
  return 0;
}
