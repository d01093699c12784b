#include "flight_recorder/flight_recorder.hpp"

#include "dds/convert.hpp"
#include "recording/capture.hpp"
#include "recording/frames.hpp"
#include "recording/topics.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace dualpose::service {
namespace {

template <class Msg>
std::span<const std::uint8_t> bytes_of(const Msg& msg) noexcept {
  return {reinterpret_cast<const std::uint8_t*>(&msg), sizeof msg};
}

mcap::RecorderOptions recorder_options(const ServiceConfig& config) {
  mcap::RecorderOptions o;
  o.path = config.record;
  o.max_bytes = config.record_max_bytes;
  o.keep_files = config.record_keep_files;
  o.overflow = mcap::Overflow::Drop;  // the pipeline never waits for the disk
  o.prefault = true;                  // nor for the kernel's first touch of the queue's pages
  return o;
}

std::unique_ptr<mcap::Recorder> open_recorder(const ServiceConfig& config) {
  try {
    return std::make_unique<mcap::Recorder>(recorder_options(config));
  } catch (const std::system_error& e) {  // the file's creation (mcap::FileSink); anything else is no path's fault
    throw std::runtime_error(config.sources.name("service.record") + ": " + e.what() +
                             " (the directory must exist and be writable)");
  }
}

}  // namespace

FlightRecorder::FlightRecorder(const ServiceConfig& config, std::shared_ptr<spdlog::logger> log)
    : log_(std::move(log)), recorder_(open_recorder(config)) {
  // In the order asked for.
  const std::vector<recording::TopicSpec> topics = recording::select_topics(
      recording::dualpose_topics(config.prefix), {"twist", "set_pose", "pose/dual_quaternion"});
  const std::uint16_t frames = recording::declare_frames_channel(*recorder_);
  const auto declare = [&](const recording::TopicSpec& spec, std::uint16_t frames_channel) {
    return recording::declare_channel(*recorder_, spec, frames_channel, std::string(recording::kDefaultWorldFrame),
                                      recording::Payload::Sample);
  };
  twist_channel_ = declare(topics.at(0), 0);
  set_pose_channel_ = declare(topics.at(1), 0);
  pose_channel_ = declare(topics.at(2), frames);
}

FlightRecorder::~FlightRecorder() { close(); }

void FlightRecorder::close() noexcept {
  try {
    recorder_->close();
  } catch (const std::exception& e) {
    try {
      log_->error("flight recorder: {} (the files written before it are complete)", e.what());
    } catch (...) {  // NOLINT(bugprone-empty-catch): nothing is left to tell
    }
  }
}

std::uint64_t FlightRecorder::next_log_time() noexcept {
  const auto now = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
  // A clock stepped back (or two messages in one tick) must not reorder the file's log-time order.
  last_log_time_ = std::max(now, last_log_time_ + 1);
  return last_log_time_;
}

void FlightRecorder::push(std::uint16_t channel, std::uint64_t seq, std::span<const std::uint8_t> sample) noexcept {
  const mcap::Timestamp t = next_log_time();
  // The low 32 bits of seq, as `dualpose record` numbers messages; a drop is counted by the recorder.
  (void)recorder_->push(channel, static_cast<std::uint32_t>(seq), t, t, sample);
}

void FlightRecorder::twist(const BodyName& body, const TwistArrival& twist) noexcept {
  dualpose_msg_Twist msg{};
  static_assert(sizeof msg.body == sizeof body.data);
  std::memcpy(msg.body, body.data, sizeof msg.body);
  dds::to_wire(twist.sample, msg);
  push(twist_channel_, msg.seq, bytes_of(msg));
}

void FlightRecorder::set_pose(const BodyName& body, std::int64_t stamp_ns, const Pose& pose) noexcept {
  dualpose_msg_DualQuaternionPose msg{};
  dds::set_header(msg, body.data, stamp_ns, 0);
  msg.pose = dds::to_wire(pose.raw());  // as the sender sent it, sign included
  push(set_pose_channel_, 0, bytes_of(msg));
}

PublishCount FlightRecorder::publish(const PoseUpdate& update) noexcept {
  dualpose_msg_DualQuaternionPose msg{};
  dds::set_header(msg, update.body.data, update.stamp_ns, update.seq);
  dds::fill(msg, update.pose);  // as the DDS sink fills it
  push(pose_channel_, msg.seq, bytes_of(msg));
  return {};
}

void FlightRecorder::add_counters(Counters& counters) const {
  const mcap::Recorder& r = *recorder_;
  counters.add("recorder_messages", [&r] { return r.stats().messages; });
  counters.add("recorder_bytes", [&r] { return r.stats().bytes; });
  counters.add("recorder_dropped", [&r] { return r.stats().dropped; });
  counters.add("recorder_files", [&r] { return r.stats().files; });
}

}  // namespace dualpose::service
