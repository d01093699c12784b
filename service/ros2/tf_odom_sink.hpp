#pragma once
// The ROS 2 profile's outputs, one PoseSink: after each accepted sample, the body's transform on
// rt/tf (tf2_msgs/msg/TFMessage, world_frame -> body) and its nav_msgs/msg/Odometry on
// rt/<ns>/<body>/odom. Each is written only while a reader is matched (as the DDS pose topics).
//
// Every write is flushed at once: these writers are not part of the DDS sink's write coalescing
// (which turns Cyclone's write batching on for every writer of the process).
#include "pipeline/counters.hpp"
#include "pipeline/pose_sink.hpp"
#include "ros2/types.hpp"
#include "wire/ros2_names.hpp"

#include "dds/pubsub.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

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
  std::atomic<std::uint64_t> stamps_out_of_range{0};   ///< poses whose stamp does not fit builtin_interfaces/Time
};

class TfOdomSink final : public service::PoseSink {
 public:
  /// Creates the rt/tf writer; the odom writers come with each body's first pose. `participant`
  /// must outlive the sink.
  TfOdomSink(const dds::Participant& participant, SinkOptions options, std::shared_ptr<spdlog::logger> log);

  /// On the receive thread under the pipeline's lock; allocates only for a body seen for the first
  /// time (its odom writer).
  PublishCount publish(const PoseUpdate& update) noexcept override;
  /// Releases the body's odom writer (its topic's only instance goes with it: the writers do not
  /// autodispose, as ROS 2's), so that churning body names do not accumulate writers; tf is one
  /// topic for every body and has nothing per body to release. Gone or Moved alike.
  void forget(const BodyName& body, Leave how) noexcept override;

  /// Blocks until every matched reader acknowledged every message, or `timeout` passes.
  void wait_for_acks(std::chrono::nanoseconds timeout) noexcept;
  const SinkCounters& counters() const noexcept { return counters_; }
  /// The sink's counters, by name (docs/protocol.md §Counters).
  void add_counters(Counters& counters) const;
  const wire::ros2::TopicNames& names() const noexcept { return names_; }

 private:
  /// What one body gets: decided (and its odom writer created) at its first pose.
  struct BodyOutputs {
    bool tf = false;
    std::optional<dds::Writer<Odometry>> odom;
  };
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };

  BodyOutputs* outputs_of(std::string_view body) noexcept;
  BodyOutputs make_outputs(std::string_view body);

  const dds::Participant& participant_;
  SinkOptions options_;
  wire::ros2::TopicNames names_;
  std::shared_ptr<spdlog::logger> log_;
  dds::Writer<TFMessage> tf_;
  std::unordered_map<std::string, BodyOutputs, Hash, std::equal_to<>> bodies_;
  std::size_t odom_writers_ = 0;  // bodies_ with an odom writer
  SinkCounters counters_;
  // The messages, reused: the strings they point to are the options' and the update's body.
  TransformStamped transform_{};
  TFMessage tf_message_{};
  Odometry odometry_{};
};

}  // namespace dualpose::service::ros2
