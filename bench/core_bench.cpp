// dualpose_core_bench: ns per call of the kinematics core, beside the naive
// baselines a user would write with plain Eigen 4x4 homogeneous matrices, measured in the same run.
//
// Every benchmark reads its inputs from a pre-generated ring buffer of random values (kRing
// entries, fixed seed), so the compiler cannot hoist the work out of the loop, and passes each
// result through benchmark::DoNotOptimize. Consecutive calls are independent, so the figures are
// throughput (ns per call with the CPU free to overlap calls), the same for core and baseline.
//
// Names: "core/<operation>[/n:<order>]" and "baseline/<operation>"; tools/bench_table.py pairs
// them. At start-up the binary checks that each baseline computes the same thing as the core
// operation it is compared with (exits non-zero otherwise).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "dualpose/cayley.hpp"
#include "dualpose/cayley_order.hpp"
#include "dualpose/exponential.hpp"
#include "dualpose/pose.hpp"
#include "dualpose/screw.hpp"
#include "dualpose/tangent.hpp"

namespace {

using namespace dualpose;

constexpr std::size_t kRing = 1024;  // power of two; 1024 poses ~ 64 KiB, warm in L2
constexpr std::size_t kMask = kRing - 1;

struct Inputs {
  std::vector<Pose> poses, others;
  std::vector<DualVector> rodrigues_like;  // arbitrary dual vectors (cay_n, S, T inputs)
  std::vector<DualVector> twists;          // log of poses (alpha in [0, pi)): exp inputs
  std::vector<DualQuaternion> dqs;
  std::vector<DualTensor> tensors;
  std::vector<Eigen::Matrix4d, Eigen::aligned_allocator<Eigen::Matrix4d>> matrices, other_matrices, twist_hats;
  std::vector<Eigen::Quaterniond, Eigen::aligned_allocator<Eigen::Quaterniond>> rotations;
  std::vector<Eigen::Vector3d, Eigen::aligned_allocator<Eigen::Vector3d>> positions;
  std::vector<Eigen::Matrix3d, Eigen::aligned_allocator<Eigen::Matrix3d>> rotation_matrices;
  std::vector<Screw> screws;
};

Pose random_pose(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> pos(-10.0, 10.0);
  Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  q.normalize();
  return Pose::from_rotation_position(q, Eigen::Vector3d(pos(rng), pos(rng), pos(rng)));
}

Eigen::Matrix4d twist_hat(const DualVector& w) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = skew(w.primal);
  m.topRightCorner<3, 1>() = w.dual;
  return m;
}

const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs r;
    std::mt19937_64 rng(20240602);
    std::uniform_real_distribution<double> prim(-1.5, 1.5), dual(-5.0, 5.0);
    for (std::size_t i = 0; i < kRing; ++i) {
      const Pose p = random_pose(rng);
      const Pose o = random_pose(rng);
      r.poses.push_back(p);
      r.others.push_back(o);
      r.rodrigues_like.push_back(
          {Eigen::Vector3d(prim(rng), prim(rng), prim(rng)), Eigen::Vector3d(dual(rng), dual(rng), dual(rng))});
      r.twists.push_back(log(p));
      r.dqs.push_back(p.dual_quaternion());
      r.tensors.push_back(p.dual_tensor());
      r.matrices.push_back(p.matrix());
      r.other_matrices.push_back(o.matrix());
      r.twist_hats.push_back(twist_hat(r.twists.back()));
      r.rotations.push_back(p.rotation());
      r.positions.push_back(p.position());
      r.rotation_matrices.push_back(p.rotation_matrix());
      r.screws.push_back(screw(p));
    }
    return r;
  }();
  return in;
}

// ---- the loop shape shared by every benchmark ------------------------------------------------
template <class F>
void run(benchmark::State& state, F&& f) {
  std::size_t i = 0;
  for (auto _ : state) {
    auto result = f(i & kMask);
    benchmark::DoNotOptimize(result);
    ++i;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// ---- loop overhead (ring-buffer read only) ------------------------------------------------------
void BM_overhead(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) { return in.poses[i].raw().real.w(); });
}
BENCHMARK(BM_overhead)->Name("overhead/ring_read");

