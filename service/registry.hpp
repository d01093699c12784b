#pragma once
// Body registry: body name -> timeline (integrator, session, retained history). Allocation happens
// only when a new body is added (and when the shared history pool grows); a known body is found by
// a heterogeneous (string_view) hash lookup that allocates nothing.
#include "pose_sink.hpp"

#include <dualpose/body_timeline.hpp>
#include <dualpose/integrator.hpp>
#include <dualpose/sample_history.hpp>

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace dualpose::service {

/// Everything the service keeps per body: its name and its timeline. What survives a restart is
/// the timeline's snapshot (body_timeline.hpp, bytes in state_codec.hpp).
struct BodyEntry {
  BodyName name;
  BodyTimeline timeline;
  bool clock_reset_logged = false;  ///< the log says once per body that its clock was reset
};

class Registry {
 public:
  /// `config` and `history` must outlive the registry (every body points to them).
  /// @throws std::invalid_argument for a bad history configuration.
  Registry(const IntegratorConfig& config, const HistoryConfig& history, std::uint32_t max_bodies)
      : config_(config), history_(history), max_bodies_(max_bodies) {
    history.validate();
  }
  /// A temporary configuration would dangle.
  Registry(const IntegratorConfig&& config, const HistoryConfig& history, std::uint32_t max_bodies) = delete;
  Registry(const IntegratorConfig& config, const HistoryConfig&& history, std::uint32_t max_bodies) = delete;
  Registry(const Registry&) = delete;  // every body points into pool_
  Registry& operator=(const Registry&) = delete;

  /// The body's state, or nullptr if it is unknown and the registry is full. Adding a body
  /// allocates and may throw std::bad_alloc, or std::length_error for a name longer than a
  /// BodyName holds; finding one never does.
  BodyEntry* find_or_add(std::string_view name);
  BodyEntry* find(std::string_view name) noexcept;
  std::size_t size() const noexcept { return bodies_.size(); }
  /// Every body, in order of arrival.
  template <class F>
  void for_each(F&& f) const {
    for (const BodyEntry& b : bodies_) f(b);
  }

  /// The state of every body, in order of arrival: f(std::string_view name, const
  /// TimelineSnapshot&). With `with_history` each snapshot carries the body's retained history
  /// (allocates); without, a snapshot allocates nothing. Checkpoints and state sync use this and
  /// restore() (issue 9: the shared API).
  template <class F>
  void for_each_state(F&& f, bool with_history = false) const {
    for (const BodyEntry& b : bodies_) f(b.name.view(), b.timeline.snapshot(with_history));
  }
  /// Gives body `name` the state `snapshot` (the body is added if unknown): afterwards it behaves
  /// as the body the snapshot was taken of (see BodyTimeline::restore and RestoreStatus; Invalid
  /// changes nothing). nullopt: the body is unknown and the registry is full. Throws as
  /// find_or_add() does.
  std::optional<RestoreStatus> restore(std::string_view name, const TimelineSnapshot& snapshot);

  /// The blocks of every body's history (HistoryPool::exhausted() counts a body that had to
  /// recycle its own oldest block).
  const HistoryPool& history_pool() const noexcept { return pool_; }

 private:
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };
  const IntegratorConfig& config_;
  const HistoryConfig& history_;
  std::uint32_t max_bodies_;
  HistoryPool pool_;
  std::deque<BodyEntry> bodies_;  // stable addresses; grows in blocks, no per-body node
  std::unordered_map<std::string, std::uint32_t, Hash, std::equal_to<>> index_;
};

}  // namespace dualpose::service
