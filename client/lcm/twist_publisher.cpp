#include "lcm/twist_publisher.hpp"

#include "lcm/convert.hpp"

namespace dualpose::lcm {

TwistPublisher::TwistPublisher(Lcm& lcm, std::string channel) : lcm_(lcm), channel_(std::move(channel)) {}

WireError TwistPublisher::publish(std::string_view body, const TwistSample& s) noexcept {
  WireError e = WireError::kNone;
  if (body.size() > wire::kMaxNameBytes) {
    e = WireError::kNameTooLong;  // checked before the copy into msg_
  } else {
    to_wire(body, s, msg_);
    const std::size_t n = encode(msg_, buf_, &e);
    if (e == WireError::kNone && !lcm_.publish(channel_.c_str(), std::span(buf_.data(), n)))
      e = WireError::kPublishFailed;
  }
  (e == WireError::kNone ? published_ : failed_).fetch_add(1, std::memory_order_relaxed);
  return e;
}

}  // namespace dualpose::lcm
