#pragma once
/// @file process/stop_signal.hpp
/// SIGINT and SIGTERM as a flag that the streaming subcommands poll (`dualpose send`, `echo`,
/// `demo`): Ctrl-C ends them between two samples, never in the middle of a write.

#include <chrono>

namespace dualpose::process {

/// Installs SIGINT and SIGTERM handlers that only set a flag (and SIGPIPE ignored).
void install_stop_handlers();
/// True once SIGINT or SIGTERM arrived (or request_stop() was called).
bool stop_requested() noexcept;
void request_stop() noexcept;
/// Sleeps at most `d`, returning early (false) when a stop is requested.
bool sleep_unless_stopped(std::chrono::nanoseconds d);

}  // namespace dualpose::process
