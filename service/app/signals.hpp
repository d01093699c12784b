#pragma once
// The main loop's wakeups: an eventfd that a signal handler or a DDS listener may write, and
// SIGINT/SIGTERM handled for exactly as long as the service runs.
#include <csignal>

namespace dualpose::service {

/// Wakes the main loop from a signal handler or a DDS listener: an eventfd, whose write(2) is
/// async-signal-safe (a condition variable's notify is not).
class Waker {
 public:
  /// @throws std::runtime_error if the eventfd cannot be made.
  Waker();
  ~Waker();
  Waker(const Waker&) = delete;
  Waker& operator=(const Waker&) = delete;

  void wake() const noexcept;
  /// Waits until woken or `timeout_ms` passes, and clears the wakeups; true if it was woken.
  bool wait(int timeout_ms) const noexcept;

 private:
  int fd_;
};

/// SIGINT and SIGTERM set a stop flag and wake `waker`, while this object lives. The destructor
/// puts back the handlers it replaced, also when the service's setup throws after it was made, so
/// that no handler outlives the Waker it points at. One at a time in a process.
class StopSignals {
 public:
  /// Clears the stop flag and installs the handlers. @throws std::logic_error if another StopSignals
  /// is alive, std::runtime_error if sigaction(2) fails (nothing stays installed then).
  explicit StopSignals(const Waker& waker);
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// True once SIGINT or SIGTERM arrived since the constructor.
  bool stop_requested() const noexcept;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

}  // namespace dualpose::service
