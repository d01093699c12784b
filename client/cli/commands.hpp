#pragma once
/// @file cli/commands.hpp
/// The subcommands of `dualpose`. Each lives in cli/cmd_<name>.cpp and defines
///   void dualpose::cli::register_<name>(CLI::App& app);
/// which adds its subcommand (options and callback) to `app`. To add a subcommand, write its
/// file and append one line `X(name)` to the list below; main.cpp needs no edit.
///
/// A callback reports failure by throwing CLI::RuntimeError(exit_status) (see jsonl.hpp), or any
/// std::exception for a fatal error (main prints it and exits 2).

#include <CLI/CLI.hpp>

#define DUALPOSE_CLI_COMMANDS(X) \
  X(convert)                     \
  X(tangent)                     \
  X(integrate)                   \
  X(send)                        \
  X(echo)                        \
  X(set_pose)                    \
  X(status)                      \
  X(demo)                        \
  X(record)                      \
  X(play)                        \
  X(mcap)

namespace dualpose::cli {
#define DUALPOSE_CLI_DECLARE(name) void register_##name(CLI::App& app);
DUALPOSE_CLI_COMMANDS(DUALPOSE_CLI_DECLARE)
#undef DUALPOSE_CLI_DECLARE
}  // namespace dualpose::cli
