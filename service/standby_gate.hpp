#pragma once
// `dualposed --standby` (README "Hot standby"), and a primary that found an active instance alive
// at its start: the sinks of a standby are closed until it takes over, so that it integrates every twist as the active
// instance does and publishes nothing. Opening is one relaxed store: the receive path keeps its lock-free,
// allocation-free shape.
#include "pose_sink.hpp"

#include <atomic>

namespace dualpose::service {

class StandbyGate {
 public:
  explicit StandbyGate(bool open) noexcept : open_(open) {}
  bool open() const noexcept { return open_.load(std::memory_order_relaxed); }
  void set_open() noexcept { open_.store(true, std::memory_order_relaxed); }
  /// Before the readers exist only: a primary that finds an active instance alive stands by.
  void set_closed() noexcept { open_.store(false, std::memory_order_relaxed); }

 private:
  std::atomic<bool> open_;
};

/// A sink that passes every update through while the gate is open, and none before.
class GatedSink final : public PoseSink {
 public:
  GatedSink(PoseSink& inner, const StandbyGate& gate) noexcept : inner_(inner), gate_(gate) {}
  PublishCount publish(const PoseUpdate& update) noexcept override {
    return gate_.open() ? inner_.publish(update) : PublishCount{};
  }
  void end_of_writes(std::int64_t now_ns) noexcept override {
    if (gate_.open()) inner_.end_of_writes(now_ns);
  }
  /// A standby published nothing, so it has no instance to dispose or unregister.
  void forget(const BodyName& body, Leave how) noexcept override {
    if (gate_.open()) inner_.forget(body, how);
  }

 private:
  PoseSink& inner_;
  const StandbyGate& gate_;
};

}  // namespace dualpose::service
