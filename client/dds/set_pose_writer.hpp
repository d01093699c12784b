#pragma once
// Client API: tell a running dualposed that a body's pose at a stamp is a given pose, on
// `<prefix>set_pose` (docs/protocol.md §DDS): `dualpose set-pose` and the Python module's set_pose.
#include "dds/entity.hpp"
#include "dds/topics.hpp"

#include <dualpose/pose.hpp>

#include <chrono>
#include <cstdint>
#include <string_view>

namespace dualpose::dds {

/// Writes one DualQuaternionPose (seq 0, ignored) for `body` at `stamp_ns` and waits until a
/// reader (the service) acknowledged it: the topic is volatile, so the writer first waits for a
/// matched reader, each wait at most `timeout`.
/// @throws std::invalid_argument for a body longer than wire::kMaxNameBytes; std::runtime_error
/// when no reader matched or acknowledged within `timeout`, or a DDS call failed
void write_set_pose(const Participant& participant, const TopicNames& names, std::string_view body,
                    std::int64_t stamp_ns, const Pose& pose, std::chrono::nanoseconds timeout);

}  // namespace dualpose::dds
