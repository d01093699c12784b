// The pose codec (client/json/pose_json.hpp): every form against the reference vectors, round
// trips of random and edge-case poses through JSON text, and rejection of invalid input.
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dualpose/exponential.hpp"
#include "json/pose_json.hpp"
#include "json/primitives.hpp"
#include "json_compare.hpp"

namespace dualpose::json {
namespace {

using test::json_mismatch;

/// The forms whose JSON value does not depend on an order.
const std::vector<Form> kPlainForms{Form::DualQuaternion,     Form::DualTensor, Form::Matrix,
                                    Form::PositionQuaternion, Form::Screw,      Form::Exponential};

/// Max deviation of two poses: rotation entries absolute, position relative to max(1, |rho|).
double pose_distance(const Pose& a, const Pose& b) {
  const Eigen::Matrix4d ma = a.matrix(), mb = b.matrix();
  const double rot = (ma.topLeftCorner<3, 3>() - mb.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff();
  const double pos =
      (ma.topRightCorner<3, 1>() - mb.topRightCorner<3, 1>()).norm() / std::max(1.0, mb.topRightCorner<3, 1>().norm());
  return std::max(rot, pos);
}

// ---- bits a change must keep ------------------------------------------------------------------

// tests/data/baseline/typical_poses.jsonl: typical poses in every form, and the dual quaternion
// `dualpose convert` gave for each before cay_n took the scaled form beyond |v| = 10 (the fix of
// orthogonality for large Rodrigues vectors). Every input still decodes to those bits but the
// Rodrigues vectors beyond |v| = 10, which move by rounding only.
TEST(PoseCodecBaseline, TypicalPosesDecodeToTheBitsTheyHadBefore) {
  const auto lines = test::read_json_lines(test::baseline_file("typical_poses.jsonl"));
  int same = 0, moved = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const Json& input = lines[i].at("input");
    const Json& expected = lines[i].at("dual_quaternion");
    const Json got = dual_quaternion_to_json(pose_from_json(input).dual_quaternion());
    const bool large =
        input.contains("rodrigues") && rodrigues_from_json(input.at("rodrigues")).vector->primal.squaredNorm() > 100.0;
    if (large) {
      EXPECT_EQ(json_mismatch(got, expected, 1e-14, 1e-15), "") << "line " << i + 1 << ": " << input.dump();
      ++moved;
    } else {
      // The shortest text that reads back as the same double: equal text, equal bits.
      EXPECT_EQ(got.dump(), expected.dump()) << "line " << i + 1 << ": " << input.dump();
      ++same;
    }
  }
  EXPECT_GE(same, 500);
  EXPECT_GE(moved, 10);
}

// ---- reference vectors --------------------------------------------------------------------------

TEST(PoseCodecVectors, EveryFormDecodesToThePoseThatEncodesToEveryOtherForm) {
  const auto lines = test::read_json_lines(test::vectors_file("poses.jsonl"));
  ASSERT_FALSE(lines.empty());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const Json& line = lines[i];
    std::vector<std::pair<std::string, Pose>> inputs;
    for (Form form : kPlainForms)
      inputs.emplace_back(std::string(form_name(form)), pose_from_json(form, line[std::string(form_name(form))], "in"));
    for (const auto& [order, branches] : line["rodrigues_branches"].items())
      for (const Json& branch : branches)
        if (!branch["singular"].get<bool>())
          inputs.emplace_back("rodrigues " + order + "/" + branch["branch"].dump(), pose_from_rodrigues_json(branch));
    for (const auto& [name, pose] : inputs) {
      for (Form form : kPlainForms) {
        const std::string key(form_name(form));
        EXPECT_EQ(json_mismatch(pose_to_json(pose, form, CayleyOrder(2)), line[key]), "")
            << "line " << i << ": " << name << " -> " << key;
      }
      for (const auto& [order, branches] : line["rodrigues_branches"].items())
        EXPECT_EQ(json_mismatch(rodrigues_branches_to_json(pose, CayleyOrder(std::stoi(order))), branches), "")
            << "line " << i << ": " << name << " -> rodrigues order " << order;
    }
  }
}

// ---- round trips --------------------------------------------------------------------------------

std::vector<Pose> sample_poses() {
  std::vector<Pose> poses{Pose::identity()};
  const Eigen::Quaterniond half_turn(0.0, 0.0, 0.6, 0.8);
  for (double rho : {0.0, 1e-9, 1.0, 1e6}) {
    const Eigen::Vector3d position = rho * Eigen::Vector3d(0.3, -0.5, 0.81).normalized();
    poses.push_back(Pose::from_rotation_position(Eigen::Quaterniond::Identity(), position));  // pure translation
    poses.push_back(Pose::from_rotation_position(half_turn, position));
    for (double angle : {1e-12, 1e-8, 1e-4, 1.0, kPi - 1e-6})
      poses.push_back(Pose::from_rotation_position(
          Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d(1.0, 2.0, -2.0).normalized())), position));
  }
  std::mt19937_64 rng(20240601);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> exponent(-3.0, 3.0);
  for (int i = 0; i < 400; ++i) {
    Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    q.normalize();
    const Eigen::Vector3d direction(normal(rng), normal(rng), normal(rng));
    poses.push_back(Pose::from_rotation_position(q, std::pow(10.0, exponent(rng)) * direction));
  }
  return poses;
}

