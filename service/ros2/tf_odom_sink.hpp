#pragma once
// The ROS 2 profile's outputs, one PoseSink: after each accepted sample, the body's transform on
// rt/tf (tf2_msgs/msg/TFMessage, world_frame -> body) and its nav_msgs/msg/Odometry on
// rt/<ns>/<body>/odom. Each is written only while a reader is matched (as the DDS pose topics).
//
// Never the same stamp twice: a pose update at the stamp of the last message sent for the body
// on that output (a reordered late sample, a rewind or a set pose at the latest stamp, a catch-up)
// corrects a pose the readers already have, and tf2 listeners refuse a second transform at one
// stamp (TF_REPEATED_DATA: warned and dropped). So each output of a body sends only at a stamp
// other than its last one sent; the correction reaches ROS with the body's next sample, which is
// integrated from it. Odometry follows the same rule, though nothing in ROS refuses it: /tf and
// the odometry then carry one pose per stamp between them, and a consumer of odometry (a filter
// such as robot_localization) counts each message as a measurement, so a second one at the same
// stamp would be the same measurement counted twice. (A stamp before the last one sent is a clock
// reset, README "State and recovery": a new time line, sent.)
//
// The odometry writers (a DDS topic and writer each) are made and deleted on the main loop
// (tick()), never on the receive path: publish() and forget() only queue the work, under the
// sink's own small mutex, and wake the main loop.
//
// Every write is flushed at once: these writers are not part of the DDS sink's write coalescing
// (which turns Cyclone's write batching on for every writer of the process).
#include "pipeline/counters.hpp"
#include "pipeline/periodic.hpp"
#include "pipeline/pose_sink.hpp"
#include "ros2/types.hpp"
#include "wire/ros2_names.hpp"

#include "dds/pubsub.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace dualpose::service::ros2 {

struct SinkOptions {
  std::string ns{wire::ros2::kDefaultNamespace};            ///< a valid topic path (wire::ros2::topic_path_error)
  std::string world_frame{wire::ros2::kDefaultWorldFrame};  ///< a valid frame id (wire::ros2::frame_id_error)
  /// Bodies with an odometry writer (a DDS topic each, announced to every participant); later
  /// bodies get none (logged, counted) until one of them leaves.
  std::size_t max_odom_bodies = 1024;
};

/// What the sink could not send, for the log and the tests (relaxed atomics).
struct SinkCounters {
  std::atomic<std::uint64_t> bodies_without_tf{0};     ///< names tf2 refuses (leading '/'), or the world frame itself
  std::atomic<std::uint64_t> bodies_without_odom{0};   ///< names that cannot be in a ROS topic name
  std::atomic<std::uint64_t> bodies_over_odom_cap{0};  ///< bodies that found max_odom_bodies writers taken
  std::atomic<std::uint64_t> odom_writer_failures{0};  ///< odometry writers DDS would not make (logged)
  std::atomic<std::uint64_t> stamps_out_of_range{0};   ///< poses whose stamp does not fit builtin_interfaces/Time
  std::atomic<std::uint64_t> repeated_stamps{0};       ///< messages not sent: the body's last one had that stamp
  std::atomic<std::uint64_t> odom_writers_made{0};     ///< odometry writers made (on the main loop)
};

class TfOdomSink final : public service::PoseSink, public Periodic {
 public:
  /// Creates the rt/tf writer; each body's odom writer comes just after its first pose, made by
  /// tick(). `wake` wakes the main loop (called on the receive path: quick, must not throw).
  /// `participant` must outlive the sink.
  TfOdomSink(const dds::Participant& participant, SinkOptions options, std::shared_ptr<spdlog::logger> log,
             std::function<void()> wake);

  /// On the receive thread under the pipeline's lock. Allocates only for a body seen for the first
  /// time (its entry in the sink's table), creates no DDS entity.
  PublishCount publish(const PoseUpdate& update) noexcept override;
  /// Sends nothing: the ROS topics are volatile, so a catch-up serves none of their readers (a late
  /// one gets each body at its next pose), and after a take-over the readers had these poses from
  /// the instance before. The stamps count as sent (repeats of them are not sent after).
  PublishCount catch_up(const PoseUpdate& update) noexcept override;
  /// Hands the body's odom writer to tick() for deletion (its topic's only instance goes with it:
  /// the writers do not autodispose, as ROS 2's), so that churning body names do not accumulate
  /// writers; tf is one topic for every body and has nothing per body to release. Gone or Moved
  /// alike.
  void forget(const BodyName& body, Leave how) noexcept override;

