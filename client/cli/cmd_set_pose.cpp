// dualpose set-pose --body NAME --pose POSE_JSON [--stamp-ns N] [--transport dds|lcm] [--domain D]
//                   [--prefix P] [--lcm-url URL] [--wait-timeout S]
//
// Tells dualposed that body NAME's pose at stamp N is POSE_JSON (a pose object in any JSON form,
// docs/protocol.md §JSON forms): one DualQuaternionPose on <prefix>set_pose (DDS; its seq is 0 and
// ignored) or one dual_quaternion_pose_t on DUALPOSE_SET_POSE (LCM). The default stamp is the wall
// clock now, the clock `dualpose send --motion` stamps with. What the service does with it is
// README "State and recovery"; its outcome is counted in <prefix>status2.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/commands.hpp"
#include "cli/transport.hpp"
#include "dds/entity.hpp"
#include "dds/set_pose_writer.hpp"
#include "json/pose_json.hpp"
#include "lcm/channels.hpp"
#include "lcm/codec.hpp"
#include "lcm/convert.hpp"
#include "lcm/lcm_handle.hpp"

namespace dualpose::cli {

namespace {

struct SetPoseOptions {
  TransportOptions transport;
  std::string body;
  std::string pose;
  std::optional<std::int64_t> stamp_ns;
  double wait_timeout_s = 10.0;
};

void send_dds(const SetPoseOptions& o, std::int64_t stamp_ns, const Pose& pose) {
  const dds::Participant participant(o.transport.domain ? static_cast<dds_domainid_t>(*o.transport.domain)
                                                        : DDS_DOMAIN_DEFAULT);
  dds::write_set_pose(
      participant, dds::TopicNames{o.transport.prefix}, o.body, stamp_ns, pose,
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(o.wait_timeout_s)));
}

void send_lcm(const SetPoseOptions& o, std::int64_t stamp_ns, const Pose& pose) {
  lcm::Lcm handle(o.transport.lcm_url);
  dual_quaternion_pose_t msg;
  lcm::to_wire(lcm::PoseHeader{o.body, stamp_ns, 0}, pose, msg);
  lcm::EncodeBuffer buffer{};
  lcm::WireError error = lcm::WireError::kNone;
  const std::size_t n = lcm::encode(msg, buffer, &error);
  if (error != lcm::WireError::kNone) throw std::invalid_argument("set pose: " + std::string(lcm::to_string(error)));
  if (!handle.publish(std::string(lcm::kSetPoseChannel).c_str(), std::span<const std::uint8_t>(buffer.data(), n)))
    throw std::runtime_error("lcm_publish on " + std::string(lcm::kSetPoseChannel) + " failed");
}

void run_set_pose(const SetPoseOptions& o) {
  if (o.body.empty()) throw CLI::ValidationError("--body", "must not be empty");
  if (o.body.size() > wire::kMaxNameBytes)
    throw CLI::ValidationError("--body", "longer than " + std::to_string(wire::kMaxNameBytes) + " bytes");
  Pose pose;
  try {
    pose = json::pose_from_json(json::Json::parse(o.pose));
  } catch (const std::exception& e) {
    throw CLI::ValidationError("--pose", e.what());
  }
  const std::int64_t stamp =
      o.stamp_ns
          ? *o.stamp_ns
          : std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
                .count();
  if (o.transport.transport == "lcm")
    send_lcm(o, stamp, pose);
  else
    send_dds(o, stamp, pose);
}

}  // namespace

void register_set_pose(CLI::App& app) {
  auto options = std::make_shared<SetPoseOptions>();
  CLI::App* sub = app.add_subcommand("set-pose", "Set a body's pose at a stamp in a running dualposed");
  sub->add_option("--body", options->body, "The body")->required();
  sub->add_option("--pose", options->pose, "Its pose, a pose object in any form, e.g. '{\"matrix\":[...]}'")
      ->required();
  sub->add_option("--stamp-ns", options->stamp_ns, "The stamp the pose is at, ns (default: the wall clock now)");
  sub->add_option("--wait-timeout", options->wait_timeout_s,
                  "DDS: wait at most this long (s) for the service's reader and its acknowledgement")
      ->capture_default_str();
  add_transport_options(*sub, options->transport);
  sub->callback([options] { run_set_pose(*options); });
}

}  // namespace dualpose::cli
