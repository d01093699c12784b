// Fuzzes BodyIntegrator::push (include/dualpose/integrator.hpp) with an arbitrary configuration
// and up to 64 arbitrary samples, all read from the fuzzer's bytes. Invariants, after every push:
//   - a rejected sample changes nothing: the whole BodyState is bit for bit what it was;
//   - an accepted one leaves a finite pose on SE(3) to 1e-12, at the sample's stamp and seq, and
//     nothing in the state non-finite.
// Configurations IntegratorConfig::validate() refuses are skipped (after checking that it throws
// invalid_argument and nothing else), as are those whose worst case needs more than 10^4 substeps
// per sample (a push's cost is its substep count, which the configuration bounds: see the
// README's fuzzing notes), so that each input runs in well under a millisecond.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

#include "dualpose/integrator.hpp"
#include "fuzz_support.hpp"

using namespace dualpose;
using fuzz::Bytes;

namespace {

constexpr double kOnSe3 = 1e-12;
constexpr int kMaxSamples = 64;
constexpr double kMaxSubsteps = 1e4;

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
bool same(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  for (int i = 0; i < 4; ++i)
    if (!same_bits(a.coeffs()[i], b.coeffs()[i])) return false;
  return true;
}
bool same(const Pose& a, const Pose& b) { return same(a.raw().real, b.raw().real) && same(a.raw().dual, b.raw().dual); }
bool same(const DualVector& a, const DualVector& b) {
  for (int i = 0; i < 3; ++i)
    if (!same_bits(a.primal[i], b.primal[i]) || !same_bits(a.dual[i], b.dual[i])) return false;
  return true;
}
/// Every field of the state, bit for bit.
bool same(const BodyState& a, const BodyState& b) {
  if (!same(a.pose, b.pose) || !same(a.chart_origin, b.chart_origin) || !same(a.rodrigues, b.rodrigues)) return false;
  for (int i = 0; i < BodyState::kHistory; ++i)
    if (!same(a.twist[i], b.twist[i]) || a.stamp_ns[i] != b.stamp_ns[i]) return false;
  return a.seq == b.seq && a.history == b.history && a.frame == b.frame;
}
bool finite(const BodyState& s) {
  for (int i = 0; i < s.history; ++i)
    if (!s.twist[i].allFinite()) return false;
  return s.pose.allFinite() && s.chart_origin.allFinite() && s.rodrigues.allFinite();
}

DualVector dual_vector(Bytes& in, double bound) {
  DualVector v;
  for (int i = 0; i < 3; ++i) v.primal[i] = in.number(bound);
  for (int i = 0; i < 3; ++i) v.dual[i] = in.number(bound);
  return v;
}

/// A unit rotation and any position; nullopt when the four numbers have no usable norm.
std::optional<Pose> initial_pose(Bytes& in) {
  Eigen::Quaterniond q(in.number(1.0), in.number(1.0), in.number(1.0), in.number(1.0));
  const double norm = q.norm();
  if (!(norm > 1e-3) || !std::isfinite(norm)) return std::nullopt;
  q.coeffs() /= norm;
  const Eigen::Vector3d rho(in.number(100.0), in.number(100.0), in.number(100.0));
  if (!rho.allFinite()) return std::nullopt;
  return Pose::from_rotation_position(q, rho);
}

IntegratorConfig config_of(Bytes& in) {
  IntegratorConfig c;
  c.method = static_cast<Method>(in.byte() % kEnumCount<Method>);
  c.hold = static_cast<Hold>(in.byte() % 4);
  c.order = static_cast<int>(in.in_range(0, CayleyOrder::kMaxOrder + 1));  // 0 and 17: refused
  c.gap_policy = in.flag() ? GapPolicy::Hold : GapPolicy::Reset;
  c.max_step_s = in.flag() ? in.any_double() : 1e-4 * (1 + in.byte());
  c.max_step_angle = in.flag() ? in.any_double() : 0.01 * (1 + in.byte());
  c.max_gap_ns = in.flag() ? in.take<std::int64_t>() : 1'000'000 * static_cast<std::int64_t>(1 + in.byte());
  c.max_angular_rate = in.flag() ? in.any_double() : 10.0 * (1 + in.byte());
  c.max_linear_rate = in.flag() ? in.any_double() : 10.0 * (1 + in.byte());
  if (in.flag())
    if (const std::optional<Pose> p = initial_pose(in)) c.initial = *p;
  return c;
}

/// The most substeps one push may take under `c` (an interval is at most max_gap_ns long).
double worst_substeps(const IntegratorConfig& c) {
  const double gap = static_cast<double>(c.max_gap_ns) * 1e-9;
  return std::max(gap / c.max_step_s, gap * c.max_angular_rate / c.max_step_angle);
}

TwistSample next_sample(Bytes& in, const TwistSample& last, Frame frame) {
  TwistSample s;
  const std::uint8_t kind = in.byte();
  // Stamps: mostly a step forwards (1 us .. 65 ms), sometimes a small step either way, or anything.
  if (kind % 4 == 0)
    s.stamp_ns = in.take<std::int64_t>();
  else if (kind % 4 == 1)
    s.stamp_ns = static_cast<std::int64_t>(static_cast<std::uint64_t>(last.stamp_ns) + in.in_range(-3, 3));
  else
    s.stamp_ns =
        static_cast<std::int64_t>(static_cast<std::uint64_t>(last.stamp_ns) + 1000u * (1u + in.take<std::uint16_t>()));
  s.seq = (kind & 0x10) ? in.take<std::uint64_t>() : last.seq + 1;
  s.frame = (kind & 0x20) ? (in.flag() ? Frame::Body : Frame::Space) : frame;
  s.twist = dual_vector(in, (kind & 0x40) ? 1e4 : 10.0);
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const IntegratorConfig config = config_of(in);
  try {
    config.validate();
  } catch (const std::invalid_argument&) {
    return 0;  // refused with a message naming the field; BodyIntegrator's constructor throws it too
  }
  if (!(worst_substeps(config) <= kMaxSubsteps)) return 0;
  BodyIntegrator body(config);
  FUZZ_CHECK(fuzz::off_se3(body.pose()) <= kOnSe3, "initial pose %s", fuzz::describe(body.pose()).c_str());

  const Frame frame = in.flag() ? Frame::Body : Frame::Space;
  TwistSample last;
  last.stamp_ns = in.take<std::int64_t>() >> 8;
  for (int i = 0; i < kMaxSamples && !in.empty(); ++i) {
    const TwistSample sample = next_sample(in, last, frame);
    const BodyState before = body.state();
    const SampleStatus status = body.push(sample);
    const BodyState& after = body.state();
    if (!accepted(status)) {
      FUZZ_CHECK(same(before, after), "sample %d refused (%s) but the state changed", i, to_string(status));
      continue;
    }
    last = sample;
    FUZZ_CHECK(body.pose().allFinite(), "sample %d (%s): non-finite pose %s", i, to_string(status),
               fuzz::describe(body.pose()).c_str());
    FUZZ_CHECK(fuzz::off_se3(body.pose()) <= kOnSe3, "sample %d (%s): pose %s is %.3g off SE(3)", i, to_string(status),
               fuzz::describe(body.pose()).c_str(), fuzz::off_se3(body.pose()));
    FUZZ_CHECK(finite(after), "sample %d (%s): a non-finite value in the state", i, to_string(status));
    FUZZ_CHECK(body.stamp_ns() == sample.stamp_ns && body.seq() == sample.seq && body.started(),
               "sample %d (%s): stamp or seq not the sample's", i, to_string(status));
  }
  return 0;
}
