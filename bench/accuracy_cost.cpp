// dualpose_accuracy_cost: accuracy versus cost of the integrator (issue 3, item 6).
//
// For every method x hold x order n = 1..6 x sample rate, integrates two body-frame motions
// with closed-form truth (client/motions) over 1 s from their exact initial pose:
//   coning     half-angle 0.1 rad at 10 Hz, moving 1 m/s along body x;
//   two_screw  exp(t a) exp(t b), body twist Ad_{exp(-t b)} a + b.
// Samples are taken exactly from the closed-form twist at the given rate; max_step_s is set
// above the sample period, so each sample is integrated in exactly one step (the sample rate is
// the step rate). Prints CSV on stdout, one row per run:
//   motion,method,hold,order,rate_hz,samples,attitude_error_rad,position_error_m,ns_per_sample,
//   method_error
// The errors against the exact motion are mostly the hold's (the held twist is not the motion's);
// method_error sets the method's own apart: the larger of the attitude (rad) and position (m)
// differences from the same samples, hold and order integrated by cayley-rk4 in 64 substeps per
// sample (its error 64^4 = 1.7e7 times smaller than in one).
// ns_per_sample is the median over repeated runs of the wall time (std::chrono::steady_clock)
// of the whole stream of pushes divided by the number of samples; the samples are generated
// before the clock starts. Plot: python3 tools/plot_accuracy.py.
//
// Usage: dualpose_accuracy_cost [--rates 100,1000,10000] [--min-samples N]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dualpose/dualpose.hpp"
#include "motions/reference_motions.hpp"
#include "sweep.hpp"

namespace {

using namespace dualpose;

/// Attitude error (rad, the angle of R_a R_b^T) and position error (m) between two poses.
struct PoseError {
  double attitude = 0.0;
  double position = 0.0;
};
PoseError pose_error(const Pose& estimate, const Pose& exact) noexcept {
  const Eigen::Quaterniond d = estimate.rotation() * exact.rotation().conjugate();
  return {2.0 * std::atan2(d.vec().norm(), std::abs(d.w())), (estimate.position() - exact.position()).norm()};
}

struct Run {
  Pose final_pose;
  double ns_per_sample = 0.0;
};

/// The samples of `motion` over [0, 1] s at `rate_hz` (rate_hz + 1 samples, stamps exact in ns).
template <class Motion>
std::vector<TwistSample> sample(const Motion& motion, std::int64_t rate_hz) {
  const std::int64_t period_ns = 1'000'000'000 / rate_hz;
  std::vector<TwistSample> samples;
  for (std::int64_t k = 0; k <= rate_hz; ++k) {
    const std::int64_t stamp = k * period_ns;
    samples.push_back(TwistSample{stamp, static_cast<std::uint64_t>(k + 1), Frame::Body,
                                  motion.body_twist(static_cast<double>(stamp) * 1e-9)});
  }
  return samples;
}

/// Integrates `samples` `repeats` times from fresh integrators; the median time per sample.
Run integrate(const IntegratorConfig& config, const std::vector<TwistSample>& samples, int repeats) {
  std::vector<double> ns;
  Run run;
  for (int r = 0; r < repeats; ++r) {
    BodyIntegrator body(config);
    const auto start = std::chrono::steady_clock::now();
    for (const TwistSample& s : samples) {
      if (!accepted(body.push(s))) {
        std::fprintf(stderr, "accuracy_cost: sample %llu rejected\n", static_cast<unsigned long long>(s.seq));
        std::exit(1);
      }
    }
    const auto stop = std::chrono::steady_clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(stop - start).count() / static_cast<double>(samples.size()));
    run.final_pose = body.pose();
  }
  std::nth_element(ns.begin(), ns.begin() + ns.size() / 2, ns.end());
  run.ns_per_sample = ns[ns.size() / 2];
  return run;
}

std::vector<std::int64_t> parse_rates(const char* list) {
  std::vector<std::int64_t> rates;
  for (const char* p = list; *p;) {
    char* end = nullptr;
    const long long r = std::strtoll(p, &end, 10);
    if (end == p || r <= 0 || 1'000'000'000 % r != 0) {
      std::fprintf(stderr, "accuracy_cost: bad rate list \"%s\" (positive divisors of 1e9 Hz)\n", list);
      std::exit(2);
    }
    rates.push_back(r);
    p = *end == ',' ? end + 1 : end;
  }
  return rates;
}

template <class Motion>
void study(const char* name, const Motion& motion, const std::vector<std::int64_t>& rates, std::size_t min_samples) {
  const Pose exact = motion.pose(1.0);
  for (std::int64_t rate : rates) {
    const std::vector<TwistSample> samples = sample(motion, rate);
    const int repeats = static_cast<int>(std::max<std::size_t>(5, min_samples / samples.size()));
    bench::for_each_method_hold_order([&](IntegratorConfig config) {
      config.max_step_s = 1.0;  // one step per sample
      config.initial = motion.pose(0.0);
      const Run run = integrate(config, samples, repeats);
      const PoseError e = pose_error(run.final_pose, exact);
      IntegratorConfig fine = config;
      fine.method = Method::CayleyRk4;
      fine.max_step_s = 1.0 / static_cast<double>(64 * rate);
      const PoseError m = pose_error(run.final_pose, integrate(fine, samples, 1).final_pose);
      std::printf("%s,%s,%s,%d,%lld,%zu,%.6e,%.6e,%.2f,%.6e\n", name, to_string(config.method), to_string(config.hold),
                  config.order, static_cast<long long>(rate), samples.size(), e.attitude, e.position, run.ns_per_sample,
                  std::max(m.attitude, m.position));
    });
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::int64_t> rates{100, 1000, 10000};
  std::size_t min_samples = 200'000;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--rates") && i + 1 < argc) {
      rates = parse_rates(argv[++i]);
    } else if (!std::strcmp(argv[i], "--min-samples") && i + 1 < argc) {
      min_samples = static_cast<std::size_t>(std::strtoull(argv[++i], nullptr, 10));
    } else {
      std::fprintf(stderr, "usage: %s [--rates 100,1000,10000] [--min-samples N]\n", argv[0]);
      return 2;
    }
  }
  std::printf(
      "motion,method,hold,order,rate_hz,samples,attitude_error_rad,position_error_m,ns_per_sample,method_error\n");
  study("coning", motions::ConingMotion{}, rates, min_samples);
  study("two_screw", motions::TwoScrewMotion{}, rates, min_samples);
  return 0;
}
