#include "recording/inputs.hpp"

#include <map>
#include <stdexcept>

#include "dds/convert.hpp"
#include "json/pose_json.hpp"
#include "json/twist_json.hpp"
#include "recording/cdr.hpp"
#include "recording/topics.hpp"

#include <nlohmann/json.hpp>

namespace dualpose::recording {
namespace {

constexpr std::int64_t kNsPerSecond = 1000000000;

json::Json twist_line(std::span<const std::uint8_t> cdr) {
  const auto m = decode<dualpose_msg_Twist>(cdr);
  TwistSample sample;
  if (!dds::to_core(m, sample))
    throw std::invalid_argument("frame " + std::to_string(m.frame) + " is not SPACE or BODY");
  return json::twist_sample_to_json(dds::key_view(m.body), sample);
}

json::Json set_pose_line(std::span<const std::uint8_t> cdr) {
  const auto m = decode<dualpose_msg_DualQuaternionPose>(cdr);
  return json::Json{{"body", dds::key_view(m.body)},
                    {"stamp_ns", m.stamp_ns},
                    {"set_pose", {{"dual_quaternion", json::dual_quaternion_to_json(dds::to_core(m.pose))}}}};
}

/// A TwistStamped as the service reads it (service/ros2/convert.hpp): a body-frame sample whose
/// seq is its stamp in nanoseconds, so that a late one is reordered as the service reorders it.
json::Json ros_twist_line(std::span<const std::uint8_t> cdr) {
  const RosTwistStamped m = decode_ros_twist_stamped(cdr);
  if (m.nanosec >= kNsPerSecond) throw std::invalid_argument("header.stamp.nanosec is not below 10^9");
  TwistSample sample;
  sample.stamp_ns = static_cast<std::int64_t>(m.sec) * kNsPerSecond + static_cast<std::int64_t>(m.nanosec);
  if (sample.stamp_ns < 0) throw std::invalid_argument("header.stamp is before 1970 (stamp_before_epoch)");
  sample.seq = static_cast<std::uint64_t>(sample.stamp_ns);
  sample.frame = Frame::Body;
  sample.twist = DualVector{Eigen::Vector3d(m.angular[0], m.angular[1], m.angular[2]),
                            Eigen::Vector3d(m.linear[0], m.linear[1], m.linear[2])};
  return json::twist_sample_to_json(m.frame_id, sample);
}

}  // namespace

void for_each_input(mcap::Reader& reader, const InputVisitor& visit) {
  reader.complete_from_scan();
  std::map<std::uint16_t, TopicKind> kinds;
  for (const auto& [id, channel] : reader.channels()) {
    const mcap::Schema* schema = channel.schema_id != 0 ? &reader.schemas().at(channel.schema_id) : nullptr;
    if (const std::optional<TopicSpec> spec = spec_of_channel(channel, schema))
      if (spec->kind == TopicKind::Twist || spec->kind == TopicKind::SetPose || spec->kind == TopicKind::RosTwist)
        kinds.emplace(id, spec->kind);
  }
  bool twists = false;
  for (const auto& [id, kind] : kinds) twists = twists || kind != TopicKind::SetPose;
  if (!twists) throw std::invalid_argument("the recording has no twist channel (dualpose::msg::Twist or TwistStamped)");

  mcap::ReadOptions options;
  options.channel_filter = [&kinds](const mcap::Channel& c) { return kinds.count(c.id) != 0; };
  reader.read_messages(options, [&](const mcap::MessageView& m) {
    const std::string where = "channel \"" + m.channel.topic + "\", log time " + std::to_string(m.header.log_time);
    const TopicKind kind = kinds.at(m.channel.id);
    json::Json line;
    try {
      if (kind == TopicKind::Twist) line = twist_line(m.data);
      if (kind == TopicKind::SetPose) line = set_pose_line(m.data);
      if (kind == TopicKind::RosTwist) line = ros_twist_line(m.data);
    } catch (const std::exception& e) {
      line = json::Json{{"error", e.what()}};
    }
    visit(line, where);
    return true;
  });
}

}  // namespace dualpose::recording
