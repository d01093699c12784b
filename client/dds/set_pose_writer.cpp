#include "dds/set_pose_writer.hpp"

#include "dds/convert.hpp"
#include "dds/pubsub.hpp"
#include "dds/qos.hpp"

#include <stdexcept>
#include <string>

namespace dualpose::dds {

namespace {
std::string seconds(std::chrono::nanoseconds t) { return std::to_string(std::chrono::duration<double>(t).count()); }
}  // namespace

void write_set_pose(const Participant& participant, const TopicNames& names, std::string_view body,
                    std::int64_t stamp_ns, const Pose& pose, std::chrono::nanoseconds timeout) {
  dualpose_msg_DualQuaternionPose msg{};
  if (!set_key(msg.body, body))
    throw std::invalid_argument("body name longer than " + std::to_string(wire::kMaxNameBytes) + " bytes");
  msg.stamp_ns = stamp_ns;
  msg.seq = 0;
  fill(msg, pose);
  Writer<dualpose_msg_DualQuaternionPose> writer(participant, names.set_pose(), set_pose_qos());
  // Volatile: a set pose written before the service's reader matched would be lost.
  if (!writer.wait_for_readers(1, timeout))
    throw std::runtime_error("no dualposed reads " + names.set_pose() + " (waited " + seconds(timeout) + " s)");
  writer.write_or_throw(msg);
  if (dds_wait_for_acks(writer.handle(), static_cast<dds_duration_t>(timeout.count())) != DDS_RETCODE_OK)
    throw std::runtime_error("the set pose was not acknowledged within " + seconds(timeout) + " s");
}

}  // namespace dualpose::dds