// ---- Cayley transform and its inverse -----------------------------------------------------------
void BM_cayley(benchmark::State& st) {
  const auto& in = inputs();
  const CayleyOrder order(static_cast<int>(st.range(0)));
  run(st, [&](std::size_t i) { return cayley(in.rodrigues_like[i], order); });
}
BENCHMARK(BM_cayley)->Name("core/cayley")->ArgName("n")->DenseRange(1, 8);

void BM_cayley_tensor(benchmark::State& st) {
  const auto& in = inputs();
  const CayleyOrder order(static_cast<int>(st.range(0)));
  run(st, [&](std::size_t i) { return cayley_tensor(in.rodrigues_like[i], order); });
}
BENCHMARK(BM_cayley_tensor)->Name("core/cayley_tensor")->ArgName("n")->DenseRange(1, 8);

void BM_rodrigues_k0(benchmark::State& st) {
  const auto& in = inputs();
  const CayleyOrder order(static_cast<int>(st.range(0)));
  run(st, [&](std::size_t i) { return rodrigues(in.poses[i], order, 0); });
}
BENCHMARK(BM_rodrigues_k0)->Name("core/rodrigues_k0")->ArgName("n")->DenseRange(1, 8);

void BM_rodrigues_k1(benchmark::State& st) {  // branch 1 exists for n >= 2
  const auto& in = inputs();
  const CayleyOrder order(static_cast<int>(st.range(0)));
  run(st, [&](std::size_t i) { return rodrigues(in.poses[i], order, 1); });
}
BENCHMARK(BM_rodrigues_k1)->Name("core/rodrigues_k1")->ArgName("n")->DenseRange(2, 8);

// ---- tangent operators S and T ------------------------------------------------------------------
void BM_tangent_s(benchmark::State& st) {
  const auto& in = inputs();
  const CayleyOrder order(static_cast<int>(st.range(0)));
  run(st, [&](std::size_t i) { return tangent_s(in.rodrigues_like[i], order); });
}
BENCHMARK(BM_tangent_s)->Name("core/tangent_s")->ArgName("n")->DenseRange(1, 8);

void BM_tangent_t(benchmark::State& st) {
  const auto& in = inputs();
  const CayleyOrder order(static_cast<int>(st.range(0)));
  run(st, [&](std::size_t i) { return tangent_t(in.rodrigues_like[i], order); });
}
BENCHMARK(BM_tangent_t)->Name("core/tangent_t")->ArgName("n")->DenseRange(1, 8);

// ---- conversions from a Pose --------------------------------------------------------------------
#define DUALPOSE_POSE_BENCH(NAME, EXPR)  \
  void BM_##NAME(benchmark::State& st) { \
    const auto& in = inputs();           \
    run(st, [&](std::size_t i) {         \
      const Pose& p = in.poses[i];       \
      return EXPR;                       \
    });                                  \
  }                                      \
  BENCHMARK(BM_##NAME)->Name("core/" #NAME);

DUALPOSE_POSE_BENCH(to_dual_quaternion, p.dual_quaternion())
DUALPOSE_POSE_BENCH(to_dual_tensor, p.dual_tensor())
DUALPOSE_POSE_BENCH(to_matrix, p.matrix())
DUALPOSE_POSE_BENCH(to_position, p.position())
DUALPOSE_POSE_BENCH(to_rotation, p.rotation())
DUALPOSE_POSE_BENCH(to_rotation_matrix, p.rotation_matrix())
DUALPOSE_POSE_BENCH(to_screw, screw(p))
DUALPOSE_POSE_BENCH(log, log(p))
DUALPOSE_POSE_BENCH(inverse, p.inverse())
#undef DUALPOSE_POSE_BENCH

// ---- conversions to a Pose ----------------------------------------------------------------------
void BM_from_dual_quaternion(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) { return Pose::from_dual_quaternion(in.dqs[i]); });
}
BENCHMARK(BM_from_dual_quaternion)->Name("core/from_dual_quaternion");

void BM_from_dual_tensor(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) { return Pose::from_dual_tensor(in.tensors[i]); });
}
BENCHMARK(BM_from_dual_tensor)->Name("core/from_dual_tensor");

void BM_from_matrix(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) { return Pose::from_matrix(in.matrices[i]); });
}
BENCHMARK(BM_from_matrix)->Name("core/from_matrix");

