/// Every line of every file in tests/data/vectors as fixed expectations (1e-9 relative, 1e-12
/// absolute near zero, tests/data/vectors/README.md): poses.jsonl in every parameterization from
/// every input form (the Rodrigues branches of orders 1..6 included), tangent.jsonl's S and T, the
/// exact final poses of screw_motion.jsonl, and the two worked examples of seed_examples.jsonl.
/// That every file there is read by some test is checked by tests/repo/check_vectors_used.sh.

#include <gtest/gtest.h>

#include <string>

#include "test_support.hpp"

namespace dualpose::test {
namespace {

constexpr Tol kTol = kVectorTol;

Screw json_screw(const nlohmann::json& j) {
  Screw s;
  s.angle = j.at("angle").get<double>();
  s.displacement = j.at("displacement").get<double>();
  if (!j.at("axis").is_null()) s.axis = json_dual_vector(j.at("axis"));
  if (!j.at("point").is_null()) s.point = json_vec3(j.at("point"));
  if (!j.at("pitch").is_null()) s.pitch = j.at("pitch").get<double>();
  return s;
}

/// Every parameterization of `pose` against the line's expectations.
void expect_all_parameterizations(const Pose& pose, const nlohmann::json& line) {
  // dual_quaternion (w >= 0)
  EXPECT_TRUE(near(pose.dual_quaternion(), json_dual_quaternion(line.at("dual_quaternion")), kTol))
      << "dual_quaternion";
  // dual_tensor
  EXPECT_TRUE(near(pose.dual_tensor(), json_dual_tensor(line.at("dual_tensor")), kTol)) << "dual_tensor";
  // matrix
  EXPECT_TRUE(near(pose.matrix(), json_mat4(line.at("matrix")), kTol)) << "matrix";
  // position_quaternion
  const auto& pq = line.at("position_quaternion");
  EXPECT_TRUE(near(pose.position(), json_vec3(pq.at("position")), kTol)) << "position";
  EXPECT_TRUE(near(wxyz(pose.rotation()), wxyz(json_quat(pq.at("orientation"))), kTol)) << "orientation";
  // screw
  const Screw expected = json_screw(line.at("screw"));
  const Screw s = screw(pose);
  EXPECT_TRUE(near(s.angle, expected.angle, kTol)) << "screw angle";
  EXPECT_TRUE(near(s.displacement, expected.displacement, kTol)) << "screw displacement";
  ASSERT_EQ(s.axis.has_value(), expected.axis.has_value());
  ASSERT_EQ(s.point.has_value(), expected.point.has_value());
  ASSERT_EQ(s.pitch.has_value(), expected.pitch.has_value());
  if (s.axis) {
    EXPECT_TRUE(near(*s.axis, *expected.axis, kTol)) << "screw axis";
  }
  if (s.point) {
    EXPECT_TRUE(near(*s.point, *expected.point, kTol)) << "screw point";
  }
  if (s.pitch) {
    EXPECT_TRUE(near(*s.pitch, *expected.pitch, kTol)) << "screw pitch";
  }
  // exponential
  EXPECT_TRUE(near(log(pose), json_dual_vector(line.at("exponential")), kTol)) << "exponential";
  // rodrigues_branches, orders "1".."6", every branch
  const auto& branches = line.at("rodrigues_branches");
  ASSERT_EQ(branches.size(), 6u);
  for (int n = 1; n <= 6; ++n) {
    const auto& list = branches.at(std::to_string(n));
    ASSERT_EQ(list.size(), static_cast<std::size_t>(n));
    const CayleyOrder order(n);
    for (int k = 0; k < n; ++k) {
      const auto& b = list.at(k);
      ASSERT_EQ(b.at("order").get<int>(), n);
      ASSERT_EQ(b.at("branch").get<int>(), k);
      const RodriguesVector r = rodrigues(pose, order, k);
      EXPECT_EQ(r.singular(), b.at("singular").get<bool>()) << "n=" << n << " k=" << k;
      EXPECT_EQ(b.at("vector").is_null(), b.at("singular").get<bool>());
      if (!r.singular() && !b.at("vector").is_null()) {
        EXPECT_TRUE(near(*r.vector, json_dual_vector(b.at("vector")), kTol)) << "rodrigues n=" << n << " k=" << k;
      }
    }
  }
}

TEST(Vectors, PosesFromEveryParameterization) {
  const auto lines = read_jsonl(vectors_path("poses.jsonl"));
  ASSERT_FALSE(lines.empty());
  int inputs = 0;
  for (const auto& [number, line] : lines) {
    SCOPED_TRACE("poses.jsonl:" + std::to_string(number));
    const auto& pq = line.at("position_quaternion");
    const std::vector<std::pair<std::string, Pose>> from{
        {"position_quaternion",
         Pose::from_rotation_position(json_quat(pq.at("orientation")), json_vec3(pq.at("position")))},
        {"dual_quaternion", Pose::from_dual_quaternion(json_dual_quaternion(line.at("dual_quaternion")))},
        {"dual_tensor", Pose::from_dual_tensor(json_dual_tensor(line.at("dual_tensor")))},
        {"matrix", Pose::from_matrix(json_mat4(line.at("matrix")))},
        {"screw", pose_from_screw(json_screw(line.at("screw")))},
        {"exponential", exp(json_dual_vector(line.at("exponential")))},
    };
    for (const auto& [name, pose] : from) {
      SCOPED_TRACE("input " + name);
      expect_all_parameterizations(pose, line);
      ++inputs;
    }
    // Each Rodrigues branch as the input: cay_n(v_k) is the pose.
    for (int n = 1; n <= 6; ++n) {
      const CayleyOrder order(n);
      for (const auto& b : line.at("rodrigues_branches").at(std::to_string(n))) {
        if (b.at("vector").is_null()) continue;
        SCOPED_TRACE("input rodrigues n=" + std::to_string(n) + " k=" + std::to_string(b.at("branch").get<int>()));
        expect_all_parameterizations(cayley(json_dual_vector(b.at("vector")), order), line);
        ++inputs;
      }
    }
  }
  EXPECT_EQ(inputs, static_cast<int>(lines.size()) * (6 + 21));
}

TEST(Vectors, TangentSAndT) {
  const auto lines = read_jsonl(vectors_path("tangent.jsonl"));
  ASSERT_FALSE(lines.empty());
  for (const auto& [number, line] : lines) {
    SCOPED_TRACE("tangent.jsonl:" + std::to_string(number));
    const CayleyOrder order(line.at("order").get<int>());
    const DualVector v = json_dual_vector(line.at("vector"));
    const auto S = tangent_s(v, order);
    ASSERT_EQ(S.has_value(), !line.at("S").is_null());
    if (S) {
      EXPECT_TRUE(near(*S, json_dual_tensor(line.at("S")), kTol)) << "S";
    }
    EXPECT_TRUE(near(tangent_t(v, order), json_dual_tensor(line.at("T")), kTol)) << "T";
  }
}

TEST(Vectors, ScrewMotionFinalPoses) {
  const auto lines = read_jsonl(vectors_path("screw_motion.jsonl"));
  ASSERT_FALSE(lines.empty());
  int space = 0, body = 0, order_matters = 0;
  for (const auto& [number, line] : lines) {
    SCOPED_TRACE("screw_motion.jsonl:" + std::to_string(number));
    const Pose initial = Pose::from_matrix(json_mat4(line.at("initial").at("matrix")));
    const Eigen::Matrix4d final_expected = json_mat4(line.at("final").at("matrix"));
    const double duration = line.at("duration").get<double>();
    const Pose step = exp(duration * json_dual_vector(line.at("twist")));
    const std::string frame = line.at("frame").get<std::string>();
    ASSERT_TRUE(frame == "space" || frame == "body") << frame;
    // space: Rh(t) = exp(t w_hat) Rh0;  body: Rh(t) = Rh0 exp(t wB_hat)
    const Pose got = frame == "space" ? step * initial : initial * step;
    const Pose wrong = frame == "space" ? initial * step : step * initial;
    EXPECT_TRUE(near(got.matrix(), final_expected, kTol)) << frame;
    if (!near(wrong.matrix(), final_expected, {1e-3, 1e-3})) ++order_matters;
    (frame == "space" ? space : body)++;
  }
  EXPECT_GT(space, 0);
  EXPECT_GT(body, 0);
  // The expectations distinguish the composition order (the test could fail).
  EXPECT_EQ(order_matters, static_cast<int>(lines.size()));
}

TEST(Vectors, SeedExamples) {
  const auto lines = read_jsonl(vectors_path("seed_examples.jsonl"));
  int checked = 0;
  for (const auto& [number, line] : lines) {
    SCOPED_TRACE("seed_examples.jsonl:" + std::to_string(number));
    const auto& e = line.at("expect");
    if (line.contains("dual_tensor")) {
      const Pose pose = Pose::from_dual_tensor(json_dual_tensor(line.at("dual_tensor")));
      const Screw s = screw(pose);
      ASSERT_TRUE(s.axis && s.point);
      EXPECT_TRUE(near(s.angle, e.at("rotation_angle").get<double>(), kTol));
      EXPECT_TRUE(near(s.displacement, e.at("displacement").get<double>(), kTol));
      EXPECT_TRUE(near(*s.axis, json_dual_vector(e.at("axis")), kTol));
      EXPECT_TRUE(near(*s.point, json_vec3(e.at("point")), kTol));
      EXPECT_TRUE(near(pose.position(), json_vec3(e.at("position")), kTol));
      EXPECT_TRUE(near(pose.dual_quaternion(), json_dual_quaternion(e.at("dual_quaternion")), kTol));
      ++checked;
    } else if (line.contains("points")) {
      const auto& pts = line.at("points");
      const auto& vel = line.at("velocities");
      Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(pts.size())), v(3, static_cast<Eigen::Index>(vel.size()));
      for (std::size_t i = 0; i < pts.size(); ++i) p.col(static_cast<Eigen::Index>(i)) = json_vec3(pts.at(i));
      for (std::size_t i = 0; i < vel.size(); ++i) v.col(static_cast<Eigen::Index>(i)) = json_vec3(vel.at(i));
      const auto twist = twist_from_point_velocities(p, v);
      ASSERT_TRUE(twist.has_value());
      EXPECT_TRUE(near(*twist, json_dual_vector(e.at("twist")), kTol));
      const auto isa = instant_screw_axis(*twist);
      ASSERT_TRUE(isa.has_value());
      EXPECT_TRUE(near(isa->point, json_vec3(e.at("isa_point")), kTol));
      ++checked;
    } else {
      ADD_FAILURE() << "unknown seed example: " << line.dump();
    }
  }
  EXPECT_EQ(checked, static_cast<int>(lines.size()));
  EXPECT_EQ(checked, 2);
}

}  // namespace
}  // namespace dualpose::test
