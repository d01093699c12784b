// client/motions: each reference motion's closed-form body twist is the derivative of its closed-form
// pose, g(t)^-1 g'(t), so that the accuracy study's ground truth and the twists fed to the integrator
// describe the same motion.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dualpose/exponential.hpp"
#include "motions/reference_motions.hpp"

namespace {

using dualpose::DualVector;
using dualpose::Pose;

/// log(g(t - h)^-1 g(t + h)) / 2h: the body twist at t up to O(h^2).
template <class Motion>
DualVector central_difference(const Motion& m, double t, double h) {
  return (1.0 / (2.0 * h)) * dualpose::log(m.pose(t - h).inverse() * m.pose(t + h));
}

template <class Motion>
void expect_twist_is_derivative_of_pose(const Motion& m, const std::string& name) {
  for (const double t : {0.0, 0.0123, 0.25, 0.5, 0.777, 1.0, 3.3}) {
    const DualVector exact = m.body_twist(t);
    const DualVector numeric = central_difference(m, t, 1e-5);
    const double scale = std::max(1.0, exact.primal.norm() + exact.dual.norm());
    EXPECT_LE((numeric.primal - exact.primal).norm(), 1e-7 * scale) << name << " t = " << t;
    EXPECT_LE((numeric.dual - exact.dual).norm(), 1e-7 * scale) << name << " t = " << t;
  }
}

TEST(ReferenceMotions, ConingTwistIsTheDerivativeOfItsPose) {
  expect_twist_is_derivative_of_pose(dualpose::motions::ConingMotion{}, "coning (defaults)");
  // The form `dualpose send --motion coning` uses: a wider, slower cone.
  expect_twist_is_derivative_of_pose(dualpose::motions::ConingMotion{0.3, 2.0 * dualpose::kPi * 0.5, 0.5},
                                     "coning (send)");
}

TEST(ReferenceMotions, TwoScrewTwistIsTheDerivativeOfItsPose) {
  expect_twist_is_derivative_of_pose(dualpose::motions::TwoScrewMotion{}, "two screws");
}

TEST(ReferenceMotions, ConingKeepsItsConeAndItsDrift) {
  const dualpose::motions::ConingMotion m;
  const double drift = -2.0 * m.omega * std::sin(0.5 * m.alpha) * std::sin(0.5 * m.alpha);
  for (const double t : {0.0, 0.1, 0.37}) {
    // The body x axis stays at the half-angle alpha from the world x axis.
    const Eigen::Vector3d x = m.pose(t).rotation() * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(std::acos(x.x()), m.alpha, 1e-12) << "t = " << t;
    EXPECT_NEAR(m.body_twist(t).primal.x(), drift, 1e-12) << "t = " << t;
  }
  EXPECT_LE(m.pose(0.0).position().norm(), 1e-15);  // starts at the origin
}

TEST(ReferenceMotions, TwoScrewStartsAtTheIdentity) {
  const Pose g0 = dualpose::motions::TwoScrewMotion{}.pose(0.0);
  EXPECT_LE(g0.position().norm(), 1e-15);
  EXPECT_NEAR(std::abs(g0.rotation().w()), 1.0, 1e-15);
}

}  // namespace
