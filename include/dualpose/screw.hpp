#pragma once
/// @file screw.hpp
/// Screw parameters of a pose (docs/math.md §Screw; Mozzi-Chasles, Angeles section 1.3): dual
/// angle a_hat = alpha + eps d (alpha in [0, pi] rad, Angeles' sign convention sin(alpha) >= 0;
/// d = u . rho in m), Plücker dual unit axis u_hat = u + eps (p* x u), p* the axis point closest
/// to the origin (Angeles eq. 1.34), pitch d / alpha (m/rad). Rh = exp(a_hat U) = I + sin(a_hat) U
/// + (1 - cos(a_hat)) U^2 (Condurache eq. 2).

#include <algorithm>
#include <cmath>
#include <optional>

#include "dualpose/detail/half_angle_vector.hpp"
#include "dualpose/detail/precondition.hpp"
#include "dualpose/dual_number.hpp"
#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_tensor.hpp"
#include "dualpose/dual_vector.hpp"
#include "dualpose/pose.hpp"

namespace dualpose {

/// Screw parameters. Pure translation: angle 0, axis primal = direction of travel, moment 0,
/// point = origin, pitch empty. Identity: angle 0, displacement 0, axis, point and pitch empty.
struct Screw {
  double angle = 0.0;                    ///< alpha, rad, in [0, pi]
  double displacement = 0.0;             ///< d, m, along the axis
  std::optional<DualVector> axis;        ///< Plücker u + eps (p* x u), |u| = 1, moment in m
  std::optional<Eigen::Vector3d> point;  ///< p*, m: the axis point closest to the origin
  std::optional<double> pitch;           ///< d / alpha, m/rad
  bool pure_translation = false;         ///< no rotation, some displacement
  bool identity = false;                 ///< no motion at all
};

/// The screw of a pose, from its unit dual quaternion (robust at every angle, including 0 and pi).
/// A rotation too small for its screw to be finite (the pitch |rho| / alpha or the axis point
/// overflows: alpha far below 1e-200 rad) is taken as no rotation.
/// @param pose the pose
/// @return its screw parameters (docs/math.md §Screw)
inline Screw screw(const Pose& pose) noexcept {
  const DualQuaternion dq = pose.dual_quaternion();
  const Eigen::Vector3d rho = pose.position();
  const Eigen::Vector3d r = dq.real.vec();
  const double sin_x = detail::vector_norm(dq.real);
  Screw out;
  if (sin_x != 0.0) {
    const Eigen::Vector3d u = r / sin_x;
    const double cot_x = dq.real.w() / sin_x;  // cot(alpha/2)
    out.angle = 2.0 * detail::half_angle(dq);
    out.displacement = u.dot(rho);
    // rho = (I - R) p* + d u with p* . u = 0 gives p* = (rho_perp + cot(alpha/2) u x rho) / 2; the
    // rounding of rho - d u leaves ~1e-16 |rho| along u, which is taken off (p* . u = 0 exactly).
    Eigen::Vector3d p_star = 0.5 * (rho - out.displacement * u + cot_x * u.cross(rho));
    p_star -= p_star.dot(u) * u;
    out.axis = DualVector{u, p_star.cross(u)};
    out.point = p_star;
    out.pitch = out.displacement / out.angle;
    if (std::isfinite(*out.pitch) && out.axis->allFinite() && p_star.allFinite()) return out;
    out = Screw{};
  }
  const double d = detail::robust_norm(rho);  // no rotation at all
  out.displacement = d;
  if (d == 0.0) {
    out.identity = true;
  } else {
    out.pure_translation = true;
    out.axis = DualVector{rho / d, Eigen::Vector3d::Zero()};
    out.point = Eigen::Vector3d::Zero();
  }
  return out;
}

/// The pose of a screw: the unit dual quaternion (cos(a_hat/2), sin(a_hat/2) u_hat)
/// (Angeles eq. 1.84-1.87 as docs/math.md §Errata reads them). Point and pitch are not read.
/// @param s angle (rad, any), displacement (m) and axis; a screw without an axis is the identity
/// @return the pose exp(a_hat U)
/// @pre the axis, if any, is a Plücker unit line: |u| = 1 and u . moment = 0
inline Pose pose_from_screw(const Screw& s) noexcept {
  if (!s.axis) return Pose::identity();
  DUALPOSE_PRECONDITION(!(std::abs(s.axis->primal.squaredNorm() - 1.0) > detail::kPreconditionTolerance) &&
                            !(std::abs(s.axis->primal.dot(s.axis->dual)) >
                              detail::kPreconditionTolerance * std::max(1.0, s.axis->dual.norm())),
                        "the screw axis is not a unit Plücker line");
  const DualNumber half{0.5 * s.angle, 0.5 * s.displacement};
  return Pose::from_dual_quaternion(DualQuaternion::from_scalar_vector(cos(half), sin(half) * *s.axis));
}

/// A dual angle alpha + eps d (rad, m) and a dual unit axis.
struct DualAngleAxis {
  DualNumber angle;
  DualVector axis;
};
/// Dual angle and axis from the linear invariants of the orthogonal dual tensor (docs/math.md
/// §Screw; Angeles eq. 1.56, 1.61-1.65): vect(Rh) = sin(a_hat) u_hat, tr(Rh) = 1 + 2 cos(a_hat).
/// screw() is the robust path; this one is the paper's, kept as an independent check.
/// @param rh an orthogonal dual tensor
/// @return a_hat and u_hat; empty where sin(alpha) is 0 to 1e-12 (zero rotation or a half turn)
/// @pre rh's primal part is a rotation matrix
inline std::optional<DualAngleAxis> screw_from_linear_invariants(const DualTensor& rh) noexcept {
  DUALPOSE_PRECONDITION(detail::near_rotation(rh.primal), "not an orthogonal dual tensor");
  const DualVector v = rh.vector();
  const DualNumber c = (rh.trace() - DualNumber(1.0)) / DualNumber(2.0);  // cos(a_hat)
  const double sin_alpha = v.primal.norm();
  if (!(sin_alpha > 1e-12)) return std::nullopt;
  const double alpha = std::atan2(sin_alpha, c.re);
  // sin(a_hat) = sin a + eps d cos a and cos(a_hat) = cos a - eps d sin a; combining both dual
  // parts gives d without dividing by a small sine or cosine.
  const double d = (v.primal.dot(v.dual) / sin_alpha) * std::cos(alpha) - c.du * std::sin(alpha);
  const DualNumber a_hat{alpha, d};
  return DualAngleAxis{a_hat, (DualNumber(1.0) / sin(a_hat)) * v};
}

}  // namespace dualpose
