#pragma once
/// @file process/child_process.hpp
/// Started programs, owned: `dualpose demo` runs dualposed and a twist source beside its live view,
/// the integration tests and the LCM bridge benchmark run the real binaries.

#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

namespace dualpose::process {

/// One started program (posix_spawn). The destructor kills it (SIGKILL) and reaps it if it is
/// still running, so that no child outlives its owner.
class ChildProcess {
 public:
  struct Options {
    /// Files for the standard streams; empty: inherit the parent's. stdin "" inherits too; use
    /// "/dev/null" for none.
    std::string stdin_path, stdout_path, stderr_path;
    /// Environment variables set (name, value) on top of the parent's environment.
    std::vector<std::pair<std::string, std::string>> env;
  };
  /// Starts argv[0] (a path) with argv. Throws std::runtime_error if it cannot be started.
  ChildProcess(const std::vector<std::string>& argv, const Options& options);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&&) = delete;

  pid_t pid() const noexcept { return pid_; }
  /// Sends `signal` unless the child has been reaped.
  void signal(int signal) const noexcept;
  /// Waits at most `timeout` for the child to end; its exit status (128 + n for a signal n),
  /// or nullopt if it still runs. Once reaped, returns the same status at once.
  std::optional<int> wait_for(std::chrono::milliseconds timeout);
  /// SIGINT, then up to `grace` for a clean exit, then SIGKILL; the exit status.
  int stop(std::chrono::milliseconds grace);
  bool running();

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

/// The directory of the running executable (/proc/self/exe), e.g. ".../build/bin".
std::string executable_dir();

}  // namespace dualpose::process
