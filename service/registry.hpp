#pragma once
// Body registry: body name -> integrator. Allocation happens only when a new body is added;
// a known body is found by a heterogeneous (string_view) hash lookup that allocates nothing.
#include "pose_sink.hpp"

#include <dualpose/integrator.hpp>

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace dualpose::service {

/// Everything the service keeps per body. Compact plain data: a checkpoint is the name plus a
/// copy of the integrator's BodyState (see integrator.hpp; the config pointer is re-seated on
/// restore).
struct BodyEntry {
  BodyName name;
  BodyIntegrator integrator;
};

class Registry {
 public:
  /// `config` must outlive the registry (every integrator points to it).
  Registry(const IntegratorConfig& config, std::uint32_t max_bodies) : config_(config), max_bodies_(max_bodies) {}
  /// A temporary configuration would dangle.
  Registry(const IntegratorConfig&& config, std::uint32_t max_bodies) = delete;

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

 private:
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };
  const IntegratorConfig& config_;
  std::uint32_t max_bodies_;
  std::deque<BodyEntry> bodies_;  // stable addresses; grows in blocks, no per-body node
  std::unordered_map<std::string, std::uint32_t, Hash, std::equal_to<>> index_;
};

}  // namespace dualpose::service
