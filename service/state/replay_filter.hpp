#pragma once
// After a restart from a checkpoint, or a standby's sync, a transient-local twist reader gets each
// writer's retained history again, most of it integrated already (docs/state-and-recovery.md
// §Restart without loss). This admission tells those samples apart, for every transport alike: for
// each body given a state, until its first sample past that state, a sample whose stamp and seq are
// both not after the state's is already integrated (it is skipped and counted, not rejected). The
// first sample past the state ends the body's horizon, so that a later stream going back (a clock
// or seq reset) meets the session rule as any other.
#include "pipeline/admission.hpp"
#include "pipeline/counters.hpp"

#include <dualpose/integrator.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>

namespace dualpose::service {

class ReplayFilter final : public Admission {
 public:
  /// Body `body` holds every sample up to (`stamp_ns`, `seq`). Before the readers start.
  void expect(std::string_view body, std::int64_t stamp_ns, std::uint64_t seq) {
    std::lock_guard lock(mutex_);
    horizons_[std::string(body)] = Horizon{stamp_ns, seq};
    pending_.store(horizons_.size(), std::memory_order_relaxed);
  }

  /// Skip: the twist is integrated already. Once no body has a horizon left, a relaxed load.
  Verdict admit_twist(std::string_view body, const TwistArrival& twist, Body known, BodySeed& seed) noexcept override {
    (void)known, (void)seed;
    return already_integrated(body, twist.sample) ? Verdict::Skip : Verdict::Integrate;
  }

  /// True: `s` of `body` is integrated already, skip it.
  bool already_integrated(std::string_view body, const TwistSample& s) noexcept {
    if (pending_.load(std::memory_order_relaxed) == 0) return false;
    std::lock_guard lock(mutex_);
    const auto it = horizons_.find(body);
    if (it == horizons_.end()) return false;
    if (s.stamp_ns <= it->second.stamp_ns && s.seq <= it->second.seq) {
      skipped_.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
    horizons_.erase(it);
    pending_.store(horizons_.size(), std::memory_order_relaxed);
    return false;
  }

  /// Samples recognised as integrated already.
  std::uint64_t skipped() const noexcept { return skipped_.load(std::memory_order_relaxed); }
  void add_counters(Counters& counters) const {
    counters.add("replayed_skipped", skipped_);
    counters.add("replay_bodies_pending", [this] { return static_cast<std::uint64_t>(pending()); });
  }
  /// Bodies that have not seen a sample past their state yet.
  std::size_t pending() const noexcept { return pending_.load(std::memory_order_relaxed); }

 private:
  struct Horizon {
    std::int64_t stamp_ns;
    std::uint64_t seq;
  };
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };
  std::mutex mutex_;
  std::unordered_map<std::string, Horizon, Hash, std::equal_to<>> horizons_;
  std::atomic<std::size_t> pending_{0};
  std::atomic<std::uint64_t> skipped_{0};
};

}  // namespace dualpose::service