/// encode -> text -> parse -> decode, with the text round trip bit-exact.
Pose through_text(const Json& value, Form form) {
  const Json parsed = Json::parse(value.dump());
  EXPECT_EQ(parsed, value) << "17 significant digits must round-trip exactly: " << value.dump();
  return pose_from_json(Json{{std::string(form_name(form)), parsed}});
}

TEST(PoseCodecRoundTrip, EveryFormOfRandomAndEdgeCasePoses) {
  for (const Pose& pose : sample_poses()) {
    for (Form form : kPlainForms) {
      const Json value = pose_to_json(pose, form, CayleyOrder(2));
      EXPECT_LE(pose_distance(through_text(value, form), pose), 1e-12) << form_name(form) << " " << value.dump();
    }
    for (int n = 1; n <= 8; ++n) {
      const CayleyOrder order(n);
      for (const Json& branch : rodrigues_branches_to_json(pose, order)) {
        if (branch["singular"].get<bool>()) {
          EXPECT_THROW(through_text(branch, Form::Rodrigues), InputError);
          continue;
        }
        // The conditioning of cay_n at v: near a chart singularity |v| is huge, and a branch k >= 1
        // near zero rotation carries the axis moment (~ |rho| / alpha), which cay_n cancels back down
        // to rho. Neither is the codec's doing: scale the bound by both.
        const DualVector v = read_dual_vector(branch["vector"], "v");
        const double condition =
            std::max(1.0, v.primal.norm()) * std::max(1.0, v.dual.norm() / std::max(1.0, pose.position().norm()));
        EXPECT_LE(pose_distance(through_text(branch, Form::Rodrigues), pose), 1e-12 * condition) << branch.dump();
      }
    }
  }
}

