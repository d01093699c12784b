#include "dds/topics.hpp"

namespace dualpose::dds {

const char* to_string(PoseKind k) noexcept {
  switch (k) {
    case PoseKind::DualQuaternion: return "dual_quaternion";
    case PoseKind::DualTensor: return "dual_tensor";
    case PoseKind::PositionQuaternion: return "position_quaternion";
    case PoseKind::Rodrigues: return "rodrigues";
    case PoseKind::Screw: return "screw";
  }
  return "unknown";
}

std::optional<PoseKind> parse_pose_kind(std::string_view s) noexcept {
  for (PoseKind k : kAllPoseKinds)
    if (s == to_string(k)) return k;
  return std::nullopt;
}

}  // namespace dualpose::dds
