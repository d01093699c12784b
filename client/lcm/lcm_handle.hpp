#pragma once
/// @file lcm_handle.hpp
/// One owner for an `lcm_t`: created from a URL (setup errors throw with the URL in the message),
/// destroyed in the destructor; raw subscriptions whose handlers see the bytes, so that decoding
/// (and counting what does not decode) is ours rather than the generated code's.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <lcm/lcm.h>

#include "lcm/channels.hpp"

namespace dualpose::lcm {

/// An LCM instance (one socket set, one receive queue).
///
/// Threads: publish() may be called from any thread (liblcm serializes it). handle() and
/// subscribe() / Subscription destruction belong to one thread, the one that dispatches.
class Lcm {
 public:
  /// Raw message handler: the encoded bytes and the receive time (us since the epoch, LCM's clock).
  using RawHandler = std::function<void(std::span<const std::uint8_t> bytes, std::int64_t recv_utime)>;

  /// A subscription; unsubscribes when destroyed. Must not outlive its Lcm.
  class Subscription {
   public:
    Subscription() noexcept;
    Subscription(Subscription&& other) noexcept;
    Subscription& operator=(Subscription&& other) noexcept;
    Subscription(const Subscription&) = delete;
    Subscription& operator=(const Subscription&) = delete;
    ~Subscription();

    /// Handler exceptions caught at the C boundary (an exception must never unwind through liblcm).
    std::uint64_t handler_exceptions() const noexcept;

   private:
    friend class Lcm;
    struct Entry;
    void reset() noexcept;
    lcm_t* lcm_ = nullptr;
    lcm_subscription_t* sub_ = nullptr;
    std::unique_ptr<Entry> entry_;
  };

  /// @throws std::runtime_error naming the URL when liblcm cannot create the instance (bad URL,
  /// unknown provider, no multicast route).
  explicit Lcm(std::string_view url = wire::kDefaultLcmUrl);
  ~Lcm();
  Lcm(const Lcm&) = delete;
  Lcm& operator=(const Lcm&) = delete;
  Lcm(Lcm&&) = delete;
  Lcm& operator=(Lcm&&) = delete;

  const std::string& url() const noexcept { return url_; }
  /// The file descriptor that becomes readable when a message is waiting (for poll/select).
  int fileno() const noexcept;
  lcm_t* get() const noexcept { return lcm_; }

  /// Waits at most `timeout` for a message and dispatches every handler of the first one that
  /// arrives. Returns > 0 when a message was handled, 0 on timeout, < 0 on a liblcm error.
  int handle(std::chrono::milliseconds timeout) noexcept;

  /// Sends `bytes` on `channel`. Returns false when liblcm reports a failure (never throws).
  bool publish(const char* channel, std::span<const std::uint8_t> bytes) noexcept;

  /// Subscribes `handler` to `channel` (an LCM channel regex; the contract's names are literal).
  /// `queue_capacity` > 0 bounds liblcm's per-subscription receive queue (messages beyond it are
  /// dropped by liblcm); 0 keeps liblcm's default (30).
  /// @throws std::runtime_error when liblcm refuses the subscription.
  [[nodiscard]] Subscription subscribe(const std::string& channel, RawHandler handler, int queue_capacity = 0);

 private:
  std::string url_;
  lcm_t* lcm_ = nullptr;
};

}  // namespace dualpose::lcm
