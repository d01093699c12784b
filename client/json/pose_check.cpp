#include "json/pose_check.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "dualpose/exponential.hpp"
#include "json/json_fwd.hpp"
#include "json/primitives.hpp"

namespace dualpose::json {

namespace {

std::string number(double x) { return Json(x).dump(); }
std::string tolerance_note() { return " (tolerance " + number(kInputTolerance) + ")"; }

/// The input quaternion divided by its norm, which must be within tolerance of 1; `field` is
/// the sub-field of `where` it is read from.
Eigen::Quaterniond unit_quaternion(const Eigen::Quaterniond& q, std::string_view where, std::string_view field) {
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= kInputTolerance))
    fail(field_path(where, field), "quaternion norm " + number(norm) + " is not 1" + tolerance_note());
  return Eigen::Quaterniond(q.coeffs() / norm);
}

/// `where`, or its sub-field `field` when there is one.
std::string path_of(std::string_view where, std::string_view field) {
  return field.empty() ? std::string(where) : field_path(where, field);
}

/// The unit quaternion of a matrix that must be a rotation: R^T R = I and det R = +1.
Eigen::Quaterniond rotation_of(const Eigen::Matrix3d& r, std::string_view where, std::string_view field = {}) {
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= kInputTolerance))
    fail(path_of(where, field), "not a rotation: max |R^T R - I| = " + number(off) + tolerance_note());
  const double det = r.determinant();
  if (!(det > 0.0)) fail(path_of(where, field), "not a rotation: det R = " + number(det) + " (a reflection)");
  return Eigen::Quaterniond(r).normalized();
}

/// max(1, x): the scale a tolerance on a length is relative to.
double scale(double x) { return std::max(1.0, x); }

/// Every checked pose, last: finite, and every position coordinate within kMaxPosition (so that
/// every other form of it is finite too). A coordinate beyond it by at most the input tolerance
/// (a pose at the limit, rounded in another form) is moved onto it.
Pose checked(const Pose& pose, std::string_view where) {
  if (!pose.allFinite()) fail(where, "too large: the pose is not finite");
  const Eigen::Vector3d rho = pose.position();
  const double size = rho.cwiseAbs().maxCoeff();
  if (size <= kMaxPosition) return pose;
  if (!(size <= kMaxPosition * (1.0 + kInputTolerance)))
    fail(where, "position " + number(size) + " m is beyond the largest accepted, " + number(kMaxPosition) + " m");
  return Pose::from_rotation_position(pose.raw().real, rho.cwiseMax(-kMaxPosition).cwiseMin(kMaxPosition));
}

}  // namespace

Pose checked_dual_quaternion(const Eigen::Quaterniond& real, const Eigen::Quaterniond& dual, std::string_view where) {
  unit_quaternion(real, where, "real");
  const double dot = real.coeffs().dot(dual.coeffs());
  if (!(std::abs(dot) <= kInputTolerance * scale(dual.norm())))
    fail(where, "real and dual parts are not orthogonal: real . dual = " + number(dot) + " (tolerance " +
                    number(kInputTolerance) + " * max(1, |dual|))");
  Pose pose = Pose::from_dual_quaternion({real, dual});
  pose.normalize();  // |real| = 1 and real . dual = 0, exactly
  return checked(pose, where);
}

Pose checked_dual_tensor(const DualTensor& t, std::string_view where) {
  const Eigen::Quaterniond rotation = rotation_of(t.primal, where, "primal");
  const Eigen::Matrix3d x = t.dual * t.primal.transpose();  // skew(rho)
  const double asym = (x + x.transpose()).cwiseAbs().maxCoeff();
  if (!(asym <= kInputTolerance * scale(t.dual.cwiseAbs().maxCoeff())))
    fail(field_path(where, "dual"), "not skew(rho) R: max |D R^T + (D R^T)^T| = " + number(asym) + " (tolerance " +
                                        number(kInputTolerance) + " * max(1, max |D|))");
  return checked(Pose::from_rotation_position(rotation, vect(x)), where);
}

