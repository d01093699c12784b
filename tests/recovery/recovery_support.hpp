#pragma once
/// @file recovery/recovery_support.hpp
/// What the recovery tests watch from inside the test process: every twist sample on the wire
/// (the input an uninterrupted `dualpose integrate` gets) and every dual-quaternion pose a
/// contract subscriber receives (the identity check, seq gaps, the last pose of each body).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dds/pose_subscriber.hpp"
#include "dds/pubsub.hpp"
#include "harness.hpp"

namespace dualpose::it {

/// The DDS domains of this binary's tests: kFirstRecoveryDomain + the rank of the test among the
/// binary's (ProcessTest's domain_for): one base for the whole binary keeps them distinct, and
/// apart from the other binaries' (integration from 20, ROS 2 from 180, security from 190).
inline constexpr std::uint32_t kFirstRecoveryDomain = 160;

/// Every twist sample on `<prefix>twist`, as JSON lines in arrival order (per body that is send
/// order: one reliable writer per body).
class TwistRecorder {
 public:
  explicit TwistRecorder(const dds::Participant& participant);
  /// The samples so far, written as JSON lines to `path`; how many.
  std::size_t write(const std::string& path);
  std::size_t count();
  std::int32_t matched() const { return reader_.matched_writers(); }

 private:
  std::mutex mutex_;
  std::vector<dualpose_msg_Twist> samples_;
  dds::Reader<dualpose_msg_Twist> reader_;
};

/// A contract subscriber of `<prefix>pose/dual_quaternion` (reliable, keep-last, transient-local).
class PoseWatcher {
 public:
  /// `keep_every_pose`: also keep each pose received, for expect_every_pose (memory: ~150 bytes a pose).
  explicit PoseWatcher(const dds::Participant& participant, bool keep_every_pose = false);
  struct Body {
    std::uint64_t poses = 0;
    std::uint64_t identity = 0;  ///< poses at the identity after a pose that was not
    std::uint64_t last_seq = 0;
    std::uint64_t max_seq_gap = 0;  ///< the largest seq step between two consecutive poses
    std::chrono::steady_clock::time_point last_arrival{};
    dualpose_msg_DualQuaternionPose last{};
  };
  std::map<std::string, Body> bodies();
  /// The steady time of the first pose after `t` of any body (a standby's first), if any.
  std::optional<std::chrono::steady_clock::time_point> first_after(std::chrono::steady_clock::time_point t);
  std::uint64_t total();
  /// Every pose received, in arrival order (only with keep_every_pose).
  std::vector<dualpose_msg_DualQuaternionPose> every_pose();
  /// Waits until no pose arrived for `quiet` (at most `timeout`).
  void wait_quiet(std::chrono::milliseconds quiet, std::chrono::milliseconds timeout);

 private:
  void on_pose(const dds::PoseMessage& m);
  std::mutex mutex_;
  std::map<std::string, Body> bodies_;
  std::vector<std::chrono::steady_clock::time_point> arrivals_;  ///< of every pose (for the failover gap)
  std::uint64_t total_ = 0;
  bool keep_every_pose_ = false;
  std::vector<dualpose_msg_DualQuaternionPose> every_pose_;
  dds::PoseSubscriber subscriber_;
};

/// Every pose on `<prefix>pose/dual_quaternion` with the writer that published it (shards: which
/// instance owned the body at that moment).
class PosesByWriter {
 public:
  struct Pose {
    dualpose_msg_DualQuaternionPose msg;
    dds_instance_handle_t writer;
    std::chrono::steady_clock::time_point arrival;
  };
  explicit PosesByWriter(const dds::Participant& participant);
  ~PosesByWriter();
  PosesByWriter(const PosesByWriter&) = delete;
  PosesByWriter& operator=(const PosesByWriter&) = delete;
  std::vector<Pose> poses();
  /// Waits at most `timeout` until `bodies` bodies have had a pose of seq `seq` or later; whether they did.
  bool wait_for_seq(std::size_t bodies, std::uint64_t seq, std::chrono::milliseconds timeout);
  /// The lowest of the bodies' highest seqs so far (0 before any pose): how far the stream got.
  std::uint64_t lowest_last_seq();
  /// How often an instance was seen NOT_ALIVE_DISPOSED (a body that left, not one that moved).
  std::uint64_t disposed() const { return disposed_.load(); }

 private:
  void run();
  dds::Reader<dualpose_msg_DualQuaternionPose> reader_;
  std::mutex mutex_;
  std::vector<Pose> poses_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> disposed_{0};
  std::map<std::string, std::uint64_t> last_seq_;  // under mutex_
  std::thread thread_;
};

/// The writers of each body's poses that arrived in [from, to).
std::map<std::string, std::set<dds_instance_handle_t>> writers_by_body(const std::vector<PosesByWriter::Pose>& poses,
                                                                       std::chrono::steady_clock::time_point from,
                                                                       std::chrono::steady_clock::time_point to);

/// expect_every_pose() over the poses of `got`, and each body's last pose (highest seq) is that of its
/// last sample in `integrate_output`.
void expect_every_pose_and_the_last(const std::vector<PosesByWriter::Pose>& got, const std::string& integrate_output,
                                    double tolerance);

/// Every writer of writers_by_body()'s result.
std::set<dds_instance_handle_t> all_writers(const std::map<std::string, std::set<dds_instance_handle_t>>& by_body);

/// Writes `recorder`'s samples to `scratch`'s recorded.jsonl and runs `dualpose integrate --to
/// dual_quaternion` over them (children started with `options`) into integrate.out: its path.
/// Returns the samples' count in `samples`; a failed integrate fails the test.
std::string integrate_recorded(TwistRecorder& recorder, const Scratch& scratch, process::ChildProcess::Options options,
                               std::size_t& samples);

/// The last `dual_quaternion` of each body in `dualpose integrate`'s output file, read line by line.
std::map<std::string, Json> last_pose_per_body(const std::string& integrate_output);

/// Expects every body's state in the checkpoint file `path` (written at shutdown: the service's
/// final state, bit for bit) to hold the pose and seq of `expected` to `tolerance`.
void expect_checkpointed_poses(const std::string& path, const std::map<std::string, Json>& expected, double tolerance);

/// Expects each pose of `poses` to equal, to `tolerance`, the pose `dualpose integrate` gave (its
/// output file `integrate_output`) for the same body and seq, and to have one there.
void expect_every_pose(const std::vector<dualpose_msg_DualQuaternionPose>& poses, const std::string& integrate_output,
                       double tolerance);
/// Expects `pose` to equal the `dual_quaternion` of `line` (a line of `dualpose integrate`) to
/// `tolerance`, each of the 8 numbers.
void expect_pose_near(const dualpose_msg_DualQuaternion& pose, const Json& line, double tolerance,
                      const std::string& what);

/// Expects the last pose of each body watched to equal `expected` to `tolerance` (each of the 8
/// numbers) and its seq to be the last seq integrated.
void expect_final_poses(const std::map<std::string, PoseWatcher::Body>& watched,
                        const std::map<std::string, Json>& expected, double tolerance);

}  // namespace dualpose::it
