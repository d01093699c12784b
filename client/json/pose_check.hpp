#pragma once
/// @file json/pose_check.hpp
/// The input tolerances (README, "Input tolerances"): a pose from the numbers of one form,
/// checked and projected exactly onto SE(3), or InputError naming the field and the fault. The
/// JSON decoders (json/pose_json.hpp) read the numbers and call these; so does every other reader
/// of a pose from outside (the Python module's arrays), so that every door has the same tolerances
/// and the same messages.
///
/// The numbers are taken as finite (the readers check that first, field by field). `where` is the
/// path of the value in the input (e.g. "dual_quaternion"); a sub-field's path is made only when
/// it is at fault, so that a valid pose costs no string.

#include <optional>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/cayley.hpp"
#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_tensor.hpp"
#include "dualpose/dual_vector.hpp"
#include "dualpose/pose.hpp"
#include "dualpose/screw.hpp"

namespace dualpose::json {

/// How far (absolute, on dimensionless quantities; relative to max(1, size) on lengths) an
/// input may be from a valid pose before it is rejected. See README, "Input tolerances".
inline constexpr double kInputTolerance = 1e-6;

/// The largest position coordinate (m) a decoder accepts (one beyond it by at most
/// kInputTolerance relative is moved onto it). Far beyond any physical use, and far below where a
/// form of the pose overflows (|rho|^2 in norms, the screw's pitch |rho| / alpha): every form of an
/// accepted pose is finite, so `dualpose convert` can print all of them and read them back. A
/// value whose pose is not finite (an exponential or Rodrigues vector beyond ~1e154) is refused too.
inline constexpr double kMaxPosition = 1e100;

/// `real + eps dual` (fields "real", "dual"): |real| = 1 and real . dual = 0 within tolerance.
Pose checked_dual_quaternion(const Eigen::Quaterniond& real, const Eigen::Quaterniond& dual, std::string_view where);
/// `R + eps D` (fields "primal", "dual"): R a rotation, D R^T skew within tolerance.
Pose checked_dual_tensor(const DualTensor& t, std::string_view where);
/// A 4x4 homogeneous transform: last row 0 0 0 1, a rotation in the upper left.
Pose checked_matrix(const Eigen::Matrix4d& m, std::string_view where);
/// Position and orientation (field "orientation" a unit quaternion within tolerance).
Pose checked_position_quaternion(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation,
                                 std::string_view where);
/// cay_n of a Rodrigues vector (order and branch already in range); a singular one (no vector)
/// does not determine a pose.
Pose checked_rodrigues(const RodriguesVector& v, std::string_view where);
/// exp of a dual rotation vector.
Pose checked_exponential(const DualVector& log, std::string_view where);

/// A screw as read: `point` and `pitch` are empty when absent, hold an empty value for null.
struct ScrewInput {
  double angle = 0.0;
  double displacement = 0.0;
  std::optional<DualVector> axis;  ///< empty: null (the identity)
  std::optional<std::optional<Eigen::Vector3d>> point;
  std::optional<std::optional<double>> pitch;
};
/// The screw, axis normalized and made Plücker (u . m = 0); point and pitch, when given, must
/// agree with axis and angle (fields "axis", "point", "pitch").
Screw checked_screw(const ScrewInput& in, std::string_view where);
/// pose_from_screw of checked_screw.
Pose checked_screw_pose(const ScrewInput& in, std::string_view where);

}  // namespace dualpose::json
