#pragma once
/// @file integrator_steps.hpp
/// One integration step of the pose under a held twist, by the four methods of docs/protocol.md
/// §Integration, all on the Cayley map of order n (the equations: docs/math.md §Integrator).
/// Pure functions: no state, no allocation, no throw.
///
/// Local chart (RKMK): Rh(t) = cay_n(dv(t)) Rh_0 (space) or Rh_0 cay_n(dv(t)) (body), dv(0) = 0,
/// and dv obeys the kinematic equation of Condurache eq. 8: dv_dot = S(dv) w_hat (space),
/// S(dv)^T wB_hat (body). The step returns dv at the end of the step.

#include <algorithm>
#include <cmath>
#include <optional>

#include "dualpose/cayley.hpp"
#include "dualpose/detail/inline.hpp"
#include "dualpose/detail/precondition.hpp"
#include "dualpose/detail/tan_series.hpp"
#include "dualpose/enum_names.hpp"
#include "dualpose/tangent.hpp"
#include "dualpose/twist_hold.hpp"

namespace dualpose {

/// The frame of a twist (docs/math.md §Conventions): Space, Rh_dot = skew(w_hat) Rh; Body,
/// Rh_dot = Rh skew(wB_hat).
enum class Frame : std::uint8_t { Space = 0, Body = 1 };
template <>
struct EnumTable<Frame> {
  static constexpr std::array<EnumEntry<Frame>, 2> entries{{
      {Frame::Space, "space", "w + eps v0 in world coordinates (v0: the velocity of the point at the origin)"},
      {Frame::Body, "body", "the twist in body coordinates"},
  }};
};
inline const char* to_string(Frame f) noexcept { return enum_name(f); }

namespace detail {
/// The substep [sigma0, sigma0 + fraction] lies in the interval [0, 1] (to rounding) and h > 0.
inline bool valid_substep(double sigma0, double fraction, double h) noexcept {
  return !(sigma0 < -kPreconditionTolerance) && fraction > 0.0 && !(sigma0 + fraction > 1.0 + kPreconditionTolerance) &&
         h > 0.0;
}

/// dv_dot = S(dv) w (space) or S(dv)^T w (body); empty at the chart singularity.
DUALPOSE_HOT_INLINE std::optional<DualVector> chart_rate(const DualVector& dv, const DualVector& w,
                                                         const CayleyOrder& order, Frame frame) noexcept {
  const auto k = tangent_s_coefficients(dv, order);
  if (!k) return std::nullopt;
  return apply_tangent_s(*k, dv, w, frame == Frame::Body);
}
}  // namespace detail

/// The held twist where an RK4 step of length h samples it: at its start, middle and end
/// (rad/s, m/s).
struct StepTwists {
  DualVector start, mid, end;
};

/// @param twist the held twist of the interval
/// @param sigma0 where the substep starts, as a fraction of the interval
/// @param fraction the substep's length as a fraction of the interval
/// @return the held twist at the substep's start, middle and end
/// @pre 0 <= sigma0, 0 < fraction, sigma0 + fraction <= 1 (to rounding)
DUALPOSE_HOT_INLINE StepTwists step_twists(const HeldTwist& twist, double sigma0, double fraction) noexcept {
  DUALPOSE_PRECONDITION(detail::valid_substep(sigma0, fraction, 1.0), "a substep lies inside its interval");
  return {twist.at_fraction(sigma0), twist.at_fraction(sigma0 + 0.5 * fraction), twist.at_fraction(sigma0 + fraction)};
}

namespace detail {
/// Classical RK4 for dv_dot = S(dv) w(tau) from `v0` over one step of length h, given the first
/// stage k1 = S(v0) w(start). Empty if a later stage lands on a chart singularity.
inline std::optional<DualVector> rk4_after_first_stage(const DualVector& v0, const DualVector& k1, const StepTwists& w,
                                                       double h, const CayleyOrder& order, Frame frame) noexcept {
  const auto k2 = chart_rate(v0 + (0.5 * h) * k1, w.mid, order, frame);
  if (!k2) return std::nullopt;
  const auto k3 = chart_rate(v0 + (0.5 * h) * *k2, w.mid, order, frame);
  if (!k3) return std::nullopt;
  const auto k4 = chart_rate(v0 + h * *k3, w.end, order, frame);
  if (!k4) return std::nullopt;
  return v0 + (h / 6.0) * (k1 + 2.0 * (*k2 + *k3) + *k4);
}
}  // namespace detail

/// Classical RK4 for dv_dot = S(dv) w(tau) from `v0` over one step of length h: the global
/// Rodrigues vector (rodrigues-rk4).
/// @param v0 the Rodrigues dual vector of order n at the step's start
/// @param w the held twist at the step's start, middle and end
/// @param h the step, s; @param order n; @param frame the twist's frame (Body: S^T)
/// @return the vector at the step's end; empty if a stage lands on a chart singularity
/// @pre h > 0
inline std::optional<DualVector> rk4_chart_step(const DualVector& v0, const StepTwists& w, double h,
                                                const CayleyOrder& order, Frame frame) noexcept {
  DUALPOSE_PRECONDITION(h > 0.0, "a step has a positive length");
  const auto k1 = detail::chart_rate(v0, w.start, order, frame);
  if (!k1) return std::nullopt;
  return detail::rk4_after_first_stage(v0, *k1, w, h, order, frame);
}

/// The same RK4 step on the local chart, from dv = 0 (cayley-rk4). There S(0) = p_n(0)/(2 q_n(0)) I
/// = I/(2n) (p_n(0) = 1, q_n(0) = n; the V and v (x) v terms vanish), in either frame, so the
/// first stage is k1 = w(start)/(2n) exactly, without evaluating the coefficients.
/// @param w the held twist at the step's start, middle and end
/// @param h the step, s; @param order n; @param frame the twist's frame
/// @return dv(h), the chart increment over the step; empty if a stage lands on a chart singularity
/// @pre h > 0
inline std::optional<DualVector> rk4_local_chart_step(const StepTwists& w, double h, const CayleyOrder& order,
                                                      Frame frame) noexcept {
  DUALPOSE_PRECONDITION(h > 0.0, "a step has a positive length");
  const DualVector k1 = (1.0 / (2.0 * order.n())) * w.start;
  return detail::rk4_after_first_stage(DualVector::zero(), k1, w, h, order, frame);
}

/// The dual scalar g(s) of chart_of_rotation_vector, dv = g(s) theta_hat (below).
/// @param s theta_hat . theta_hat; @param order n
/// @return g(s) as a dual number
/// @pre s.re >= 0
DUALPOSE_HOT_INLINE DualNumber chart_scale(DualNumber s, const CayleyOrder& order) noexcept {
  const double c = 0.5 * order.inverse_n();  // 1/(2n)
  const double u = s.re * (c * c);           // z^2
  double g, dg;
  if (u <= detail::kTanSeriesMaxU) {
    const detail::TanOverZ t = detail::tan_over_z_series(u);
    g = c * t.value;
    dg = c * c * c * t.derivative;
  } else {
    const double y = std::sqrt(s.re), z = y * c, t = std::tan(z);
    g = t / y;
    dg = (z * (1.0 + t * t) - t) / (2.0 * y * s.re);
  }
  return {g, dg * s.du};
}

/// Branch 0 of the chart point of a screw motion given by its dual rotation vector theta_hat =
/// a_hat u_hat (Condurache eq. 4, k = 0): cay_n(dv) = exp(theta_hat) for
///   dv = tan(|theta_hat| / (2n)) theta_hat / |theta_hat| = g(s) theta_hat,  s = theta_hat . theta_hat,
///   g(s) = tan(z)/y = T(z^2)/(2n),  y = sqrt(s), z = y/(2n),  T(u) = tan(z)/z,
///   g'(s) = T'(z^2)/(8 n^3)  (= [z sec^2 z - tan z] / (2 y^3) in closed form),
/// evaluated as a dual function of s (never through |theta_hat|), so a pure translation is exact.
/// Rotations of at most n/4 rad (z <= 1/8: every step of the default configuration, whose
/// max_step_angle is 0.25 rad) use the series of T, larger ones std::tan.
/// @param theta the dual rotation vector (rad, m); @param order n
/// @return dv with cay_n(dv) = exp(theta_hat)
DUALPOSE_HOT_INLINE DualVector chart_of_rotation_vector(const DualVector& theta, const CayleyOrder& order) noexcept {
  return chart_scale(dot(theta, theta), order) * theta;
}

/// The exact local step for a twist w_hat held constant over h (cayley-exact): the chart point of
/// exp(h w_hat) (chart_of_rotation_vector), dv = tan(h |w_hat| / (2n)) w_hat / |w_hat|, so that
/// cay_n(dv) is exactly exp(h w_hat) (Condurache eq. 2, 4).
/// @param w the twist, constant over the step (rad/s, m/s); @param h the step, s; @param order n
/// @return dv, the chart increment with cay_n(dv) = exp(h w_hat)
/// @pre h > 0
DUALPOSE_HOT_INLINE DualVector exact_chart_step(const DualVector& w, double h, const CayleyOrder& order) noexcept {
  DUALPOSE_PRECONDITION(h > 0.0, "a step has a positive length");
  return chart_of_rotation_vector(h * w, order);
}

/// sqrt(3)/6: the Gauss-Legendre points of [0, 1] are 1/2 -+ sqrt(3)/6.
inline constexpr double kGaussOffset = 0.28867513459481288225;
/// sqrt(3), the scale of the twist's difference between the two Gauss points (magnus4_chart_step).
inline constexpr double kSqrt3 = 1.73205080756887729353;

namespace detail {
/// Omega of magnus4_chart_step from a1 = h/2 (w1 + w2) and a2 = sqrt(3) h (w2 - w1). The two nested
/// brackets in dot products: a1 . c = 0 (primal and dual part alike), so a1 x (a1 x c) =
/// -(a1 . a1) c, and a2 x c = (a2 . a2) a1 - (a1 . a2) a2; the three dual scalars are independent
/// of c, which shortens the step's dependency chain.
DUALPOSE_HOT_INLINE DualVector magnus4_rotation_vector(const DualVector& a1, const DualVector& a2,
                                                       Frame frame) noexcept {
  const DualVector c = cross(a1, a2);
  const DualNumber even = DualNumber(1.0 / 12.0) + DualNumber(1.0 / 720.0) * dot(a1, a1);
  const DualNumber along_a1 = DualNumber(1.0) - DualNumber(1.0 / 240.0) * dot(a2, a2);
  const DualNumber along_a2 = DualNumber(1.0 / 240.0) * dot(a1, a2);
  return along_a1 * a1 + along_a2 * a2 + (frame == Frame::Space ? -even : even) * c;
}
}  // namespace detail

/// The Magnus-type step of the local chart (cayley-magnus4; the derivation: docs/math.md §Magnus4).
///
/// The chart ODE dv_dot = S(dv) w_hat(t), dv(0) = 0 (Condurache eq. 8), with S expanded about
/// v = 0 to third order,
///   S(v) = I/(2n) - V/2 + (1 - n^2)/(6n) (v.v) I + (n^2 + 2)/(6n) v (x) v + O(|v|^4),
/// is solved to O(h^4) by dv(h) = Omega/(2n) + (Omega.Omega) Omega/(24 n^3), Omega the Magnus
/// series of Rh_dot = skew(w_hat) Rh: the first two terms of dv = g(Omega.Omega) Omega, the chart
/// point of exp(Omega) (chart_of_rotation_vector), which is evaluated in full, so that the chart
/// adds no error of any order and a twist held constant over the step is integrated exactly.
///
/// Omega from the twist at the two Gauss points tau1,2 = h (1/2 -+ sqrt(3)/6) (Blanes, Casas & Ros,
/// BIT 40 (2000), the sixth-order Omega with alpha_3 = 0), the bracket of se(3) being the dual
/// cross product, [skew(a), skew(b)] = skew(a x b):
///   a1 = h/2 (w1 + w2),  a2 = sqrt(3) h (w2 - w1),  c = a1 x a2,
///   space:  Omega = a1 - c/12 - a2 x c/240 + a1 x (a1 x c)/720
///   body:   Omega = a1 + c/12 - a2 x c/240 - a1 x (a1 x c)/720   (Rh_dot = Rh skew(wB_hat))
/// a1 - c/12 is the classical fourth-order two-point Magnus step (local error O(h^5) for any
/// smooth twist; -c/12 = sqrt(3)/12 h^2 w2 x w1). The two nested brackets are its h^5 terms that
/// two points determine: with them the step is exact to O(h^7) for a twist linear over the step
/// (the linear hold), and stays fourth order with a smaller error otherwise (BENCHMARKS.md).
/// @param w1 the twist at tau1, @param w2 at tau2 (rad/s, m/s, in `frame`); @param h the step, s
/// @param order n; @param frame the twists' frame
/// @return dv(h), the chart increment over the step
/// @pre h > 0
DUALPOSE_HOT_INLINE DualVector magnus4_chart_step(const DualVector& w1, const DualVector& w2, double h,
                                                  const CayleyOrder& order, Frame frame) noexcept {
  DUALPOSE_PRECONDITION(h > 0.0, "a step has a positive length");
  return chart_of_rotation_vector(
      detail::magnus4_rotation_vector((0.5 * h) * (w1 + w2), (kSqrt3 * h) * (w2 - w1), frame), order);
}

/// How far (in |q_r|^2 - 1 and 2 q_r.q_d / max(1, |q_d|)) a composed pose may drift off the unit
/// dual quaternions before apply_chart_step re-projects it.
inline constexpr double kReprojectTolerance = 1e-14;

/// Re-projects onto the unit dual quaternions only once rounding has moved the pose measurably off
/// them. Re-projecting after every step costs accuracy: each normalize() rounds every component once
/// more, with a bias that repeats step after step (the step quaternion is nearly the same each time),
/// and over 10^5 cayley-exact steps of a constant twist that added up to 2.3e-12 rad of attitude
/// error (n = 5; docs/protocol.md §Integration allows 1e-12). With the threshold the worst case is
/// 9e-14 rad, the pose stays within ~4e-14 of SE(3), and about one step in 70 re-projects.
/// @param pose a composed pose, re-projected in place when needed
DUALPOSE_HOT_INLINE void reproject_if_needed(Pose& pose) noexcept {
  // The dual test squared (no sqrt: the pose's own chain of steps runs through this test).
  const DualNumber sq = pose.raw().squared_norm();
  constexpr double tol2 = kReprojectTolerance * kReprojectTolerance;
  if (std::abs(sq.re - 1.0) > kReprojectTolerance ||
      sq.du * sq.du > tol2 * std::max(1.0, pose.raw().dual.coeffs().squaredNorm()))
    pose.normalize();
}

/// Applies a chart increment, then re-projects onto the unit dual quaternions when needed so that
/// rounding does not drift off SE(3).
/// @param pose the pose at the step's start; @param dv the chart increment; @param order n
/// @param frame Space: cay_n(dv) Rh; Body: Rh cay_n(dv)
/// @return the pose at the step's end
DUALPOSE_HOT_INLINE Pose apply_chart_step(const Pose& pose, const DualVector& dv, const CayleyOrder& order,
                                          Frame frame) noexcept {
  const Pose step = cayley(dv, order);
  Pose next = frame == Frame::Space ? step * pose : pose * step;
  reproject_if_needed(next);
  return next;
}

/// The same composition split as cay_n(dv) = W + C dv (dual scalars W, C of cayley_coefficients,
/// dv a pure dual quaternion): W Rh + C (dv Rh) (space) or W Rh + C (Rh dv) (body). It takes more
/// operations, but the product with dv no longer waits for W and C, so their division overlaps
/// with it. That pays where the step is one short dependency chain (cayley-exact, cayley-magnus4),
/// not after RK4's stages, which keep the plain form (BENCHMARKS.md, "Integrator", ns per step).
/// Here dv = G theta is given as a dual scale G of a direction theta with theta . theta known:
/// the product with theta starts as soon as theta is known, before G.
/// @param pose the pose at the step's start; @param scale G; @param direction theta
/// @param direction_squared theta . theta; @param order n; @param frame as for apply_chart_step
/// @return the pose at the step's end, apply_chart_step's for dv = G theta to rounding
DUALPOSE_HOT_INLINE Pose apply_scaled_chart_step(const Pose& pose, DualNumber scale, const DualVector& direction,
                                                 DualNumber direction_squared, const CayleyOrder& order,
                                                 Frame frame) noexcept {
  const DualQuaternion increment = DualQuaternion::from_scalar_vector(DualNumber(0.0), direction);
  const DualQuaternion moved = frame == Frame::Space ? increment * pose.raw() : pose.raw() * increment;
  const CayleyCoefficients k = cayley_coefficients(scale * scale * direction_squared, order);
  Pose next = Pose::from_dual_quaternion(k.scalar * pose.raw() + (k.vector * scale) * moved);
  reproject_if_needed(next);
  return next;
}

/// apply_scaled_chart_step for dv itself (G = 1).
/// @param pose, dv, order, frame as for apply_chart_step
DUALPOSE_HOT_INLINE Pose apply_chart_step_split(const Pose& pose, const DualVector& dv, const CayleyOrder& order,
                                                Frame frame) noexcept {
  const DualQuaternion increment = DualQuaternion::from_scalar_vector(DualNumber(0.0), dv);
  const DualQuaternion moved = frame == Frame::Space ? increment * pose.raw() : pose.raw() * increment;
  const CayleyCoefficients k = cayley_coefficients(dot(dv, dv), order);
  Pose next = Pose::from_dual_quaternion(k.scalar * pose.raw() + k.vector * moved);
  reproject_if_needed(next);
  return next;
}

/// One cayley-exact substep: the held twist at mid-substep, taken as constant over it
/// (docs/protocol.md §Integration), stepped exactly on the local chart.
/// @param pose the pose at the substep's start; @param twist the interval's held twist
/// @param sigma0 where the substep starts and @param fraction how long it is, as fractions of the interval
/// @param h its length, s; @param order n; @param frame the twist's frame
/// @return the pose at the substep's end
/// @pre 0 <= sigma0, 0 < fraction, sigma0 + fraction <= 1 (to rounding), h > 0
DUALPOSE_HOT_INLINE Pose cayley_exact_substep(const Pose& pose, const HeldTwist& twist, double sigma0, double fraction,
                                              double h, const CayleyOrder& order, Frame frame) noexcept {
  DUALPOSE_PRECONDITION(detail::valid_substep(sigma0, fraction, h), "a substep lies inside its interval");
  const DualVector mid = twist.at_fraction(sigma0 + 0.5 * fraction);
  return apply_chart_step_split(pose, exact_chart_step(mid, h, order), order, frame);
}

/// One cayley-magnus4 substep: the held twist at the substep's two Gauss points, the
/// fourth-order Magnus step on the local chart (magnus4_chart_step), one cay_n.
/// @param pose, twist, sigma0, fraction, h, order, frame as for cayley_exact_substep
/// @return the pose at the substep's end
/// @pre as for cayley_exact_substep
DUALPOSE_HOT_INLINE Pose cayley_magnus4_substep(const Pose& pose, const HeldTwist& twist, double sigma0,
                                                double fraction, double h, const CayleyOrder& order,
                                                Frame frame) noexcept {
  DUALPOSE_PRECONDITION(detail::valid_substep(sigma0, fraction, h), "a substep lies inside its interval");
  const double mid = sigma0 + 0.5 * fraction;
  DualVector a1, a2;
  if (twist.degree <= 1) {
    // Linear (or constant): the Gauss points' mean is the mid-substep twist and sqrt(3) (w2 - w1)
    // is the change over the substep, fraction c1, with no evaluation at the points themselves.
    a1 = h * (twist.degree == 1 ? twist.at_fraction(mid) : twist.c[0]);
    a2 = twist.degree == 1 ? (h * fraction) * twist.c[1] : DualVector::zero();
  } else {
    const double offset = kGaussOffset * fraction;
    const DualVector w1 = twist.at_fraction(mid - offset), w2 = twist.at_fraction(mid + offset);
    a1 = (0.5 * h) * (w1 + w2);
    a2 = (kSqrt3 * h) * (w2 - w1);
  }
  const DualVector omega = detail::magnus4_rotation_vector(a1, a2, frame);
  const DualNumber omega_squared = dot(omega, omega);
  return apply_scaled_chart_step(pose, chart_scale(omega_squared, order), omega, omega_squared, order, frame);
}

/// One cayley-rk4 substep: RK4 on the local chart.
/// @param pose, twist, sigma0, fraction, h, order, frame as for cayley_exact_substep
/// @return the pose at the substep's end; empty if a stage lands on a chart singularity
/// @pre as for cayley_exact_substep
DUALPOSE_HOT_INLINE std::optional<Pose> cayley_rk4_substep(const Pose& pose, const HeldTwist& twist, double sigma0,
                                                           double fraction, double h, const CayleyOrder& order,
                                                           Frame frame) noexcept {
  DUALPOSE_PRECONDITION(detail::valid_substep(sigma0, fraction, h), "a substep lies inside its interval");
  const auto dv = rk4_local_chart_step(step_twists(twist, sigma0, fraction), h, order, frame);
  if (!dv) return std::nullopt;
  return apply_chart_step(pose, *dv, order, frame);
}

}  // namespace dualpose
