#pragma once
// What the pipeline integrates, as it integrates it: each twist and set pose handed to a body's
// timeline, in the order the timelines get them (the flight recorder, flight_recorder/). A sample
// that never reaches a timeline (a bad name, a full registry, an admission's Skip or Kept) is
// counted, not tapped: replaying the tapped samples through `dualpose integrate` gives the poses
// the pipeline published, the timelines' own rejections included.
#include "pipeline/admission.hpp"
#include "pipeline/pose_sink.hpp"

#include <dualpose/pose.hpp>

#include <cstdint>

namespace dualpose::service {

class SampleTap {
 public:
  virtual ~SampleTap() = default;
  /// A twist about to be pushed into `body`'s timeline. Called on the receive thread, under the
  /// pipeline's lock, as PoseSink::publish: must not block, throw or allocate.
  virtual void twist(const BodyName& body, const TwistArrival& twist) noexcept = 0;
  /// A set pose about to be applied to `body`'s timeline (the pose as the sender sent it), as twist().
  virtual void set_pose(const BodyName& body, std::int64_t stamp_ns, const Pose& pose) noexcept = 0;
};

}  // namespace dualpose::service
