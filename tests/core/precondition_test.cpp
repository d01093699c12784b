/// The core's precondition checks (DUALPOSE_PRECONDITION, include/dualpose/detail/precondition.hpp):
/// in a debug build each documented @pre that is violated stops the process with a message naming
/// it, and values that satisfy it (NaN included: it propagates and is validated downstream) pass.
/// In a release build (NDEBUG) the checks are compiled out, and so are these tests. tools/test.sh
/// runs them in its Debug ASan/UBSan build of the core, together with every other core test, which
/// thereby also shows that no test violates a precondition.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_support.hpp"

namespace dualpose::test {
namespace {

#ifdef NDEBUG

TEST(Preconditions, CompiledOutInReleaseBuilds) {
  // The checks cost nothing here; that they fire is shown by the Debug build of tools/test.sh.
  const DualNumber inf = DualNumber(1.0) / DualNumber(0.0, 1.0);
  EXPECT_FALSE(std::isfinite(inf.re));
}

#else

constexpr const char* kFailed = "dualpose precondition failed";

TEST(PreconditionsDeathTest, DivisionByAPureDualNumber) {
  EXPECT_DEATH(static_cast<void>(DualNumber(1.0, 2.0) / DualNumber(0.0, 1.0)), kFailed);
}

TEST(PreconditionsDeathTest, SqrtAndPowersOfNonPositivePrimalParts) {
  EXPECT_DEATH(static_cast<void>(sqrt(DualNumber(0.0, 1.0))), kFailed);
  EXPECT_DEATH(static_cast<void>(pow(DualNumber(-1.0, 1.0), 0.5)), kFailed);
  EXPECT_DEATH(static_cast<void>(inverse_half_power(DualNumber(-2.0), 3)), kFailed);
  EXPECT_DEATH(static_cast<void>(pow(DualNumber(2.0), -1)), kFailed);
}

TEST(PreconditionsDeathTest, PosesFromValuesThatAreNotPoses) {
  const Eigen::Quaterniond not_unit(2.0, 0.0, 0.0, 0.0);
  EXPECT_DEATH(static_cast<void>(Pose::from_rotation_position(not_unit, Eigen::Vector3d::Zero())), kFailed);
  EXPECT_DEATH(static_cast<void>(Pose::from_dual_quaternion(
                   {Eigen::Quaterniond::Identity(), Eigen::Quaterniond(0.5, 0.0, 0.0, 0.0)})),
               kFailed);  // real . dual = 0.5: the parts are not orthogonal
  EXPECT_DEATH(static_cast<void>(
                   Pose::from_rotation_matrix_position(2.0 * Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())),
               kFailed);
  EXPECT_DEATH(
      static_cast<void>(Pose::from_rotation_matrix_position(-Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())),
      kFailed);  // orthogonal, but a reflection
  DualTensor not_skew = DualTensor::identity();
  not_skew.dual = Eigen::Matrix3d::Identity();
  EXPECT_DEATH(static_cast<void>(Pose::from_dual_tensor(not_skew)), kFailed);
  Eigen::Matrix4d bad_row = Eigen::Matrix4d::Identity();
  bad_row(3, 0) = 1.0;
  EXPECT_DEATH(static_cast<void>(Pose::from_matrix(bad_row)), kFailed);
}

TEST(PreconditionsDeathTest, ScrewAxesThatAreNotUnitLines) {
  Screw s;
  s.angle = 1.0;
  s.axis = DualVector{Eigen::Vector3d(2.0, 0.0, 0.0), Eigen::Vector3d::Zero()};
  EXPECT_DEATH(static_cast<void>(pose_from_screw(s)), kFailed);
  s.axis = DualVector{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX()};  // moment along the axis
  EXPECT_DEATH(static_cast<void>(pose_from_screw(s)), kFailed);
}

TEST(PreconditionsDeathTest, StepsAndHoldsOutsideTheirInterval) {
  const CayleyOrder& order = cayley_order(2);
  const DualVector w{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1.0, 0.0, 0.0)};
  EXPECT_DEATH(static_cast<void>(exact_chart_step(w, 0.0, order)), kFailed);
  const double tau[2] = {0.0, 1e-3};
  const DualVector twists[2] = {w, w};
  const HeldTwist held = hold_twist(Hold::Linear, tau, twists, 2);
  EXPECT_DEATH(static_cast<void>(step_twists(held, 0.5, 0.75)), kFailed);
  EXPECT_DEATH(static_cast<void>(cayley_exact_substep(Pose(), held, 0.5, 0.75, 1e-3, order, Frame::Space)), kFailed);
  EXPECT_DEATH(static_cast<void>(cayley_rk4_substep(Pose(), held, 0.0, 1.0, -1e-3, order, Frame::Body)), kFailed);
  EXPECT_DEATH(static_cast<void>(hold_twist(Hold::Linear, tau, twists, 0)), kFailed);
  const double not_at_zero[2] = {-1e-3, 1e-3};
  EXPECT_DEATH(static_cast<void>(hold_twist(Hold::Linear, not_at_zero, twists, 2)), kFailed);
}

TEST(PreconditionsDeathTest, TheMessageNamesTheCondition) {
  EXPECT_DEATH(static_cast<void>(DualNumber(1.0) / DualNumber(0.0)),
               "precondition failed: o.re != 0.0 \\(division by a dual number whose primal part is 0\\)");
}

TEST(Preconditions, ValuesThatSatisfyThemPass) {
  // Within the tolerance of a pose (a decoder's accepted input), and NaN, which propagates.
  const Eigen::Quaterniond almost(1.0 + 1e-6, 0.0, 0.0, 0.0);
  EXPECT_TRUE(Pose::from_rotation_position(almost, Eigen::Vector3d::Zero()).allFinite());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(
      Pose::from_dual_quaternion({Eigen::Quaterniond(nan, 0, 0, 0), Eigen::Quaterniond(0, 0, 0, 0)}).allFinite());
  EXPECT_TRUE(std::isnan((DualNumber(1.0) / DualNumber(nan)).re));
  EXPECT_TRUE(std::isnan(sqrt(DualNumber(nan)).re));
}

#endif

}  // namespace
}  // namespace dualpose::test
