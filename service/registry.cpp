#include "registry.hpp"

#include <cstring>

namespace dualpose::service {

BodyEntry* Registry::find(std::string_view name) noexcept {
  const auto it = index_.find(name);
  return it == index_.end() ? nullptr : &bodies_[it->second];
}

BodyEntry* Registry::find_or_add(std::string_view name) {
  if (BodyEntry* known = find(name)) return known;
  if (bodies_.size() >= max_bodies_ || name.size() >= sizeof(BodyName::data)) return nullptr;
  BodyName key{};
  std::memcpy(key.data, name.data(), name.size());
  // Index first, then the state: if the deque throws the index entry is rolled back.
  const auto [it, inserted] = index_.emplace(std::string(name), static_cast<std::uint32_t>(bodies_.size()));
  try {
    bodies_.push_back(BodyEntry{key, BodyIntegrator(config_)});
  } catch (...) {
    index_.erase(it);
    throw;
  }
  (void)inserted;
  return &bodies_.back();
}

}  // namespace dualpose::service
