#pragma once
// The twists of bodies another shard owns (docs/scaling.md §Shards). Every instance receives every
// twist: publishers know nothing of shards, and DDS delivers a topic's samples to every matched
// reader. An instance integrates only its own bodies and keeps the others' recent twists here,
// for one purpose: when their owner dies, the instance that inherits a body restores it from the
// owner's last state record (<prefix>state) and replays from here every twist after that record,
// so the body continues exactly where the dead owner was, not from the record's older pose.
// Used under the shard admission's lock only (shard/shard_admission.hpp).
#include "pipeline/admission.hpp"

#include <dualpose/body_timeline.hpp>

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace dualpose::service {

class ShardBacklog {
 public:
  /// Keeps each body's twists of the last `window_ns` (of arrival), at most `max_per_body` of them.
  ShardBacklog(std::int64_t window_ns, std::size_t max_per_body) noexcept
      : window_ns_(window_ns), max_per_body_(max_per_body) {}

  /// Allocates for a body not kept yet and as a body's queue grows (the non-owned path; the
  /// owned path never comes here). Never throws: a sample that cannot be kept is counted.
  void keep(std::string_view body, const TwistArrival& twist) noexcept {
    try {
      auto it = bodies_.find(body);
      if (it == bodies_.end()) it = bodies_.emplace(std::string(body), std::deque<TwistArrival>{}).first;
      std::deque<TwistArrival>& q = it->second;
      q.push_back(twist);
      ++kept_;
      while (!q.empty() && (q.size() > max_per_body_ || q.front().arrival_ns < twist.arrival_ns - window_ns_)) {
        q.pop_front();
        --kept_;
        ++dropped_;
      }
      if (q.empty()) bodies_.erase(it);  // a bound of zero keeps nothing
    } catch (...) {
      ++lost_;
    }
  }
  /// Body `body`'s queue, oldest first; nullptr if none.
  std::deque<TwistArrival>* find(std::string_view body) noexcept {
    const auto it = bodies_.find(body);
    return it == bodies_.end() ? nullptr : &it->second;
  }
  /// Removes body `body`'s queue and returns it (empty if none).
  std::deque<TwistArrival> take(std::string_view body) {
    const auto it = bodies_.find(body);
    if (it == bodies_.end()) return {};
    std::deque<TwistArrival> q = std::move(it->second);
    kept_ -= q.size();
    bodies_.erase(it);
    return q;
  }
  /// Drops body `body`'s kept twists up to seq `seq` (a state record holds them).
  void drop_through(std::string_view body, std::uint64_t seq) noexcept {
    const auto it = bodies_.find(body);
    if (it == bodies_.end()) return;
    std::deque<TwistArrival>& q = it->second;
    while (!q.empty() && q.front().sample.seq <= seq) {
      q.pop_front();
      --kept_;
    }
    if (q.empty()) bodies_.erase(it);
  }
  /// Drops body `body`'s twists older than the window at `now_ns`, and the body if none is left.
  void expire(std::string_view body, std::int64_t now_ns) noexcept {
    const auto it = bodies_.find(body);
    if (it == bodies_.end()) return;
    std::deque<TwistArrival>& q = it->second;
    while (!q.empty() && q.front().arrival_ns < now_ns - window_ns_) {
      q.pop_front();
      --kept_;
      ++dropped_;
    }
    if (q.empty()) bodies_.erase(it);
  }
  /// f(std::string_view body) for every body kept (the candidates of a take-over).
  template <class F>
  void for_each_body(F&& f) const {
    for (const auto& [name, q] : bodies_) f(std::string_view{name});
  }

  std::size_t bodies() const noexcept { return bodies_.size(); }
  std::uint64_t kept() const noexcept { return kept_; }
  /// Samples that left the window or the per-body bound before any take-over used them.
  std::uint64_t dropped() const noexcept { return dropped_; }
  /// Samples not kept for want of memory.
  std::uint64_t lost() const noexcept { return lost_; }

 private:
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };
  std::int64_t window_ns_;
  std::size_t max_per_body_;
  std::unordered_map<std::string, std::deque<TwistArrival>, Hash, std::equal_to<>> bodies_;
  std::uint64_t kept_ = 0, dropped_ = 0, lost_ = 0;
};

}  // namespace dualpose::service