Pose checked_matrix(const Eigen::Matrix4d& m, std::string_view where) {
  const double last_row = (m.row(3) - Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)).cwiseAbs().maxCoeff();
  if (!(last_row <= kInputTolerance))
    fail(where, "not a rigid transform: the last row is not 0 0 0 1" + tolerance_note());
  const Eigen::Quaterniond rotation = rotation_of(m.topLeftCorner<3, 3>(), where);
  return checked(Pose::from_rotation_position(rotation, m.topRightCorner<3, 1>()), where);
}

Pose checked_position_quaternion(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation,
                                 std::string_view where) {
  return checked(Pose::from_rotation_position(unit_quaternion(orientation, where, "orientation"), position), where);
}

Pose checked_rodrigues(const RodriguesVector& v, std::string_view where) {
  if (v.singular()) fail(where, "a singular Rodrigues vector (vector null) does not determine a pose");
  return checked(cayley(*v.vector, CayleyOrder(v.order)), where);
}

Pose checked_exponential(const DualVector& log, std::string_view where) { return checked(exp(log), where); }

Screw checked_screw(const ScrewInput& in, std::string_view where) {
  Screw out;
  out.angle = in.angle;
  out.displacement = in.displacement;
  const bool point_given = in.point && *in.point, pitch_given = in.pitch && *in.pitch;
  if (!in.axis) {  // the identity
    if (!(std::abs(out.angle) <= kInputTolerance && std::abs(out.displacement) <= kInputTolerance))
      fail(field_path(where, "axis"), "null (the identity) but angle or displacement is not 0" + tolerance_note());
    if (point_given || pitch_given) fail(where, "axis is null (the identity): point and pitch must be null too");
    out.angle = out.displacement = 0.0;
    out.identity = true;
    return out;
  }
  DualVector line = *in.axis;
  const double norm = line.primal.norm();
  if (!(std::abs(norm - 1.0) <= kInputTolerance))
    fail(field_path(field_path(where, "axis"), "primal"), "not a unit vector: norm " + number(norm) + tolerance_note());
  line = (1.0 / norm) * line;
  const double dot = line.primal.dot(line.dual);
  if (!(std::abs(dot) <= kInputTolerance * scale(line.dual.norm())))
    fail(field_path(where, "axis"), "not a line: primal . dual = " + number(dot) + " (tolerance " +
                                        number(kInputTolerance) + " * max(1, |dual|))");
  line.dual -= dot * line.primal;  // Plücker condition, exactly
  out.axis = line;
  out.point = line.primal.cross(line.dual);  // p* = u x (p* x u) for unit u, p* . u = 0
  if (point_given) {
    const Eigen::Vector3d& p = **in.point;
    const double off = (p - *out.point).norm();
    if (!(off <= kInputTolerance * scale(p.norm())))
      fail(field_path(where, "point"), "not the axis point closest to the origin (u x moment): off by " + number(off));
  } else if (in.point) {
    fail(field_path(where, "point"), "null, but the axis is not (only the identity has no point)");
  }
  out.pure_translation = out.angle == 0.0;
  if (!out.pure_translation) out.pitch = out.displacement / out.angle;
  if (in.pitch) {
    if (!pitch_given != out.pure_translation)
      fail(field_path(where, "pitch"), out.pure_translation
                                           ? "must be null for a pure translation (angle 0)"
                                           : "null, but the angle is not 0 (pitch = displacement / angle)");
    if (out.pitch) {
      const double given = **in.pitch;
      if (!(std::abs(given - *out.pitch) <= kInputTolerance * scale(std::abs(given))))
        fail(field_path(where, "pitch"), number(given) + " is not displacement / angle = " + number(*out.pitch));
    }
  }
  return out;
}

Pose checked_screw_pose(const ScrewInput& in, std::string_view where) {
  return checked(pose_from_screw(checked_screw(in, where)), where);
}

}  // namespace dualpose::json
