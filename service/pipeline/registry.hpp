#pragma once
// Body registry: body name -> timeline (integrator, session, retained history). Allocation happens
// only when a new body is added (and when the shared history pool grows); a known body is found by
// a heterogeneous (string_view) hash lookup that allocates nothing.
#include "pipeline/pose_sink.hpp"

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
  /// steady_ns() of the body's last accepted twist, set pose or restore: service.body_idle_s
  /// expires a body by it (0: never active, e.g. only rejected twists so far).
  std::int64_t last_active_ns = 0;
  bool clock_reset_logged = false;  ///< the log says once per body that its clock was reset
  /// Changed since its last snapshot of changed bodies (Pipeline::snapshot_chunk): a shard writes
  /// state records of only these.
  bool state_unwritten = false;
};

/// A body's name and state, as a checkpoint, the state topic or a snapshot carries it.
struct NamedState {
  std::string body;
  TimelineSnapshot state;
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
  /// BodyName holds; finding one never does. A body keeps its address until remove().
  BodyEntry* find_or_add(std::string_view name);
  BodyEntry* find(std::string_view name) noexcept;
  /// Frees body `name`'s state (its history blocks back to the pool, its slot reused by a later
  /// body); false if unknown. Every other body keeps its address.
  bool remove(std::string_view name) noexcept;
  std::size_t size() const noexcept { return size_; }
  /// No body can be added until one is removed.
  bool full() const noexcept { return size_ >= max_bodies_; }

  /// Bodies live in slots 0..slots()-1, some of them free (a removed body's, until reused): a
  /// cursor over slots lets a caller visit the registry in chunks, releasing its lock between them.
  std::size_t slots() const noexcept { return slots_.size(); }
  /// The body in slot `i` < slots(), or nullptr if the slot is free.
  BodyEntry* at(std::size_t i) noexcept { return slots_[i].body ? &*slots_[i].body : nullptr; }
  const BodyEntry* at(std::size_t i) const noexcept { return slots_[i].body ? &*slots_[i].body : nullptr; }

  /// Every body, in slot order (arrival order until a removed body's slot is reused).
  template <class F>
  void for_each(F&& f) const {
    for (const Slot& s : slots_)
      if (s.body) f(*s.body);
  }

  /// The state of every body, in slot order: f(std::string_view name, const
  /// TimelineSnapshot&). With `with_history` each snapshot carries the body's retained history
  /// (allocates); without, a snapshot allocates nothing. The whole registry under one walk: for tests
  /// (checkpoints and state records take their snapshots a chunk at a time, Pipeline::snapshot_chunk).
  template <class F>
  void for_each_state(F&& f, bool with_history = false) const {
    for_each([&](const BodyEntry& b) { f(b.name.view(), b.timeline.snapshot(with_history)); });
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
  static constexpr std::uint32_t kNoSlot = 0xffffffffu;
  /// A body, or a free slot on the free list (next_free links them: removal cannot allocate).
  struct Slot {
    std::optional<BodyEntry> body;
    std::uint32_t next_free = kNoSlot;
  };
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };
  const IntegratorConfig& config_;
  const HistoryConfig& history_;
  std::uint32_t max_bodies_;
  HistoryPool pool_;
  std::deque<Slot> slots_;  // stable addresses; grows in blocks, no per-body node
  std::uint32_t free_ = kNoSlot;
  std::size_t size_ = 0;
  // The keys view the names in slots_ (stable until remove(), which erases the key first): a
  // name longer than std::string's small buffer costs no second allocation.
  std::unordered_map<std::string_view, std::uint32_t, Hash> index_;
};

}  // namespace dualpose::service
