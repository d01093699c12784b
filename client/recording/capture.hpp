#pragma once
/// @file recording/capture.hpp
/// Capture: DDS topics into a Recorder (`dualpose record`, and the service's flight recorder of
/// what it receives). One channel per topic, declared with its schema; each sample pushed as
/// received, its log time the receive time, its publish time the DDS source timestamp, its
/// sequence the low 32 bits of its seq; the derived /dualpose/frames channel from the poses.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "dds/entity.hpp"
#include "mcap/recorder.hpp"
#include "recording/raw_dds.hpp"
#include "recording/topics.hpp"

namespace dualpose::recording {

struct CaptureOptions {
  std::vector<TopicSpec> topics;
  /// The derived frames channel, from the first of pose/position_quaternion, pose/dual_quaternion,
  /// pose/dual_tensor that `topics` holds (none: no frames channel).
  bool frames = true;
  std::string world_frame{"world"};
  /// ROS 2 profile: also record each rt/<ns>/<body>/odom as discover() finds it.
  bool ros2_odometry = false;
  std::string ros2_namespace{"dualpose"};
};

/// What a channel's pushes hold: a sample's CDR as it came off the wire (`dualpose record`), or
/// the sample itself, the fixed-size struct of its type, encoded to CDR on the recorder's writer
/// thread (a process that holds samples, not their bytes: the service's flight recorder).
enum class Payload : std::uint8_t { Cdr, Sample };

/// The channel of one spec in `recorder`, declared with its schema (and, for the frames' source
/// pose topic, the hook that derives them; `frames_channel` 0: none).
std::uint16_t declare_channel(mcap::Recorder& recorder, const TopicSpec& spec, std::uint16_t frames_channel = 0,
                              const std::string& world_frame = "world", Payload payload = Payload::Cdr);
/// The /dualpose/frames channel.
std::uint16_t declare_frames_channel(mcap::Recorder& recorder);
/// The spec among `topics` the frames are derived from, or nullptr.
const TopicSpec* frames_source(const std::vector<TopicSpec>& topics);

class Capture {
 public:
  Capture(const dds::Participant& participant, mcap::Recorder& recorder, CaptureOptions options);
  ~Capture();
  Capture(const Capture&) = delete;
  Capture& operator=(const Capture&) = delete;
  /// Looks for publications of topics to record that appeared since (ROS 2 odometry); cheap.
  void discover();
  /// Samples received and handed to the recorder.
  std::uint64_t received() const noexcept { return received_.load(std::memory_order_relaxed); }
  std::size_t topics() const;
  /// Reader-writer matches over every topic (a transient-local twist sender matches both twist readers).
  std::int32_t matched_writers() const;

 private:
  /// Reads `spec` into a new channel (mutex_ held).
  void add(const TopicSpec& spec, std::uint16_t frames_channel);

  const dds::Participant& participant_;
  mcap::Recorder& recorder_;
  CaptureOptions options_;
  std::uint16_t frames_channel_ = 0;
  std::atomic<std::uint64_t> received_{0};
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<RawReader>> readers_;
  std::set<std::string> recorded_;
  dds::Entity publications_;  // DCPSPublication, for discover()
};

}  // namespace dualpose::recording
