#include "lcm/pose_subscriber.hpp"

namespace dualpose::lcm {

namespace {

constexpr std::string_view kPosePrefix = "DUALPOSE_POSE_";

std::string channel_for(std::string_view contract_channel, const std::string& prefix) {
  if (prefix.empty()) return std::string(contract_channel);
  return prefix + std::string(contract_channel.substr(kPosePrefix.size()));
}

template <class Msg, class Handler>
void open(std::optional<Subscriber<Msg>>& slot, Lcm& lcm, const Handler& handler, const PoseHandlers& all,
          const std::string& prefix) {
  if (handler) slot.emplace(lcm, channel_for(default_channel<Msg>(), prefix), handler, all.error);
}

}  // namespace

PoseSubscriber::PoseSubscriber(Lcm& lcm, PoseHandlers handlers, const std::string& channel_prefix)
    : handlers_(std::move(handlers)) {
  open(dual_quaternion_, lcm, handlers_.dual_quaternion, handlers_, channel_prefix);
  open(dual_tensor_, lcm, handlers_.dual_tensor, handlers_, channel_prefix);
  open(position_quaternion_, lcm, handlers_.position_quaternion, handlers_, channel_prefix);
  open(rodrigues_, lcm, handlers_.rodrigues, handlers_, channel_prefix);
  open(screw_, lcm, handlers_.screw, handlers_, channel_prefix);
}

template <class F>
void PoseSubscriber::for_each(F&& f) const {
  auto visit = [&](const auto& slot) {
    if (slot) f(slot->counters());
  };
  visit(dual_quaternion_);
  visit(dual_tensor_);
  visit(position_quaternion_);
  visit(rodrigues_);
  visit(screw_);
}

std::uint64_t PoseSubscriber::accepted() const noexcept {
  std::uint64_t n = 0;
  for_each([&](const RxCounters& c) { n += c.accepted.load(std::memory_order_relaxed); });
  return n;
}

std::uint64_t PoseSubscriber::rejected() const noexcept {
  std::uint64_t n = 0;
  for_each([&](const RxCounters& c) { n += c.rejected_total(); });
  return n;
}

std::uint64_t PoseSubscriber::rejected_for(WireError e) const noexcept {
  std::uint64_t n = 0;
  for_each([&](const RxCounters& c) { n += c.rejected_for(e); });
  return n;
}

}  // namespace dualpose::lcm
