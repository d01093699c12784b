#pragma once
// Counters and the latency histogram: written on the receive path (relaxed atomics, no
// allocation, no lock), read once a period by the status thread.
#include <dualpose/body_timeline.hpp>
#include <dualpose/enum_names.hpp>
#include <dualpose/integrator.hpp>

#include <array>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <string>

namespace dualpose::service {

/// Why the service refused a twist sample before its integrator saw it.
enum class Reject : std::uint8_t {
  BadFrame,
  EmptyBody,
  BodyTooLong,
  TooManyBodies,
  Internal,
  Malformed,
  StampBeforeEpoch
};
}  // namespace dualpose::service

template <>
struct dualpose::EnumTable<dualpose::service::Reject> {
  using R = service::Reject;
  static constexpr std::array<EnumEntry<R>, 7> entries{{
      {R::BadFrame, "bad_frame", "a frame neither space nor body"},
      {R::EmptyBody, "empty_body", "an empty body name"},
      {R::BodyTooLong, "body_too_long", "a body name longer than the wire's limit"},
      {R::TooManyBodies, "too_many_bodies", "a new body when service.max_bodies are known"},
      {R::Internal, "internal_error", "an exception (out of memory adding a body): counted, never thrown"},
      {R::Malformed, "malformed", "a transport message that did not decode (LCM: another fingerprint, truncated)"},
      {R::StampBeforeEpoch, "stamp_before_epoch",
       "a ROS 2 twist stamped before 1970: its stamp is its seq (ros2/twist_stamped_source.hpp)"},
  }};
};

namespace dualpose::service {

/// The counters of rejections have one slot per reason: the integrator's verdicts (SampleStatus;
/// only the rejecting ones are ever counted), then the service's own (Reject).
inline constexpr std::size_t kRejectSlots = kEnumCount<SampleStatus> + kEnumCount<Reject>;
constexpr std::size_t slot(SampleStatus s) noexcept { return static_cast<std::size_t>(s); }
constexpr std::size_t slot(Reject r) noexcept { return kEnumCount<SampleStatus> + static_cast<std::size_t>(r); }
/// snake_case name of a slot, as in the log ("stamp_not_after_last", "too_many_bodies").
constexpr const char* slot_name(std::size_t s) noexcept {
  return s < kEnumCount<SampleStatus> ? enum_name(static_cast<SampleStatus>(s))
                                      : enum_name(static_cast<Reject>(s - kEnumCount<SampleStatus>));
}

/// A latency of the status log in microseconds: "12.3us", or "n/a" for NaN (a period without samples).
std::string latency_text(double us);

/// Log-linear histogram of durations in nanoseconds (HdrHistogram's layout): 32 sub-buckets per
/// power of two, so every value is within 3% of its bucket; 1 ns .. ~18 min. Single writer or
/// several; readers take a snapshot and difference two of them for a window.
class LatencyHistogram {
 public:
  static constexpr int kSubBits = 5;
  static constexpr std::size_t kSub = std::size_t{1} << kSubBits;
  static constexpr int kMaxExp = 40;
  static constexpr std::size_t kBuckets = (kMaxExp - kSubBits + 2) * kSub;
  using Snapshot = std::array<std::uint64_t, kBuckets>;

  static constexpr std::size_t index(std::uint64_t ns) noexcept {
    if (ns < kSub) return static_cast<std::size_t>(ns);
    int e = std::bit_width(ns) - 1;  // ns in [2^e, 2^(e+1))
    if (e > kMaxExp) return kBuckets - 1;
    const std::size_t sub = static_cast<std::size_t>(ns >> (e - kSubBits)) & (kSub - 1);
    return static_cast<std::size_t>(e - kSubBits + 1) * kSub + sub;
  }
  /// The midpoint of a bucket, in nanoseconds.
  static constexpr double value(std::size_t index) noexcept {
    if (index < kSub) return static_cast<double>(index);
    const int e = static_cast<int>(index / kSub) + kSubBits - 1;
    const std::size_t sub = index % kSub;
    const double width = static_cast<double>(std::uint64_t{1} << (e - kSubBits));
    return static_cast<double>((kSub + sub) * (std::uint64_t{1} << (e - kSubBits))) + 0.5 * width;
  }

  void record(std::uint64_t ns) noexcept { counts_[index(ns)].fetch_add(1, std::memory_order_relaxed); }
  void snapshot(Snapshot& out) const noexcept {
    for (std::size_t i = 0; i < kBuckets; ++i) out[i] = counts_[i].load(std::memory_order_relaxed);
  }
  /// The q-quantile (0 < q <= 1), in ns, of the samples recorded between `before` and `now`;
  /// NaN if there were none (the wire's null).
  static double quantile(const Snapshot& now, const Snapshot& before, double q) noexcept;

 private:
  std::array<std::atomic<std::uint64_t>, kBuckets> counts_{};
};

/// One counter per SetPoseStatus (stats' set_pose), in its order.
inline constexpr std::size_t kSetPoseStatuses = static_cast<std::size_t>(SetPoseStatus::IntegrationFailed) + 1;

struct Stats {
  std::atomic<std::uint64_t> twists_received{0};
  std::atomic<std::uint64_t> twists_rejected{0};
  std::atomic<std::uint64_t> poses_published{0};
  std::atomic<std::uint64_t> publish_errors{0};
  std::atomic<std::uint64_t> gap_resets{0};
  /// Samples missing by seq in a body's session (seq jumps of numbered samples): lost in transit or
  /// overwritten in a keep-last twist reader that fell behind (dds.twist_depth).
  std::atomic<std::uint64_t> seqs_missed{0};
  // Sessions and late data (include/dualpose/body_timeline.hpp; writer_replaced is a rejection).
  std::atomic<std::uint64_t> session_restarts{0};
  std::atomic<std::uint64_t> clock_resets{0};
  std::atomic<std::uint64_t> reordered{0};
  /// Bodies forgotten after service.body_idle_s without an accepted twist (IdleExpiry, pipeline/idle_expiry.hpp).
  std::atomic<std::uint64_t> bodies_expired{0};
  /// Set poses by outcome (SetPoseStatus), and those refused before a body was found (a bad body
  /// name, the registry full, a message that did not decode).
  std::array<std::atomic<std::uint64_t>, kSetPoseStatuses> set_pose{};
  std::atomic<std::uint64_t> set_pose_bad_input{0};
  /// Catch-ups (pipeline/catch_up.hpp): poses written again for readers that joined, and the writes
  /// that failed (also in poses_published and publish_errors).
  std::atomic<std::uint64_t> catch_up_poses{0};
  std::atomic<std::uint64_t> catch_up_failed{0};
  /// Snapshots (checkpoints, state records) cut short for want of memory.
  std::atomic<std::uint64_t> snapshot_failures{0};
  std::array<std::atomic<std::uint64_t>, kRejectSlots> rejected{};
  LatencyHistogram latency;
};

}  // namespace dualpose::service
