#pragma once
/// @file cli/cmd_echo.hpp
/// `dualpose echo`, also run in-process by `dualpose demo` as its live view.

#include <cstdint>
#include <string>

#include "cli/transport.hpp"

namespace dualpose::cli {

struct EchoOptions {
  TransportOptions transport;
  std::string topic = wire::to_string(wire::PoseKind::DualQuaternion);  ///< a pose topic name (docs/protocol.md §DDS)
  std::string body;                                                     ///< only this body; empty: every body
  int order = 0;                                                        ///< rodrigues: only this order; 0: every order
  std::uint64_t count = 0;                                              ///< stop after this many poses; 0: no limit
  double timeout_s = 0.0;                                               ///< give up after this long; 0: no limit
  bool live = false;        ///< a table with per-body rates instead of JSON lines
  double duration_s = 0.0;  ///< live: stop after this long (demo); 0: no limit
  bool quiet = false;       ///< no "matched" line on stderr
};

/// Runs until --count, --timeout, --duration or Ctrl-C. Returns the exit status: 0, or 1 when
/// --count poses did not arrive before --timeout.
int run_echo(const EchoOptions& options);

}  // namespace dualpose::cli