TEST(PoseCodecRoundTrip, NearlyValidInputIsProjectedExactlyOntoSE3) {
  const Pose expected = Pose::from_rotation_position(Eigen::Quaterniond(0.5, 0.5, -0.5, -0.5), {2.0, 1.0, -1.0});
  // Orientation off unit norm by 5e-7: accepted, normalized.
  Json pq = pose_to_json(expected, Form::PositionQuaternion, CayleyOrder(2));
  for (auto& x : pq["orientation"]) x = x.get<double>() * (1.0 + 5e-7);
  const Pose a = pose_from_json(Json{{"position_quaternion", pq}});
  EXPECT_NEAR(a.raw().real.norm(), 1.0, 1e-15);
  EXPECT_LE(pose_distance(a, expected), 1e-15);
  // Dual quaternion with a dual part slightly off orthogonal.
  Json dq = pose_to_json(expected, Form::DualQuaternion, CayleyOrder(2));
  dq["dual"][0] = dq["dual"][0].get<double>() + 4e-7;
  const Pose b = pose_from_json(Json{{"dual_quaternion", dq}});
  EXPECT_NEAR(b.raw().real.coeffs().dot(b.raw().dual.coeffs()), 0.0, 1e-15);
  EXPECT_LE(pose_distance(b, expected), 1e-6);
  // A matrix whose rotation is perturbed by 5e-7.
  Json m = pose_to_json(expected, Form::Matrix, CayleyOrder(2));
  m[1] = m[1].get<double>() + 5e-7;
  const Pose c = pose_from_json(Json{{"matrix", m}});
  const Eigen::Matrix3d r = c.rotation_matrix();
  EXPECT_LE((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE(pose_distance(c, expected), 1e-6);
}

TEST(PoseCodecRoundTrip, RodriguesInputMayOmitBranchAndSingular) {
  const Pose pose =
      pose_from_json(Json::parse(R"({"rodrigues":{"order":3,"vector":{"primal":[0.1,0.2,0.3],"dual":[1,2,3]}}})"));
  EXPECT_LE(pose_distance(pose, cayley(DualVector{{0.1, 0.2, 0.3}, {1.0, 2.0, 3.0}}, CayleyOrder(3))), 0.0);
  EXPECT_NO_THROW(pose_from_json(Json::parse(
      R"({"rodrigues":{"order":3.0,"branch":2,"vector":{"primal":[0,0,0],"dual":[0,0,0]},"singular":false}})")));
}

TEST(PoseCodecRoundTrip, ScrewInputMayOmitPointAndPitch) {
  const Pose expected = Pose::from_rotation_position(Eigen::Quaterniond(0.5, 0.5, -0.5, -0.5), {2.0, 1.0, -1.0});
  Json s = screw_to_json(screw(expected));
  s.erase("point");
  s.erase("pitch");
  EXPECT_LE(pose_distance(pose_from_json(Json{{"screw", s}}), expected), 1e-15);
}

TEST(PoseCodecOutput, NullsOfTheContract) {
  const Json identity = pose_to_json(Pose::identity(), Form::Screw, CayleyOrder(2));
  EXPECT_EQ(identity.dump(), R"({"angle":0.0,"displacement":0.0,"axis":null,"point":null,"pitch":null})");
  const Json translation = pose_to_json(Pose::from_rotation_position(Eigen::Quaterniond::Identity(), {0.0, 3.0, 4.0}),
                                        Form::Screw, CayleyOrder(2));
  EXPECT_EQ(translation.dump(),
            R"({"angle":0.0,"displacement":5.0,"axis":{"primal":[0.0,0.6,0.8],"dual":[0.0,0.0,0.0]},)"
            R"("point":[0.0,0.0,0.0],"pitch":null})");
  const Pose half_turn = Pose::from_rotation_position(Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0), {1.0, 0.0, 0.0});
  EXPECT_EQ(pose_to_json(half_turn, Form::Rodrigues, CayleyOrder(1)).dump(),
            R"({"order":1,"branch":0,"vector":null,"singular":true})");
}

TEST(PoseCodecNames, EveryNameMapsToItsForm) {
  for (Form form : kAllForms) EXPECT_EQ(form_from_name(form_name(form)), form);
  EXPECT_FALSE(form_from_name("quaternion"));
  EXPECT_EQ(form_names(), "dual_quaternion, dual_tensor, matrix, position_quaternion, rodrigues, screw, exponential");
}

// ---- rejection ----------------------------------------------------------------------------------

struct BadInput {
  const char* json;
  const char* message;  // a substring the error must contain
};

class PoseCodecRejects : public ::testing::TestWithParam<BadInput> {};

TEST_P(PoseCodecRejects, WithAMessageNamingTheField) {
  const Json input = Json::parse(GetParam().json);
  try {
    pose_from_json(input);
    FAIL() << "accepted " << GetParam().json;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(GetParam().message), std::string::npos)
        << "message: " << e.what() << "\nwanted: " << GetParam().message;
  }
}

#define ID9 "[1,0,0, 0,1,0, 0,0,1]"
#define Z9 "[0,0,0, 0,0,0, 0,0,0]"
#define Z3 "[0,0,0]"