void BM_from_rotation_position(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) { return Pose::from_rotation_position(in.rotations[i], in.positions[i]); });
}
BENCHMARK(BM_from_rotation_position)->Name("core/from_rotation_position");

void BM_from_rotation_matrix_position(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) { return Pose::from_rotation_matrix_position(in.rotation_matrices[i], in.positions[i]); });
}
BENCHMARK(BM_from_rotation_matrix_position)->Name("core/from_rotation_matrix_position");

void BM_pose_from_screw(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) { return pose_from_screw(in.screws[i]); });
}
BENCHMARK(BM_pose_from_screw)->Name("core/pose_from_screw");

void BM_exp(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) { return dualpose::exp(in.twists[i]); });
}
BENCHMARK(BM_exp)->Name("core/exp");

// ---- composition --------------------------------------------------------------------------------
void BM_compose(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) { return in.poses[i] * in.others[i]; });
}
BENCHMARK(BM_compose)->Name("core/compose");

// ---- baselines: plain Eigen 4x4 homogeneous matrices --------------------------------------------
void BM_eigen_product(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) -> Eigen::Matrix4d { return in.matrices[i] * in.other_matrices[i]; });
}
BENCHMARK(BM_eigen_product)->Name("baseline/matrix4d_product");

void BM_eigen_inverse(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) -> Eigen::Matrix4d { return in.matrices[i].inverse(); });
}
BENCHMARK(BM_eigen_inverse)->Name("baseline/matrix4d_inverse");

void BM_eigen_exp(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) -> Eigen::Matrix4d { return in.twist_hats[i].exp(); });
}
BENCHMARK(BM_eigen_exp)->Name("baseline/matrix4d_exp");

void BM_eigen_log(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) -> Eigen::Matrix4d { return in.matrices[i].log(); });
}
BENCHMARK(BM_eigen_log)->Name("baseline/matrix4d_log");

struct QuaternionPosition {
  Eigen::Quaterniond q;
  Eigen::Vector3d p;
};
void BM_eigen_to_quaternion_position(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) {
    const Eigen::Matrix4d& m = in.matrices[i];
    return QuaternionPosition{Eigen::Quaterniond(Eigen::Matrix3d(m.topLeftCorner<3, 3>())),
                              Eigen::Vector3d(m.topRightCorner<3, 1>())};
  });
}
BENCHMARK(BM_eigen_to_quaternion_position)->Name("baseline/matrix4d_to_quaternion_position");

void BM_eigen_from_quaternion_position(benchmark::State& st) {
  const auto& in = inputs();
  run(st, [&](std::size_t i) -> Eigen::Matrix4d {
    return (Eigen::Translation3d(in.positions[i]) * in.rotations[i]).matrix();
  });
}
BENCHMARK(BM_eigen_from_quaternion_position)->Name("baseline/quaternion_position_to_matrix4d");

// ---- start-up check: each baseline computes what its core operation computes --------------------
bool close(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, double tol) {
  return (a - b).cwiseAbs().maxCoeff() <= tol * (1.0 + b.cwiseAbs().maxCoeff());
}

int check_baselines() {
  const auto& in = inputs();
  int bad = 0;
  for (std::size_t i = 0; i < kRing; ++i) {
    const Pose& p = in.poses[i];
    const Pose& o = in.others[i];
    bad += !close((p * o).matrix(), in.matrices[i] * in.other_matrices[i], 1e-12);
    bad += !close(p.inverse().matrix(), in.matrices[i].inverse(), 1e-10);
    bad += !close(dualpose::exp(in.twists[i]).matrix(), Eigen::Matrix4d(in.twist_hats[i].exp()), 1e-9);
    bad += !close(twist_hat(log(p)), Eigen::Matrix4d(in.matrices[i].log()), 1e-8);
    bad += !close(Pose::from_matrix(in.matrices[i]).matrix(), in.matrices[i], 1e-12);
    bad += !close(p.matrix(), (Eigen::Translation3d(in.positions[i]) * in.rotations[i]).matrix(), 1e-12);
  }
  if (bad) std::fprintf(stderr, "core_bench: %d baseline/core mismatches\n", bad);
  return bad;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (check_baselines() != 0) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
