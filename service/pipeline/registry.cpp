#include "pipeline/registry.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace dualpose::service {

BodyEntry* Registry::find(std::string_view name) noexcept {
  const auto it = index_.find(name);
  return it == index_.end() ? nullptr : at(it->second);
}

BodyEntry* Registry::find_or_add(std::string_view name) {
  if (BodyEntry* known = find(name)) return known;
  if (name.size() >= sizeof(BodyName::data))  // the pipeline refuses these first (body_too_long)
    throw std::length_error("body name longer than " + std::to_string(sizeof(BodyName::data) - 1) + " bytes");
  if (size_ >= max_bodies_) return nullptr;
  BodyName key{};
  std::memcpy(key.data, name.data(), name.size());
  if (free_ == kNoSlot) {  // a new slot goes on the free list first: if anything below throws it stays free
    slots_.emplace_back();
    free_ = static_cast<std::uint32_t>(slots_.size() - 1);
  }
  const std::uint32_t i = free_;
  Slot& slot = slots_[i];
  slot.body.emplace(BodyEntry{key, BodyTimeline(config_, history_, pool_)});
  try {
    index_.emplace(slot.body->name.view(), i);
  } catch (...) {
    slot.body.reset();
    throw;
  }
  free_ = slot.next_free;
  ++size_;
  return &*slot.body;
}

bool Registry::remove(std::string_view name) noexcept {
  const auto it = index_.find(name);
  if (it == index_.end()) return false;
  const std::uint32_t i = it->second;
  index_.erase(it);  // before the name it views goes
  Slot& slot = slots_[i];
  slot.body.reset();  // ~SampleHistory gives the blocks back to pool_
  slot.next_free = free_;
  free_ = i;  // last in, first reused: the slot most likely still in cache
  --size_;
  return true;
}

std::optional<RestoreStatus> Registry::restore(std::string_view name, const TimelineSnapshot& snapshot) {
  BodyEntry* body = find_or_add(name);
  if (body == nullptr) return std::nullopt;
  return body->timeline.restore(snapshot);
}

}  // namespace dualpose::service
