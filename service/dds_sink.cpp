#include "dds_sink.hpp"

#include "dds/convert.hpp"

#include <dualpose/screw.hpp>

#include <algorithm>

namespace dualpose::service {
namespace {

/// Header, payload, write, count: the one code path of every pose message.
template <class Msg, class Fill>
void write(dds::Writer<Msg>& writer, const PoseUpdate& u, Fill&& fill, PublishCount& count) noexcept {
  Msg msg{};
  dds::set_header(msg, u.body.data, u.stamp_ns, u.seq);
  fill(msg);
  if (writer.write(msg) < 0)
    ++count.failed;
  else
    ++count.written;
}

}  // namespace

template <dds::PoseKind K>
void DdsPoseSink::create(const dds::Participant& participant, const dds::TopicNames& names, WriterOf<K>& slot) {
  slot.emplace(participant, names.pose(K), dds::pose_qos(), [this](std::int32_t, std::int32_t change) {
    if (change > 0 && on_new_reader_) on_new_reader_(K);
  });
}

DdsPoseSink::DdsPoseSink(const dds::Participant& participant, const dds::TopicNames& names,
                         const std::vector<dds::PoseKind>& kinds, const std::vector<int>& rodrigues_orders,
                         std::chrono::nanoseconds coalesce_window, std::function<void(dds::PoseKind)> on_new_reader)
    : on_new_reader_(std::move(on_new_reader)), coalescer_(coalesce_window, [this] { flush(); }) {
  // Writers take the batching setting when created (and dds_write_set_batch also pushes it down
  // to existing ones): set it first.
  dds_write_set_batch(coalescer_.coalescing());
  for (int n : rodrigues_orders) orders_.push_back(&cayley_order(n));
  auto offered = [&](dds::PoseKind k) { return std::find(kinds.begin(), kinds.end(), k) != kinds.end(); };
  if (offered(dds::PoseKind::DualQuaternion))
    create<dds::PoseKind::DualQuaternion>(participant, names, dual_quaternion_);
  if (offered(dds::PoseKind::DualTensor)) create<dds::PoseKind::DualTensor>(participant, names, dual_tensor_);
  if (offered(dds::PoseKind::PositionQuaternion))
    create<dds::PoseKind::PositionQuaternion>(participant, names, position_quaternion_);
  if (offered(dds::PoseKind::Rodrigues)) create<dds::PoseKind::Rodrigues>(participant, names, rodrigues_);
  if (offered(dds::PoseKind::Screw)) create<dds::PoseKind::Screw>(participant, names, screw_);
}

template <class W, class F>
void DdsPoseSink::for_each_writer(W& self, F&& f) {
  f(dds::PoseKind::DualQuaternion, self.dual_quaternion_);
  f(dds::PoseKind::DualTensor, self.dual_tensor_);
  f(dds::PoseKind::PositionQuaternion, self.position_quaternion_);
  f(dds::PoseKind::Rodrigues, self.rodrigues_);
  f(dds::PoseKind::Screw, self.screw_);
}

KindMask DdsPoseSink::matched_kinds() const noexcept {
  KindMask mask = 0;
  for_each_writer(*this, [&](dds::PoseKind k, const auto& w) {
    if (w && w->matched() > 0) mask |= bit(k);
  });
  return mask;
}

PublishCount DdsPoseSink::publish(const PoseUpdate& u, KindMask kinds) noexcept {
  PublishCount count;
  if (kinds == 0) return count;
  const Pose& pose = u.pose;
  const auto wants = [kinds](dds::PoseKind k) { return (kinds & bit(k)) != 0; };
  if (dual_quaternion_ && wants(dds::PoseKind::DualQuaternion))
    write(
        *dual_quaternion_, u, [&](auto& m) { dds::fill(m, pose); }, count);
  if (dual_tensor_ && wants(dds::PoseKind::DualTensor))
    write(
        *dual_tensor_, u, [&](auto& m) { dds::fill(m, pose); }, count);
  if (position_quaternion_ && wants(dds::PoseKind::PositionQuaternion))
    write(
        *position_quaternion_, u, [&](auto& m) { dds::fill(m, pose); }, count);
  if (rodrigues_ && wants(dds::PoseKind::Rodrigues))
    for (const CayleyOrder* order : orders_)  // one instance (body, order) per configured order
      write(
          *rodrigues_, u, [&](auto& m) { dds::fill(m, rodrigues(pose, *order)); }, count);
  if (screw_ && wants(dds::PoseKind::Screw))
    write(
        *screw_, u, [&](auto& m) { dds::fill(m, screw(pose)); }, count);
  return count;
}

void DdsPoseSink::flush() noexcept {
  for_each_writer(*this, [](dds::PoseKind, auto& w) {
    if (w) dds_write_flush(w->handle());
  });
}

void DdsPoseSink::wait_for_acks(std::chrono::nanoseconds timeout) noexcept {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for_each_writer(*this, [&](dds::PoseKind, auto& w) {
    if (!w) return;
    const auto left =
        std::max(deadline - std::chrono::steady_clock::now(), std::chrono::steady_clock::duration::zero());
    (void)dds_wait_for_acks(w->handle(), std::chrono::duration_cast<std::chrono::nanoseconds>(left).count());
  });
}

}  // namespace dualpose::service
