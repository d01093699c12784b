#pragma once
/// @file twist_publisher.hpp
/// Publishes twist samples (docs/protocol.md §Twist samples) as twist_t on DUALPOSE_TWIST (or another channel).

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

#include <dualpose/integrator.hpp>

#include "lcm/codec.hpp"
#include "lcm/lcm_handle.hpp"

namespace dualpose::lcm {

class TwistPublisher {
 public:
  explicit TwistPublisher(Lcm& lcm, std::string channel = std::string(kTwistChannel));

  /// Validates (name <= wire::kMaxNameBytes, finite twist), encodes and sends. Returns kNone on success;
  /// every failure is also counted. Not thread-safe (one encode buffer): one publisher a thread.
  WireError publish(std::string_view body, const TwistSample& s) noexcept;

  const std::string& channel() const noexcept { return channel_; }
  std::uint64_t published() const noexcept { return published_.load(std::memory_order_relaxed); }
  std::uint64_t failed() const noexcept { return failed_.load(std::memory_order_relaxed); }

 private:
  Lcm& lcm_;
  std::string channel_;
  twist_t msg_{};
  EncodeBuffer buf_{};
  std::atomic<std::uint64_t> published_{0}, failed_{0};
};

}  // namespace dualpose::lcm
