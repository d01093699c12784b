#include "lcm/lcm_handle.hpp"

#include <atomic>
#include <stdexcept>
#include <utility>

namespace dualpose::lcm {

struct Lcm::Subscription::Entry {
  RawHandler handler;
  std::atomic<std::uint64_t> exceptions{0};

  // The C callback: liblcm is C, so nothing may unwind through it.
  static void trampoline(const lcm_recv_buf_t* rbuf, const char* /*channel*/, void* user) noexcept {
    auto* self = static_cast<Entry*>(user);
    try {
      self->handler(std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(rbuf->data), rbuf->data_size),
                    rbuf->recv_utime);
    } catch (...) {
      self->exceptions.fetch_add(1, std::memory_order_relaxed);
    }
  }
};

Lcm::Subscription::Subscription() noexcept = default;

Lcm::Subscription::Subscription(Subscription&& other) noexcept
    : lcm_(std::exchange(other.lcm_, nullptr)),
      sub_(std::exchange(other.sub_, nullptr)),
      entry_(std::move(other.entry_)) {}

Lcm::Subscription& Lcm::Subscription::operator=(Subscription&& other) noexcept {
  if (this != &other) {
    reset();
    lcm_ = std::exchange(other.lcm_, nullptr);
    sub_ = std::exchange(other.sub_, nullptr);
    entry_ = std::move(other.entry_);
  }
  return *this;
}

Lcm::Subscription::~Subscription() { reset(); }

void Lcm::Subscription::reset() noexcept {
  if (lcm_ && sub_) lcm_unsubscribe(lcm_, sub_);
  lcm_ = nullptr;
  sub_ = nullptr;
  entry_.reset();
}

std::uint64_t Lcm::Subscription::handler_exceptions() const noexcept {
  return entry_ ? entry_->exceptions.load(std::memory_order_relaxed) : 0;
}

Lcm::Lcm(std::string_view url) : url_(url) {
  lcm_ = lcm_create(url_.c_str());
  if (!lcm_)
    throw std::runtime_error("lcm: cannot open '" + url_ + "' (expected e.g. " + std::string(wire::kDefaultLcmUrl) +
                             " or memq://; for udpm the host needs a multicast route)");
}

Lcm::~Lcm() { lcm_destroy(lcm_); }

int Lcm::fileno() const noexcept { return lcm_get_fileno(lcm_); }

int Lcm::handle(std::chrono::milliseconds timeout) noexcept {
  return lcm_handle_timeout(lcm_, static_cast<int>(timeout.count()));
}

bool Lcm::publish(const char* channel, std::span<const std::uint8_t> bytes) noexcept {
  return lcm_publish(lcm_, channel, bytes.data(), static_cast<unsigned int>(bytes.size())) == 0;
}

Lcm::Subscription Lcm::subscribe(const std::string& channel, RawHandler handler, int queue_capacity) {
  if (!handler) throw std::invalid_argument("lcm: subscribe to '" + channel + "' without a handler");
  Subscription s;
  s.entry_ = std::make_unique<Subscription::Entry>();
  s.entry_->handler = std::move(handler);
  s.sub_ = lcm_subscribe(lcm_, channel.c_str(), &Subscription::Entry::trampoline, s.entry_.get());
  if (!s.sub_) throw std::runtime_error("lcm: cannot subscribe to '" + channel + "' on '" + url_ + "'");
  s.lcm_ = lcm_;
  if (queue_capacity > 0 && lcm_subscription_set_queue_capacity(s.sub_, queue_capacity) != 0)
    throw std::runtime_error("lcm: cannot set the queue capacity of '" + channel + "'");
  return s;
}

}  // namespace dualpose::lcm
