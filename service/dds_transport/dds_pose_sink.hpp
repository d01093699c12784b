#pragma once
// The DDS pose writers, one sink: only parameterizations with a matched reader are computed.
#include "dds_transport/write_coalescer.hpp"
#include "pipeline/counters.hpp"
#include "pipeline/pose_sink.hpp"

#include "dds/pubsub.hpp"

#include <dualpose/cayley.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace dualpose::service {

class DdsPoseSink final : public PoseSink {
 public:
  /// Creates a writer for each of `kinds` (docs/protocol.md §QoS: reliable, keep-last 1,
  /// transient-local). When a reader matches a writer the sink wants a catch-up of that kind and
  /// calls `wake` on Cyclone's thread (it must be quick and must not throw: it wakes the main loop).
  /// `coalesce_window` > 0 turns on Cyclone's write batching (process-wide: every writer created
  /// after this batches, so other writers must flush their own writes) and coalesces the pose
  /// writes as WriteCoalescer says; 0 writes each pose at once.
  DdsPoseSink(const dds::Participant& participant, const dds::TopicNames& names,
              const std::vector<wire::PoseKind>& kinds, const std::vector<int>& rodrigues_orders,
              std::chrono::nanoseconds coalesce_window, std::function<void()> wake);

  /// Every offered kind that has a matched reader.
  PublishCount publish(const PoseUpdate& update) noexcept override { return publish(update, matched_kinds()); }
  /// The offered kinds among `kinds` (matched or not).
  PublishCount publish(const PoseUpdate& update, wire::PoseKindMask kinds) noexcept;
  void end_of_writes(std::int64_t now_ns) noexcept override { coalescer_.end_of_writes(now_ns); }
  /// The kinds whose writer got a new reader since the last catch-up.
  bool wants_catch_up() const noexcept override { return pending_.load(std::memory_order_relaxed) != 0; }
  /// NewReaders: those kinds; TakeOver: every kind with a reader.
  void begin_catch_up(CatchUpFor why) noexcept override;
  PublishCount catch_up(const PoseUpdate& update) noexcept override { return publish(update, catching_up_); }
  /// Gone: disposes, then unregisters, the body's instance on every writer that has it (every kind,
  /// every Rodrigues order), so that subscribers see NOT_ALIVE_DISPOSED and the writer frees it.
  /// Moved: unregisters only. A writer that never wrote the body is left alone (a dispose would
  /// register the instance first). Failures count as publish errors would: in forget_failures().
  void forget(const BodyName& body, Leave how) noexcept override;
  std::uint64_t forget_failures() const noexcept { return forget_failures_.load(std::memory_order_relaxed); }
  void add_counters(Counters& counters) const;
  /// Sends every batched write now (writes outside a listener: catch-up, expiry, shutdown).
  void flush() noexcept override;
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

  std::function<void()> wake_;
  std::atomic<wire::PoseKindMask> pending_{0};  // kinds with a reader that joined since the last catch-up
  wire::PoseKindMask catching_up_ = 0;          // the kinds of the catch-up under way (main loop)
  std::vector<const CayleyOrder*> orders_;      // the core's shared tables
  wire::PerPoseKind<WriterOf> writers_;
  std::atomic<std::uint64_t> forget_failures_{0};
  WriteCoalescer coalescer_;  // after the writers: stopped (and a last flush) before they go
};

}  // namespace dualpose::service