  /// The main loop: deletes the writers of the bodies gone, then makes those of the new bodies.
  void tick(Clock::time_point now) noexcept override;
  Clock::time_point next_tick() const noexcept override;

  /// Blocks until every matched reader acknowledged every message, or `timeout` passes.
  void wait_for_acks(std::chrono::nanoseconds timeout) noexcept;
  const SinkCounters& counters() const noexcept { return counters_; }
  /// The sink's counters, by name (docs/protocol.md §Counters).
  void add_counters(Counters& counters) const;
  const wire::ros2::TopicNames& names() const noexcept { return names_; }

  /// New bodies whose odom writer one tick() decides at most; more wait for their next pose.
  static constexpr std::size_t kDecisionsPerTick = 256;

 private:
  using OdomWriter = dds::Writer<Odometry>;
  /// No message sent yet (a stamp of INT64_MIN does not fit builtin_interfaces/Time).
  static constexpr std::int64_t kNothingSent = std::numeric_limits<std::int64_t>::min();
  enum class Odom : std::uint8_t {
    Undecided,  ///< not yet handed to tick() (its queue was full): tried again at the next pose
    Queued,     ///< tick() decides
    None,       ///< no odometry for this body (its name, the cap, or DDS refused)
    Ready,      ///< `odom` is its writer
  };
  /// What one body gets, and what it last sent.
  struct BodyOutputs {
    bool tf = false;
    Odom odom_state = Odom::Undecided;         // under mutex_
    std::unique_ptr<OdomWriter> odom;          // under mutex_; Ready
    std::int64_t tf_sent_ns = kNothingSent;    // receive path only
    std::int64_t odom_sent_ns = kNothingSent;  // receive path only
  };
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };

  /// The body's entry (made at its first update, its odom writer asked for), or nullptr when out
  /// of memory. Under mutex_.
  BodyOutputs* outputs_of(const BodyName& body) noexcept;
  /// Hands an undecided body to tick() if its queue has room. Under mutex_.
  void ask_for_odom(const BodyName& body, BodyOutputs& outputs) noexcept;
  /// tick()'s decision for one queued body: its writer, or none (logged, counted).
  void decide(const BodyName& body);
  void wake_main_loop() noexcept;

  const dds::Participant& participant_;
  SinkOptions options_;
  wire::ros2::TopicNames names_;
  std::shared_ptr<spdlog::logger> log_;
  std::function<void()> wake_;
  dds::Writer<TFMessage> tf_;
  SinkCounters counters_;

  // The map's structure changes on the receive path only (publish, catch_up and forget, which the
  // pipeline's lock serialises), under mutex_; tick() looks bodies up under mutex_ and sets only
  // their odometry. An entry's node stays put, so the receive path uses it outside the mutex.
  mutable std::mutex mutex_;
  std::unordered_map<std::string, BodyOutputs, Hash, std::equal_to<>> bodies_;
  std::vector<BodyName> to_decide_;  // under mutex_: new bodies for tick(), capacity kDecisionsPerTick
  /// Under mutex_: the writers of bodies gone, for tick() to delete. It and dying_ (which tick()
  /// swaps with it) keep room for every writer (decide() reserves before it makes one), so
  /// forget() never allocates.
  std::vector<std::unique_ptr<OdomWriter>> retired_;
  std::atomic<bool> work_{false};  // to_decide_ or retired_ has something
  // Main loop only.
  std::size_t odom_writers_ = 0;  // writers that exist, installed or retired
  std::vector<BodyName> deciding_;
  std::vector<std::unique_ptr<OdomWriter>> dying_;

  // The messages, reused (receive path): the strings they point to are the options' and the update's body.
  TransformStamped transform_{};
  TFMessage tf_message_{};
  Odometry odometry_{};
};

}  // namespace dualpose::service::ros2
