#pragma once
// The DDS pose writers, one sink: only parameterizations with a matched reader are computed.
#include "pose_sink.hpp"
#include "write_coalescer.hpp"

#include "dds/pubsub.hpp"

#include <dualpose/cayley.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace dualpose::service {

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

  std::function<void(wire::PoseKind)> on_new_reader_;
  std::vector<const CayleyOrder*> orders_;  // the core's shared tables
  wire::PerPoseKind<WriterOf> writers_;
  WriteCoalescer coalescer_;  // after the writers: stopped (and a last flush) before they go
};

}  // namespace dualpose::service
