#pragma once
// The DDS pose writers, one sink: only parameterizations with a matched reader are computed.
#include "pose_sink.hpp"
#include "write_coalescer.hpp"

#include "dds/pubsub.hpp"

#include <dualpose/cayley.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace dualpose::service {

/// Makes `writer` leave the instance whose key `key_sample` holds: Gone disposes it first, then
/// both unregister it (the writer frees it). An instance the writer never wrote is left alone (a
/// dispose would register it first). The first failing return code, or DDS_RETCODE_OK.
dds_return_t leave_instance(dds_entity_t writer, const void* key_sample, Leave how) noexcept;

class DdsPoseSink final : public PoseSink {
 public:
  /// Creates a writer for each of `kinds` (docs/protocol.md §QoS: reliable, keep-last 1,
  /// transient-local). `on_new_reader(kind)` is called on Cyclone's thread when a reader
  /// matches a writer; it must be quick and must not throw (the service wakes its main loop).
  /// `coalesce_window` > 0 turns on Cyclone's write batching (process-wide: every writer created
  /// after this batches, so other writers must flush their own writes) and coalesces the pose
  /// writes as WriteCoalescer says; 0 writes each pose at once.
  DdsPoseSink(const dds::Participant& participant, const dds::TopicNames& names,
              const std::vector<wire::PoseKind>& kinds, const std::vector<int>& rodrigues_orders,
              std::chrono::nanoseconds coalesce_window, std::function<void(wire::PoseKind)> on_new_reader);

  /// Every offered kind that has a matched reader.
  PublishCount publish(const PoseUpdate& update) noexcept override { return publish(update, matched_kinds()); }
  /// The offered kinds among `kinds` (matched or not).
  PublishCount publish(const PoseUpdate& update, wire::PoseKindMask kinds) noexcept;
  void end_of_writes(std::int64_t now_ns) noexcept override { coalescer_.end_of_writes(now_ns); }
  /// Gone: disposes, then unregisters, the body's instance on every writer that has it (every kind,
  /// every Rodrigues order), so that subscribers see NOT_ALIVE_DISPOSED and the writer frees it.
  /// Moved: unregisters only. A writer that never wrote the body is left alone (a dispose would
  /// register the instance first). Failures count as publish errors would: in forget_failures().
  void forget(const BodyName& body, Leave how) noexcept override;
  std::uint64_t forget_failures() const noexcept { return forget_failures_.load(std::memory_order_relaxed); }
  /// Sends every batched write now (writes outside a listener: catch-up, shutdown).
  void flush() noexcept;
  const WriteCoalescer& coalescer() const noexcept { return coalescer_; }
  wire::PoseKindMask matched_kinds() const noexcept;
  /// Blocks until every matched reader acknowledged every pose written, or `timeout` passes.
  void wait_for_acks(std::chrono::nanoseconds timeout) noexcept;

 private:
  /// The writer of kind K, created only if K is offered.
  template <wire::PoseKind K>
  using WriterOf = std::optional<dds::Writer<typename dds::PoseWire<K>::type>>;
  /// Calls f(kind, writer) for every offered kind.
  template <class Self, class F>
  static void for_each_writer(Self& self, F&& f);
  /// f(writer, message) for every message (one per value: per order for Rodrigues) of `u` on the
  /// offered kinds among `kinds`; f returns the writer's return code, counted.
  template <class F>
  PublishCount for_each_message(const PoseUpdate& u, wire::PoseKindMask kinds, F&& f) noexcept;

  std::function<void(wire::PoseKind)> on_new_reader_;
  std::vector<const CayleyOrder*> orders_;  // the core's shared tables
  wire::PerPoseKind<WriterOf> writers_;
  std::atomic<std::uint64_t> forget_failures_{0};
  WriteCoalescer coalescer_;  // after the writers: stopped (and a last flush) before they go
};

}  // namespace dualpose::service
