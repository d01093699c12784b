#include "registry.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace dualpose::service {

BodyEntry* Registry::find(std::string_view name) noexcept {
  const auto it = index_.find(name);
  return it == index_.end() ? nullptr : &bodies_[it->second];
}

BodyEntry* Registry::find_or_add(std::string_view name) {
  if (BodyEntry* known = find(name)) return known;
  if (name.size() >= sizeof(BodyName::data))  // the pipeline refuses these first (body_too_long)
    throw std::length_error("body name longer than " + std::to_string(sizeof(BodyName::data) - 1) + " bytes");
  if (bodies_.size() >= max_bodies_) return nullptr;
  BodyName key{};
  std::memcpy(key.data, name.data(), name.size());
  // Index first, then the state: if the deque throws the index entry is rolled back.
  const auto [it, inserted] = index_.emplace(std::string(name), static_cast<std::uint32_t>(bodies_.size()));
  try {
    bodies_.push_back(BodyEntry{key, BodyTimeline(config_, history_, pool_)});
  } catch (...) {
    index_.erase(it);
    throw;
  }
  (void)inserted;
  return &bodies_.back();
}

std::optional<RestoreStatus> Registry::restore(std::string_view name, const TimelineSnapshot& snapshot) {
  BodyEntry* body = find_or_add(name);
  if (body == nullptr) return std::nullopt;
  return body->timeline.restore(snapshot);
}

}  // namespace dualpose::service
