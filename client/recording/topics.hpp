#pragma once
/// @file recording/topics.hpp
/// The topics a recording knows (docs/mcap.md §Layout, docs/protocol.md §DDS and §QoS): for each, its DDS
/// topic and type, its MCAP channel (topic, schema name and encoding, metadata), the QoS a
/// recorder reads it with (the contract's reliability and durability, so that it matches every
/// writer the contract allows, with a deep history so that it loses nothing) and the QoS a player
/// writes it with (what `dualpose send` and `dualposed` write it with).
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dds/qos.hpp"
#include "dds/topics.hpp"
#include "mcap/format.hpp"
#include "wire/pose_kinds.hpp"

namespace dualpose::recording {

enum class TopicKind : std::uint8_t { Twist, SetPose, Pose, Status, Status2, State, RosTwist, RosTf, RosOdom };

struct TopicSpec {
  std::string name;  ///< what --topics calls it: "twist", "set_pose", "pose/rodrigues", "status", "tf", "odom", ...
  TopicKind kind = TopicKind::Twist;
  wire::PoseKind pose_kind = wire::PoseKind::DualQuaternion;  ///< for TopicKind::Pose
  std::string dds_topic;                                      ///< "dualpose/twist", "rt/dualpose/twist", ...
  std::string channel_topic;    ///< the MCAP channel: the DDS name; ROS 2 topics by their ROS name ("/tf")
  std::string schema_name;      ///< "dualpose::msg::Twist", "geometry_msgs/msg/TwistStamped", ...
  std::string schema_encoding;  ///< "omgidl" or "ros2msg"
  const dds_topic_descriptor_t* descriptor = nullptr;
  bool recorded_by_default = true;
  bool played_by_default = false;

  bool ros2() const noexcept { return schema_encoding == "ros2msg"; }
  /// The schema's data (recording/schemas.hpp).
  std::string schema_data() const;
  /// The channel's metadata: ROS 2 topics carry offered_qos_profiles as rosbag2 writes it.
  std::map<std::string, std::string> channel_metadata() const;
  /// The recorder's reader. Twists are read by two: a transient-local one, which gets what a
  /// transient-local sender wrote before the match too, and a volatile one for the volatile
  /// senders only (as dualposed reads them); `durability` picks one of the two.
  dds::Qos reader_qos(dds::Durability durability = dds::Durability::TransientLocal) const;
  dds::Qos writer_qos() const;
  /// The Message record's sequence: the low 32 bits of the sample's seq (0 for a type without one).
  std::uint32_t sequence_of(std::span<const std::uint8_t> cdr) const;
};

/// dualpose's topics under `prefix`: twist, set_pose, the five pose kinds, status, status2 (and
/// state, the service's own, recorded only when asked for).
std::vector<TopicSpec> dualpose_topics(std::string_view prefix);
/// The ROS 2 profile's topics of namespace `ns`: rt/<ns>/twist and rt/tf (rt/<ns>/<body>/odom are
/// found at run time: ros2_odom_topic).
std::vector<TopicSpec> ros2_topics(std::string_view ns);
TopicSpec ros2_odom_topic(std::string_view ns, std::string_view dds_topic);
/// The body of an rt/<ns>/<body>/odom DDS topic name, or nullopt for another name.
std::optional<std::string> odom_body(std::string_view ns, std::string_view dds_topic);

/// What a recorded channel is, from its schema's name and its topic (any recording of these
/// types, by dualpose or another writer); nullopt for a channel no DDS topic stands behind
/// (/dualpose/frames, a schema of another kind).
std::optional<TopicSpec> spec_of_channel(const mcap::Channel& channel, const mcap::Schema* schema);

/// The specs `names` selects among `all` (by name, DDS topic or channel topic); throws
/// std::invalid_argument naming an unknown one and the known ones.
std::vector<TopicSpec> select_topics(const std::vector<TopicSpec>& all, const std::vector<std::string>& names);

}  // namespace dualpose::recording
