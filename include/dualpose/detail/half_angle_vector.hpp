#pragma once
/// @file detail/half_angle_vector.hpp
/// Dual vectors of the form `F(x_hat) r_hat` from a unit dual quaternion `(cos x_hat, r_hat)`,
/// `r_hat = sin(x_hat) u_hat`, `x_hat = a_hat / 2` (half the dual screw angle).
///
/// The principal Rodrigues vector (F = tan(x/n)/sin x) and the screw log (F = 2x/sin x) are both
/// of this form. Going through the screw axis u_hat would be singular at zero rotation (the axis
/// point grows like 1/alpha, docs/math.md §Numerics); this form is not: with x_du = -r0_du / sin x,
///   F(x_hat) r_hat = F r + eps (F r_du - r0_du G r),  G(x) = F'(x) / sin x,
/// and both F and G are analytic at x = 0 for these F. Near x = 0 the caller passes series values.

#include <cmath>

#include "dualpose/detail/precondition.hpp"
#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_vector.hpp"

namespace dualpose::detail {

/// |v|, also for the tiny: below ~1e-154 the squares that norm() sums are subnormal and keep a few
/// digits only (a screw axis r / |r| came out 1e-5 off unit length, found by tests/fuzz/pose_json);
/// there the scaled stableNorm() is exact. The usual norm() everywhere else.
inline double robust_norm(const Eigen::Vector3d& v) noexcept {
  const double n = v.norm();
  return n > 1e-150 ? n : v.stableNorm();
}
/// |r| = sin(x) of a rotation quaternion's vector part r.
inline double vector_norm(const Eigen::Quaterniond& q) noexcept { return robust_norm(q.vec()); }

/// @param canonical a unit dual quaternion with w >= 0
/// @return the half rotation angle x = alpha/2, rad, in [0, pi/2]
/// @pre w >= 0
inline double half_angle(const DualQuaternion& canonical) noexcept {
  DUALPOSE_PRECONDITION(!(canonical.real.w() < 0.0), "half_angle takes the canonical sign, w >= 0");
  return std::atan2(vector_norm(canonical.real), canonical.real.w());
}

/// @param canonical the unit dual quaternion (cos x_hat, r_hat), w >= 0
/// @param f F(x); @param g G(x) = F'(x)/sin(x), both at the primal half angle x
/// @return F(x_hat) r_hat
inline DualVector scale_vector_part(const DualQuaternion& canonical, double f, double g) noexcept {
  const Eigen::Vector3d r = canonical.real.vec();
  return {f * r, f * canonical.dual.vec() - (canonical.dual.w() * g) * r};
}

/// Below this half angle the callers switch to Taylor series: the series' first omitted term
/// is O(x^4) ~ 1e-16 relative there, and the closed forms lose digits to cancellation below it.
inline constexpr double kSeriesHalfAngle = 1e-4;

}  // namespace dualpose::detail
