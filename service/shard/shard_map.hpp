#pragma once
// Which shard owns a body (docs/scaling.md §Shards): rendezvous (highest random weight) hashing of
// the body name over the names of the live instances. Every instance computes the same owner from
// the same member set, with no coordination; adding or removing one of N instances moves only the
// bodies it wins or held, about 1/N of them. Pure: no DDS, no allocation on lookup.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dualpose::service {

/// FNV-1a, 64 bits: fixed by this file, so that every build and host agrees on owners.
inline std::uint64_t shard_hash(std::string_view s) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

/// The weight of a (body, member) pair: splitmix64's finaliser over both hashes, so that members
/// whose names differ in one byte still draw independent weights.
inline std::uint64_t shard_weight(std::uint64_t body_hash, std::uint64_t member_hash) noexcept {
  std::uint64_t z = body_hash ^ (member_hash + 0x9e3779b97f4a7c15ull + (body_hash << 6) + (body_hash >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

class ShardMap {
 public:
  /// `self`: this instance's name; `members`: the live instances' names (self among them once it
  /// has joined; duplicates are ignored).
  ShardMap(std::string self, std::vector<std::string> members) : self_(std::move(self)) {
    for (std::string& m : members) {
      bool known = false;
      for (const Member& k : members_) known = known || k.name == m;
      if (!known) members_.push_back(Member{shard_hash(m), std::move(m)});
    }
  }
  ShardMap() = default;

  /// The owner's name of `body`; empty with no member. Ties (a 2^-64 chance) go to the smaller name.
  std::string_view owner_of(std::string_view body) const noexcept {
    const std::uint64_t b = shard_hash(body);
    const Member* best = nullptr;
    std::uint64_t best_weight = 0;
    for (const Member& m : members_) {
      const std::uint64_t w = shard_weight(b, m.hash);
      if (best == nullptr || w > best_weight || (w == best_weight && m.name < best->name)) {
        best = &m;
        best_weight = w;
      }
    }
    return best == nullptr ? std::string_view{} : std::string_view{best->name};
  }
  bool owns(std::string_view body) const noexcept { return !members_.empty() && owner_of(body) == self_; }
  std::size_t size() const noexcept { return members_.size(); }
  const std::string& self() const noexcept { return self_; }

 private:
  struct Member {
    std::uint64_t hash;
    std::string name;
  };
  std::string self_;
  std::vector<Member> members_;
};

}  // namespace dualpose::service
