#include "dds_transport/dds_pose_sink.hpp"

#include "dds/convert.hpp"

#include <algorithm>

namespace dualpose::service {

DdsPoseSink::DdsPoseSink(const dds::Participant& participant, const dds::TopicNames& names,
                         const std::vector<wire::PoseKind>& kinds, const std::vector<int>& rodrigues_orders,
                         std::chrono::nanoseconds coalesce_window, std::function<void()> wake)
    : wake_(std::move(wake)), coalescer_(coalesce_window, [this] { flush(); }) {
  // Writers take the batching setting when created (and dds_write_set_batch also pushes it down
  // to existing ones): set it first.
  dds_write_set_batch(coalescer_.coalescing());
  for (int n : rodrigues_orders) orders_.push_back(&cayley_order(n));
  const wire::PoseKindMask offered = wire::mask_of(kinds);
  // Only idle expiry says a body is gone (Leave::Gone disposes). A body handed to another shard
  // (Leave::Moved unregisters) or a service that stops has not left: with DDS's default, unregistering
  // or deleting the writer would dispose its instances too.
  dds::Qos qos = dds::pose_qos();
  qos.autodispose(false);
  wire::for_each_pose_kind([&](auto kind) {
    constexpr wire::PoseKind K = decltype(kind)::value;
    if (!(offered & wire::bit(K))) return;
    writers_.get<K>().emplace(participant, names.pose(K), qos, [this](std::int32_t, std::int32_t change) {
      if (change <= 0) return;
      pending_.fetch_or(wire::bit(K), std::memory_order_relaxed);
      if (wake_) wake_();
    });
  });
}

template <class Self, class F>
void DdsPoseSink::for_each_writer(Self& self, F&& f) {
  wire::for_each_pose_kind([&](auto kind) {
    if (auto& writer = self.writers_.template get<decltype(kind)::value>()) f(decltype(kind)::value, *writer);
  });
}

wire::PoseKindMask DdsPoseSink::matched_kinds() const noexcept {
  wire::PoseKindMask mask = 0;
  for_each_writer(*this, [&](wire::PoseKind k, const auto& w) {
    if (w.matched() > 0) mask |= wire::bit(k);
  });
  return mask;
}

template <class F>
PublishCount DdsPoseSink::for_each_message(const PoseUpdate& u, wire::PoseKindMask kinds, F&& f) noexcept {
  PublishCount count;
  if (kinds == 0) return count;
  wire::for_each_pose_kind([&](auto kind) {
    constexpr wire::PoseKind K = decltype(kind)::value;
    auto& writer = writers_.get<K>();
    if (!writer || !(kinds & wire::bit(K))) return;
    // One message per value: one instance (body, order) per configured order for rodrigues.
    wire::for_each_published_value<K>(u.pose, orders_, [&](const auto& value) {
      typename dds::PoseWire<K>::type msg{};
      dds::set_header(msg, u.body.data, u.stamp_ns, u.seq);
      dds::fill(msg, value);
      if (f(*writer, msg) < 0)
        ++count.failed;
      else
        ++count.written;
    });
  });
  return count;
}

PublishCount DdsPoseSink::publish(const PoseUpdate& u, wire::PoseKindMask kinds) noexcept {
  return for_each_message(u, kinds, [](auto& writer, const auto& msg) { return writer.write(msg); });
}

void DdsPoseSink::forget(const BodyName& body, Leave how) noexcept {
  // Only the key fields matter (body; order for Rodrigues): any pose gives them.
  const Pose any{};
  const PoseUpdate key{body, 0, 0, any};
  const PublishCount c = for_each_message(key, ~wire::PoseKindMask{0}, [how](auto& writer, const auto& msg) {
    return dds::release_instance(writer.handle(), &msg,
                                 how == Leave::Gone ? dds::Release::Dispose : dds::Release::Unregister);
  });
  if (c.failed != 0) forget_failures_.fetch_add(c.failed, std::memory_order_relaxed);
}

void DdsPoseSink::begin_catch_up(CatchUpFor why) noexcept {
  const wire::PoseKindMask joined = pending_.exchange(0, std::memory_order_relaxed);
  catching_up_ = why == CatchUpFor::TakeOver ? joined | matched_kinds() : joined;
}

void DdsPoseSink::add_counters(Counters& counters) const {
  counters.add("dds_forget_failures", forget_failures_);
  counters.add("dds_immediate_flushes", [this] { return coalescer_.immediate_flushes(); });
  counters.add("dds_coalesced_flushes", [this] { return coalescer_.deferred_flushes(); });
}

void DdsPoseSink::flush() noexcept {
  for_each_writer(*this, [](wire::PoseKind, auto& w) { dds_write_flush(w.handle()); });
}

void DdsPoseSink::wait_for_acks(std::chrono::nanoseconds timeout) noexcept {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for_each_writer(*this, [&](wire::PoseKind, auto& w) {
    const auto left =
        std::max(deadline - std::chrono::steady_clock::now(), std::chrono::steady_clock::duration::zero());
    (void)dds_wait_for_acks(w.handle(), std::chrono::duration_cast<std::chrono::nanoseconds>(left).count());
  });
}

}  // namespace dualpose::service
