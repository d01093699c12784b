#pragma once
/// @file subscriber.hpp
/// A typed LCM subscription: raw bytes -> checked decode -> handler; what does not decode is
/// counted by reason (and reported to an optional error handler), never thrown.

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "lcm/codec.hpp"
#include "lcm/lcm_handle.hpp"

namespace dualpose::lcm {

/// Receive counters, safe to read from any thread (relaxed atomics, written by the dispatcher).
struct RxCounters {
  std::atomic<std::uint64_t> accepted{0};
  std::array<std::atomic<std::uint64_t>, kWireErrorCount> rejected{};

  std::uint64_t rejected_total() const noexcept {
    std::uint64_t n = 0;
    for (const auto& r : rejected) n += r.load(std::memory_order_relaxed);
    return n;
  }
  std::uint64_t rejected_for(WireError e) const noexcept {
    return rejected[static_cast<std::size_t>(e)].load(std::memory_order_relaxed);
  }
};

/// Checked decoding of one message type, with counts: what decodes goes to the handler, what does
/// not is counted by reason (and reported to the error handler). Subscriber feeds it from liblcm; a
/// reader of its own socket (the service's udpm twist input) feeds it the same way.
template <TopLevelMessage Msg>
class Decoder {
 public:
  /// Called on the dispatching thread with a validated message (valid only during the call).
  using Handler = std::function<void(const Msg& msg, std::int64_t recv_utime)>;
  /// Called on the dispatching thread for each refused message, after it was counted.
  using ErrorHandler = std::function<void(WireError why, std::string_view channel)>;

  Decoder(std::string channel, Handler on_msg, ErrorHandler on_error = {})
      : channel_(std::move(channel)), on_msg_(std::move(on_msg)), on_error_(std::move(on_error)) {}

  /// The encoded bytes of one message on channel().
  void operator()(std::span<const std::uint8_t> bytes, std::int64_t recv_utime) {
    const WireError e = decode(bytes, msg_);
    if (e != WireError::kNone) return refuse(e);
    counters_.accepted.fetch_add(1, std::memory_order_relaxed);
    if (on_msg_) on_msg_(msg_, recv_utime);
  }
  /// A message on channel() refused for `why` before decoding (e.g. one too long for the type).
  void refuse(WireError why) {
    counters_.rejected[static_cast<std::size_t>(why)].fetch_add(1, std::memory_order_relaxed);
    if (on_error_) on_error_(why, channel_);
  }

  const std::string& channel() const noexcept { return channel_; }
  const RxCounters& counters() const noexcept { return counters_; }

 private:
  std::string channel_;
  Handler on_msg_;
  ErrorHandler on_error_;
  Msg msg_{};  // reused: its body string keeps its capacity
  RxCounters counters_;
};

/// A typed subscription: liblcm -> Decoder.
template <TopLevelMessage Msg>
class Subscriber {
 public:
  using Handler = typename Decoder<Msg>::Handler;
  using ErrorHandler = typename Decoder<Msg>::ErrorHandler;

  /// @throws std::runtime_error when liblcm refuses the subscription.
  Subscriber(Lcm& lcm, std::string channel, Handler on_msg, ErrorHandler on_error = {}, int queue_capacity = 0)
      : decoder_(std::move(channel), std::move(on_msg), std::move(on_error)) {
    sub_ = lcm.subscribe(
        decoder_.channel(), [this](std::span<const std::uint8_t> bytes, std::int64_t t) { decoder_(bytes, t); },
        queue_capacity);
  }
  /// On the contract's channel for Msg.
  Subscriber(Lcm& lcm, Handler on_msg, ErrorHandler on_error = {})
      : Subscriber(lcm, std::string(default_channel<Msg>()), std::move(on_msg), std::move(on_error)) {}

  // The liblcm subscription points at this object.
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  const std::string& channel() const noexcept { return decoder_.channel(); }
  const RxCounters& counters() const noexcept { return decoder_.counters(); }
  /// Exceptions thrown by the handlers (caught before they reach liblcm).
  std::uint64_t handler_exceptions() const noexcept { return sub_.handler_exceptions(); }

 private:
  Decoder<Msg> decoder_;
  Lcm::Subscription sub_;  // last: unsubscribed before the decoder goes
};

}  // namespace dualpose::lcm
