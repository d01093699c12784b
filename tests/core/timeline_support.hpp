#pragma once
/// @file timeline_support.hpp
/// Helpers of the BodyTimeline tests (test_timeline_*.cpp, test_session_rule.cpp,
/// test_state_codec.cpp): a random twist stream, a body with its own configuration and pool, and
/// bitwise comparison of session states and whole bodies.

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dualpose/body_timeline.hpp"
#include "integrator_support.hpp"

namespace dualpose::test {

inline constexpr std::int64_t kMsNs = 1'000'000;

/// A smooth random twist stream of one body: stamps every `period_ns` plus jitter, seq +1 (or more).
struct StreamMaker {
  Rng rng;
  Frame frame = Frame::Space;
  std::int64_t period_ns = kMsNs;
  std::int64_t jitter_ns = 200'000;
  DualVector w0, w1;  ///< the twist drifts between two random ends
  explicit StreamMaker(std::uint64_t seed, Frame f = Frame::Space) : rng(seed), frame(f) {
    w0 = random_dual_vector(rng, 2.0, 1.5);
    w1 = random_dual_vector(rng, 2.0, 1.5);
  }
  /// `count` samples from (stamp, seq) on.
  std::vector<TwistSample> make(int count, std::int64_t stamp, std::uint64_t seq) {
    std::vector<TwistSample> out;
    out.reserve(static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k) {
      const double s = 0.5 + 0.5 * std::sin(0.013 * (stamp / kMsNs) + uniform(rng, -0.05, 0.05));
      out.push_back(make_sample(stamp, seq, (1.0 - s) * w0 + s * w1, frame));
      stamp += period_ns + static_cast<std::int64_t>(uniform(rng, -1.0, 1.0) * static_cast<double>(jitter_ns));
      seq += 1 + (rng() % 8 == 0 ? 1 : 0);
    }
    return out;
  }
};

/// A body with the configurations and pool it points to (they must outlive it, so they live here).
struct BodyUnderTest {
  std::unique_ptr<IntegratorConfig> integrator;
  std::unique_ptr<HistoryConfig> history;
  std::unique_ptr<HistoryPool> pool;
  std::unique_ptr<BodyTimeline> body;
  BodyUnderTest(const IntegratorConfig& i, const HistoryConfig& h, std::uint32_t pool_blocks = 1u << 12)
      : integrator(std::make_unique<IntegratorConfig>(i)),
        history(std::make_unique<HistoryConfig>(h)),
        pool(std::make_unique<HistoryPool>(pool_blocks)),
        body(std::make_unique<BodyTimeline>(*integrator, *history, *pool)) {}
  BodyTimeline* operator->() { return body.get(); }
  BodyTimeline& operator*() { return *body; }
};

inline HistoryConfig history_off() {
  HistoryConfig h;
  h.history_s = 0.0;
  return h;
}
inline HistoryConfig history_with(double history_s, double reorder_window_s = 0.0, std::uint32_t max_samples = 1024) {
  HistoryConfig h;
  h.history_s = history_s;
  h.reorder_window_s = reorder_window_s;
  h.max_samples = max_samples;
  return h;
}

inline IntegratorConfig integrator_with(Method m, Hold h, int n = 2, Pose initial = Pose::identity()) {
  IntegratorConfig c = config_with(m, h, n);
  c.initial = initial;
  return c;
}

inline bool same_sample(const TwistSample& a, const TwistSample& b) {
  return a.stamp_ns == b.stamp_ns && a.seq == b.seq && a.frame == b.frame &&
         same_bits(a.twist.primal, b.twist.primal) && same_bits(a.twist.dual, b.twist.dual);
}

/// Two session states are the same, slot for slot.
inline ::testing::AssertionResult same_session(const SessionState& a, const SessionState& b) {
  if (a.source != b.source) return ::testing::AssertionFailure() << "session source " << a.source << " vs " << b.source;
  if (a.replaced != b.replaced) return ::testing::AssertionFailure() << "replaced writer differs";
  if (a.candidate_source != b.candidate_source) return ::testing::AssertionFailure() << "candidate source differs";
  if (a.candidate_count != b.candidate_count)
    return ::testing::AssertionFailure() << "candidate count " << int(a.candidate_count) << " vs "
                                         << int(b.candidate_count);
  for (int k = 0; k < kTakeoverSamples; ++k)
    if (!same_sample(a.candidate[k], b.candidate[k]))
      return ::testing::AssertionFailure() << "candidate slot " << k << " differs";
  return ::testing::AssertionSuccess();
}

/// Two bodies are in the same state: integrator state and session, bit for bit.
inline ::testing::AssertionResult same_body(const BodyTimeline& a, const BodyTimeline& b) {
  if (auto r = same_state(a.integrator().state(), b.integrator().state()); !r) return r;
  return same_session(a.session().state(), b.session().state());
}

inline std::vector<HistoryEntry> entries_of(const BodyTimeline& b) {
  std::vector<HistoryEntry> out;
  b.history().for_each([&](const HistoryEntry& e) { out.push_back(e); });
  return out;
}

}  // namespace dualpose::test