INSTANTIATE_TEST_SUITE_P(
    Structure, PoseCodecRejects,
    ::testing::Values(
        BadInput{R"([1,2])", "expected a pose object, got array"},
        BadInput{R"({})", "expected exactly one parameterization key"},
        BadInput{R"({"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1],"exponential":{"primal":[0,0,0],"dual":[0,0,0]}})",
                 "got 2: matrix, exponential"},
        BadInput{R"({"quaternion":[1,0,0,0]})", "unknown parameterization \"quaternion\""},
        BadInput{R"({"position_quaternion":[1,2]})", "position_quaternion: expected an object, got array"},
        BadInput{R"({"position_quaternion":{"orientation":[1,0,0,0]}})",
                 "position_quaternion: missing field \"position\""},
        BadInput{R"({"position_quaternion":{"position":[0,0,0],"orientation":[1,0,0,0],"velocity":[0,0,0]}})",
                 "position_quaternion: unknown field \"velocity\""},
        BadInput{R"({"position_quaternion":{"position":[0,0],"orientation":[1,0,0,0]}})",
                 "position_quaternion.position: expected an array of 3 numbers, got an array of 2"},
        BadInput{R"({"position_quaternion":{"position":[0,0,0],"orientation":[1,"0",0,0]}})",
                 "position_quaternion.orientation[1]: expected a number, got string"},
        BadInput{R"({"position_quaternion":{"position":[0,0,0],"orientation":null}})",
                 "position_quaternion.orientation: expected an array of 4 numbers, got null"},
        BadInput{R"({"exponential":{"primal":[0,0,0]}})", "exponential: missing field \"dual\""},
        BadInput{R"({"exponential":{"primal":[0,0,0],"dual":[true,0,0]}})", "exponential.dual[0]: expected a number"}));

