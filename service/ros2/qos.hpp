#pragma once
// The QoS of every ROS 2 profile topic: ROS 2's default profile (rmw_qos_profile_default) as
// rmw_cyclonedds (Humble) sets it: reliable, volatile, keep-last 10, liveliness automatic, no
// deadline or lifespan, writers that do not dispose on deletion, plain CDR (XCDR1).
#include "dds/qos.hpp"

#include <cstdint>

namespace dualpose::service::ros2 {

inline constexpr std::int32_t kDefaultDepth = 10;

/// ROS 2's default QoS with a keep-last `depth` (the depth is local: it does not take part in
/// matching, so a reader may keep more than the writers do).
dds::Qos default_qos(std::int32_t depth = kDefaultDepth);

}  // namespace dualpose::service::ros2
