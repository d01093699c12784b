#pragma once
/// @file pose_subscriber.hpp
/// Subscribes to the pose channels a client asks for (one handler per parameterization; a channel
/// whose handler is empty is not subscribed), for `dualpose echo --transport lcm`.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "lcm/subscriber.hpp"

namespace dualpose::lcm {

struct PoseHandlers {
  std::function<void(const dual_quaternion_pose_t&, std::int64_t recv_utime)> dual_quaternion;
  std::function<void(const dual_tensor_pose_t&, std::int64_t recv_utime)> dual_tensor;
  std::function<void(const position_quaternion_pose_t&, std::int64_t recv_utime)> position_quaternion;
  std::function<void(const rodrigues_pose_t&, std::int64_t recv_utime)> rodrigues;
  std::function<void(const screw_pose_t&, std::int64_t recv_utime)> screw;
  /// Refused messages on any of the channels (already counted).
  std::function<void(WireError, std::string_view channel)> error;
};

class PoseSubscriber {
 public:
  /// `channel_prefix` replaces "DUALPOSE_POSE_" (e.g. "ROBOT2_POSE_"); empty keeps the contract's.
  /// @throws std::runtime_error when a subscription fails.
  PoseSubscriber(Lcm& lcm, PoseHandlers handlers, const std::string& channel_prefix = {});
  PoseSubscriber(const PoseSubscriber&) = delete;
  PoseSubscriber& operator=(const PoseSubscriber&) = delete;

  std::uint64_t accepted() const noexcept;
  std::uint64_t rejected() const noexcept;
  std::uint64_t rejected_for(WireError e) const noexcept;

 private:
  template <class F>
  void for_each(F&& f) const;

  PoseHandlers handlers_;
  std::optional<Subscriber<dual_quaternion_pose_t>> dual_quaternion_;
  std::optional<Subscriber<dual_tensor_pose_t>> dual_tensor_;
  std::optional<Subscriber<position_quaternion_pose_t>> position_quaternion_;
  std::optional<Subscriber<rodrigues_pose_t>> rodrigues_;
  std::optional<Subscriber<screw_pose_t>> screw_;
};

}  // namespace dualpose::lcm