INSTANTIATE_TEST_SUITE_P(
    NotAPose, PoseCodecRejects,
    ::testing::Values(
        BadInput{R"({"position_quaternion":{"position":[0,0,0],"orientation":[1.00001,0,0,0]}})",
                 "position_quaternion.orientation: quaternion norm 1.00001 is not 1"},
        BadInput{R"({"position_quaternion":{"position":[0,0,0],"orientation":[0,0,0,0]}})",
                 "quaternion norm 0.0 is not 1"},
        BadInput{R"({"dual_quaternion":{"real":[2,0,0,0],"dual":[0,0,0,0]}})",
                 "dual_quaternion.real: quaternion norm 2.0"},
        BadInput{R"({"dual_quaternion":{"real":[1,0,0,0],"dual":[0.1,0,0,0]}})",
                 "dual_quaternion: real and dual parts are not orthogonal: real . dual = 0.1"},
        BadInput{R"({"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0]})",
                 "matrix: expected an array of 16 numbers, got an array of 15"},
        BadInput{R"({"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0.1,1]})",
                 "matrix: not a rigid transform: the last row is not 0 0 0 1"},
        BadInput{R"({"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,2]})", "the last row is not 0 0 0 1"},
        BadInput{R"({"matrix":[2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})", "matrix: not a rotation: max |R^T R - I| = 3.0"},
        BadInput{R"({"matrix":[1,0.001,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})", "matrix: not a rotation"},
        BadInput{R"({"matrix":[-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})",
                 "matrix: not a rotation: det R = -1.0 (a reflection)"},
        BadInput{R"({"dual_tensor":{"primal":[0,1,0, 1,0,0, 0,0,1],"dual":)" Z9 "}}",
                 "dual_tensor.primal: not a rotation: det R"},
        BadInput{R"({"dual_tensor":{"primal":)" ID9 R"(,"dual":)" ID9 "}}",
                 "dual_tensor.dual: not skew(rho) R: max |D R^T + (D R^T)^T| = 2.0"},
        BadInput{R"({"dual_tensor":{"primal":)" ID9 R"(,"dual":[0,0,0]}})",
                 "dual_tensor.dual: expected an array of 9 numbers"},
        BadInput{R"({"rodrigues":{"vector":{"primal":[0,0,0],"dual":[0,0,0]}}})", "rodrigues: missing field \"order\""},
        BadInput{R"({"rodrigues":{"order":0,"vector":{"primal":[0,0,0],"dual":[0,0,0]}}})",
                 "rodrigues.order: expected an integer in 1..16, got 0"},
        BadInput{R"({"rodrigues":{"order":2.5,"vector":{"primal":[0,0,0],"dual":[0,0,0]}}})",
                 "rodrigues.order: expected an integer in 1..16, got 2.5"},
        BadInput{R"({"rodrigues":{"order":"2","vector":{"primal":[0,0,0],"dual":[0,0,0]}}})",
                 "rodrigues.order: expected a number"},
        BadInput{R"({"rodrigues":{"order":2,"branch":2,"vector":{"primal":[0,0,0],"dual":[0,0,0]}}})",
                 "rodrigues.branch: expected an integer in 0..1, got 2"},
        BadInput{R"({"rodrigues":{"order":2,"branch":-1,"vector":{"primal":[0,0,0],"dual":[0,0,0]}}})",
                 "rodrigues.branch"},
        BadInput{R"({"rodrigues":{"order":1,"vector":null,"singular":true}})",
                 "rodrigues: a singular Rodrigues vector"},
        BadInput{R"({"rodrigues":{"order":1,"vector":null}})", "rodrigues: a singular Rodrigues vector"},
        BadInput{R"({"rodrigues":{"order":1,"vector":null,"singular":false}})", "vector is null but singular is false"},
        BadInput{R"({"rodrigues":{"order":1,"vector":{"primal":[0,0,0],"dual":[0,0,0]},"singular":true}})",
                 "singular is true but vector is not null"},
        BadInput{R"({"rodrigues":{"order":1,"vector":{"primal":[0,0,0],"dual":[0,0,0]},"singular":0}})",
                 "rodrigues.singular: expected true or false"},
        BadInput{R"({"screw":{"angle":1,"displacement":0,"axis":{"primal":[1,1,0],"dual":[0,0,0]}}})",
                 "screw.axis.primal: not a unit vector: norm 1.4142135623730951"},
        BadInput{R"({"screw":{"angle":1,"displacement":0,"axis":{"primal":[1,0,0],"dual":[1,0,0]}}})",
                 "screw.axis: not a line: primal . dual = 1.0"},
        BadInput{R"({"screw":{"angle":1,"displacement":0,"axis":{"primal":[1,0,0],"dual":[0,1,0]},"point":[0,0,0]}})",
                 "screw.point: not the axis point closest to the origin"},
        BadInput{R"({"screw":{"angle":1,"displacement":2,"axis":{"primal":[1,0,0],"dual":[0,0,0]},"pitch":1}})",
                 "screw.pitch: 1.0 is not displacement / angle = 2.0"},
        BadInput{R"({"screw":{"angle":1,"displacement":2,"axis":{"primal":[1,0,0],"dual":[0,0,0]},"pitch":null}})",
                 "screw.pitch: null, but the angle is not 0"},
        BadInput{R"({"screw":{"angle":0,"displacement":2,"axis":{"primal":[1,0,0],"dual":[0,0,0]},"pitch":0}})",
                 "screw.pitch: must be null for a pure translation"},
        BadInput{R"({"screw":{"angle":1,"displacement":0,"axis":null}})",
                 "screw.axis: null (the identity) but angle or displacement is not 0"},
        BadInput{R"({"screw":{"angle":0,"displacement":0,"axis":null,"point":[0,0,0]}})",
                 "point and pitch must be null too"},
        BadInput{R"({"screw":{"angle":1,"displacement":0,"axis":{"primal":[1,0,0],"dual":[0,0,0]},"point":null}})",
                 "screw.point: null, but the axis is not"}));

TEST(PoseCodecRejectsNonFinite, NaNAndInfinityAnywhere) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    for (Form form : kPlainForms) {
      Json value = pose_to_json(Pose::identity(), form, CayleyOrder(2));
      Json* number = &value;
      while (!number->is_number()) number = number->is_array() ? &(*number)[0] : &number->front();
      *number = bad;
      EXPECT_THROW(
          {
            try {
              pose_from_json(form, value, form_name(form));
            } catch (const InputError& e) {
              EXPECT_NE(std::string(e.what()).find("not a finite number"), std::string::npos) << e.what();
              throw;
            }
          },
          InputError)
          << value.dump();
    }
  }
}

}  // namespace
}  // namespace dualpose::json
