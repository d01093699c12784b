#pragma once
// `dualposed --standby` (docs/state-and-recovery.md §Hot standby), and a primary that found an
// active instance alive at its start: a standby integrates every twist as the active instance does
// and publishes nothing until it takes over. The gate is the admission's word on publishing: the
// pipeline reads it under its lock before every publication, a catch-up's included, so nothing
// leaves a standby whatever the moment a reader matches. Opening it is one relaxed store.
#include "pipeline/admission.hpp"

#include <atomic>

namespace dualpose::service {

class StandbyGate final : public Admission {
 public:
  explicit StandbyGate(bool open) noexcept : open_(open) {}
  bool publishing() const noexcept override { return open_.load(std::memory_order_relaxed); }
  /// The take-over: from now on poses leave (the caller then catches every sink up).
  void open() noexcept { open_.store(true, std::memory_order_relaxed); }
  /// Before the readers exist only: a primary that finds an active instance alive stands by.
  void close() noexcept { open_.store(false, std::memory_order_relaxed); }

 private:
  std::atomic<bool> open_;
};

}  // namespace dualpose::service
