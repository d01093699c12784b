#pragma once
// rt/<ns>/twist (geometry_msgs/msg/TwistStamped) -> Pipeline, inside a data-available listener
// on Cyclone's receive thread, as the dualpose twist topic (dds_transport/dds_twist_source.hpp).
//
// The body is header.frame_id verbatim (at most 63 bytes), the twist a body-frame twist, the stamp
// header.stamp. ROS messages carry no seq: a sample's seq is its stamp in nanoseconds (ros2/convert.hpp),
// so the order checks and the reorder window rest on the stamps, as for a dualpose sender's seqs.
#include "pipeline/pipeline.hpp"
#include "wire/ros2_names.hpp"

#include "dds/pubsub.hpp"

#include <cstdint>

namespace dualpose::service::ros2 {

class TwistStampedSource {
 public:
  /// Starts delivering at once; `pipeline` must outlive this object (or stop()). `depth`: the
  /// reader's keep-last depth (local; ROS 2 writers' depth does not need to match).
  TwistStampedSource(const dds::Participant& participant, const wire::ros2::TopicNames& names, std::int32_t depth,
                     Pipeline& pipeline);
  /// Deletes the reader (Cyclone waits for a listener call in progress).
  void stop() noexcept { reader_.reset(); }
  dds_entity_t reader() const noexcept { return reader_.get(); }

 private:
  static void on_data(dds_entity_t reader, void* arg);

  Pipeline& pipeline_;
  dds::Entity topic_;
  dds::Entity reader_;
};

}  // namespace dualpose::service::ros2
