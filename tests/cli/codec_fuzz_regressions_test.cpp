// Inputs the fuzz harnesses (tests/fuzz) broke the JSON codecs with, one test each, named by what
// went wrong; each input is also in tests/fuzz/corpus/<harness>/crash-<what>.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "json/pose_json.hpp"
#include "json/twist_json.hpp"

namespace dualpose::json {
namespace {

std::string refusal(const char* text) {
  try {
    const Pose pose = pose_from_json(Json::parse(text));
    return "accepted: " + pose_to_json(pose, Form::DualQuaternion, cayley_order(2)).dump();
  } catch (const InputError& e) {
    return e.what();
  }
}

// pose_json: exp() of a dual vector whose norm overflows is NaN; it was returned as the pose.
TEST(PoseCodecFuzzRegressions, ExponentialTooLargeForAFinitePoseIsRefused) {
  EXPECT_EQ(refusal(R"({"exponential":{"primal":[1e200,1e200,0],"dual":[0,0,0]}})"),
            "exponential: too large: the pose is not finite");
}

// pose_json: cay_n of a Rodrigues vector beyond ~1e154 (|v|^2 overflows) is NaN, returned as the pose.
TEST(PoseCodecFuzzRegressions, RodriguesTooLargeForAFinitePoseIsRefused) {
  EXPECT_EQ(refusal(R"({"rodrigues":{"order":1,"vector":{"primal":[1e300,0,0],"dual":[0,1e300,0]}}})"),
            "rodrigues: too large: the pose is not finite");
}

// pose_json: cay_2 of a Rodrigues vector of 7.5e9 came 3.6e-12 off SE(3), beyond the harness's
// 1e-12: w's dual part was the rounding of two cancelling terms (tests/core, CoreFuzzRegressions).
TEST(PoseCodecFuzzRegressions, RodriguesOfAHugeVectorIsOnSE3) {
  const Pose pose = pose_from_json(Json::parse(
      R"({"rodrigues":{"order":2,"branch":1,"vector":{"primal":[3.405995358726047,-1.41950562561385042164,7536686553],)"
      R"("dual":[92.25509372810669,-63.94759015531953,98407511773010]}}})"));
  const DualQuaternion& dq = pose.raw();
  EXPECT_LE(std::abs(dq.real.coeffs().dot(dq.dual.coeffs())), 1e-15 * dq.dual.norm());
  EXPECT_NEAR(dq.real.norm(), 1.0, 1e-15);
}

// pose_json: a position of 1e300 m was accepted, but its screw (|rho| overflows) has a null
// displacement that the screw decoder then refuses: convert printed a form it cannot read back.
TEST(PoseCodecFuzzRegressions, PositionBeyondTheLimitIsRefusedInEveryForm) {
  EXPECT_EQ(refusal(R"({"position_quaternion":{"position":[1e300,1e300,0],"orientation":[1,0,0,0]}})"),
            "position_quaternion: position 1e+300 m is beyond the largest accepted, 1e+100 m");
  EXPECT_NE(refusal(R"({"matrix":[1,0,0,2e100, 0,1,0,0, 0,0,1,0, 0,0,0,1]})").find("beyond the largest accepted"),
            std::string::npos);
  // Within the input tolerance beyond it: moved onto the limit.
  const Pose near = pose_from_json(
      Json::parse(R"({"position_quaternion":{"position":[-1.0000005e100,0,0],"orientation":[1,0,0,0]}})"));
  EXPECT_EQ(near.position().x(), -kMaxPosition);
}

// At the limit, with a tiny rotation beside it, every form is finite and decodes back to the same
// pose (a coordinate that rounds a hair beyond the limit in another form is moved back onto it).
TEST(PoseCodecFuzzRegressions, EveryFormOfAPoseAtTheLimitReadsBack) {
  const double tiny = 1e-160;  // sin(alpha/2): the screw's pitch is then |rho| / alpha ~ 1e260
  for (const Eigen::Quaterniond& q :
       {Eigen::Quaterniond(1.0, tiny, 0.0, 0.0), Eigen::Quaterniond(0.6, 0.0, 0.8, 0.0)}) {
    const Pose pose = Pose::from_rotation_position(q.normalized(), Eigen::Vector3d(kMaxPosition, -kMaxPosition, 0.5));
    for (Form form : kAllForms) {
      const Json value = pose_to_json(pose, form, cayley_order(2));
      if (form == Form::Rodrigues && value.at("singular").get<bool>()) continue;
      const Json text = Json::parse(value.dump());
      Pose again;
      ASSERT_NO_THROW(again = pose_from_json(form, text, form_name(form))) << value.dump();
      EXPECT_LE((again.position() - pose.position()).norm(), 1e-12 * kMaxPosition) << value.dump();
    }
  }
}

// twist_json: a body with a NUL inside was accepted; DDS and LCM carry the body as a C string, so
// `send` published it as "arm" while `integrate` kept "arm\0left": two bodies for one name.
TEST(TwistCodecFuzzRegressions, BodyWithANulIsRefused) {
  try {
    twist_sample_from_json(Json::parse(
        R"({"body":"arm\u0000left","stamp_ns":1,"seq":1,"frame":"space","twist":{"primal":[0,0,1],"dual":[1,0,0]}})"));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "body: contains a NUL character (\\u0000)");
  }
}

}  // namespace
}  // namespace dualpose::json
