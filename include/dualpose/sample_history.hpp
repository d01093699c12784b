#pragma once
/// @file sample_history.hpp
/// The retained history of one body: its recent entries (samples, re-anchors, set poses) in stamp
/// order with pose checkpoints, so that a late sample or a set pose in the past can be put in
/// its place and the body re-integrated from the checkpoint before it.
///
/// Storage: fixed-size blocks of kBlockEntries entries, each opening with a checkpoint, the whole
/// integrator state before its first entry. Every body of a service takes its blocks from one
/// HistoryPool and gives them back as they age out, so memory follows the total sample rate times
/// the retained span, not the number of bodies (a body of a few samples holds one block; one at
/// 1 kHz for 0.5 s holds 32), and a body that keeps its rate allocates nothing: it recycles its
/// own oldest block. The pool grows in chunks up to its limit; past it a body recycles its own
/// oldest block, its history then shorter than configured (counted: HistoryPool::exhausted()).
///
/// Not thread-safe: one owner (the service's pipeline lock) serializes every body and the pool.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <vector>

#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_vector.hpp"
#include "dualpose/integrator.hpp"
#include "dualpose/integrator_steps.hpp"
#include "dualpose/pose.hpp"

namespace dualpose {

/// What an entry does to the integrator when it is (re)applied.
enum class EntryKind : std::uint8_t {
  Sample,   ///< BodyIntegrator::push
  Anchor,   ///< BodyIntegrator::restart: a session's first sample (the pose kept, the hold restarted)
  SetPose,  ///< BodyIntegrator::set_pose at stamp_ns
};
inline constexpr int kEntryKindCount = 3;

/// One entry: a sample (twist in the payload's first six doubles) or a set pose (the unit dual
/// quaternion, real then dual part, w x y z).
struct HistoryEntry {
  std::int64_t stamp_ns = 0;
  std::uint64_t seq = 0;  ///< samples only
  EntryKind kind = EntryKind::Sample;
  Frame frame = Frame::Space;  ///< samples only
  double payload[8] = {};

  static HistoryEntry of_sample(EntryKind kind, const TwistSample& s) noexcept {
    HistoryEntry e;
    e.stamp_ns = s.stamp_ns;
    e.seq = s.seq;
    e.kind = kind;
    e.frame = s.frame;
    std::copy(s.twist.primal.data(), s.twist.primal.data() + 3, e.payload);
    std::copy(s.twist.dual.data(), s.twist.dual.data() + 3, e.payload + 3);
    return e;
  }
  static HistoryEntry of_set_pose(std::int64_t stamp_ns, const Pose& pose) noexcept {
    HistoryEntry e;
    e.stamp_ns = stamp_ns;
    e.kind = EntryKind::SetPose;
    const DualQuaternion& q = pose.raw();
    const double wxyz[8] = {q.real.w(), q.real.x(), q.real.y(), q.real.z(),
                            q.dual.w(), q.dual.x(), q.dual.y(), q.dual.z()};
    std::copy(wxyz, wxyz + 8, e.payload);
    return e;
  }

  bool is_sample() const noexcept { return kind != EntryKind::SetPose; }
  TwistSample sample() const noexcept {
    return {stamp_ns, seq, frame,
            DualVector{Eigen::Vector3d(payload[0], payload[1], payload[2]),
                       Eigen::Vector3d(payload[3], payload[4], payload[5])}};
  }
  /// The set pose held (unchecked: a restored history is validated entry by entry through this).
  Pose pose() const noexcept {
    return Pose::from_unchecked_dual_quaternion({Eigen::Quaterniond(payload[0], payload[1], payload[2], payload[3]),
                                                 Eigen::Quaterniond(payload[4], payload[5], payload[6], payload[7])});
  }
};

struct HistoryBlock {
  static constexpr int kEntries = 16;
  BodyState checkpoint;  ///< the integrator state before entries[0]
  HistoryEntry entries[kEntries];
  std::uint32_t prev = 0, next = 0;
  std::uint8_t count = 0;
};
inline constexpr int kBlockEntries = HistoryBlock::kEntries;

/// The blocks every body's history is made of, with a free list.
class HistoryPool {
 public:
  static constexpr std::uint32_t kNone = 0xffffffffu;
  static constexpr std::uint32_t kChunkBlocks = 64;  ///< the pool grows by this many at once

  /// At most `max_blocks` blocks (each sizeof(HistoryBlock), about 1.8 KiB), allocated as needed.
  explicit HistoryPool(std::uint32_t max_blocks = 1u << 16) : max_blocks_(std::max<std::uint32_t>(max_blocks, 1)) {
    chunks_.reserve((max_blocks_ + kChunkBlocks - 1) / kChunkBlocks);
  }
  HistoryPool(const HistoryPool&) = delete;
  HistoryPool& operator=(const HistoryPool&) = delete;

  /// Allocates blocks up front so that no later acquire() allocates. @throws std::bad_alloc
  void reserve(std::uint32_t blocks) {
    while (allocated() < std::min(blocks, max_blocks_)) grow();
  }

  /// A free block (count 0), or kNone when the pool is at its limit (or out of memory).
  std::uint32_t acquire() noexcept {
    if (free_ == kNone) {
      if (allocated() >= max_blocks_) {
        ++exhausted_;
        return kNone;
      }
      try {
        grow();
      } catch (...) {
        ++exhausted_;
        return kNone;
      }
    }
    const std::uint32_t b = free_;
    free_ = (*this)[b].next;
    HistoryBlock& block = (*this)[b];
    block.count = 0;
    block.prev = block.next = kNone;
    ++in_use_;
    return b;
  }

  void release(std::uint32_t b) noexcept {
    (*this)[b].next = free_;
    free_ = b;
    --in_use_;
  }

  HistoryBlock& operator[](std::uint32_t b) noexcept { return chunks_[b / kChunkBlocks][b % kChunkBlocks]; }
  const HistoryBlock& operator[](std::uint32_t b) const noexcept { return chunks_[b / kChunkBlocks][b % kChunkBlocks]; }

  std::uint32_t in_use() const noexcept { return in_use_; }
  std::uint32_t allocated() const noexcept { return static_cast<std::uint32_t>(chunks_.size()) * kChunkBlocks; }
  std::uint32_t max_blocks() const noexcept { return max_blocks_; }
  /// How often a block was wanted and none was left (a body then recycled its own).
  std::uint64_t exhausted() const noexcept { return exhausted_; }

 private:
  void grow() {
    const std::uint32_t first = allocated();
    chunks_.push_back(std::make_unique<HistoryBlock[]>(kChunkBlocks));
    for (std::uint32_t i = kChunkBlocks; i-- > 0;) {
      (*this)[first + i].next = free_;
      free_ = first + i;
    }
  }

  std::uint32_t max_blocks_;
  std::vector<std::unique_ptr<HistoryBlock[]>> chunks_;
  std::uint32_t free_ = kNone;
  std::uint32_t in_use_ = 0;
  std::uint64_t exhausted_ = 0;
};

/// One body's history: a chain of pool blocks, oldest first. Entries are in stamp order
/// (non-decreasing; a set pose may share its stamp with the sample before it). Every block's
/// checkpoint, replayed through the entries after it, gives the body's current state.
class SampleHistory {
 public:
  /// An entry's place: block index and offset in it (offset == count: just past the block's end).
  struct Position {
    std::uint32_t block = HistoryPool::kNone;
    int offset = 0;
  };

  explicit SampleHistory(HistoryPool& pool) noexcept : pool_(&pool) {}
  ~SampleHistory() { clear(); }
  SampleHistory(SampleHistory&& o) noexcept : pool_(o.pool_), first_(o.first_), last_(o.last_), size_(o.size_) {
    o.first_ = o.last_ = HistoryPool::kNone;
    o.size_ = 0;
  }
  SampleHistory& operator=(SampleHistory&& o) noexcept {
    if (this != &o) {
      clear();
      pool_ = o.pool_;
      first_ = o.first_;
      last_ = o.last_;
      size_ = o.size_;
      o.first_ = o.last_ = HistoryPool::kNone;
      o.size_ = 0;
    }
    return *this;
  }
  SampleHistory(const SampleHistory&) = delete;
  SampleHistory& operator=(const SampleHistory&) = delete;

  std::size_t size() const noexcept { return size_; }
  bool has_blocks() const noexcept { return first_ != HistoryPool::kNone; }
  std::uint32_t blocks() const noexcept {
    std::uint32_t n = 0;
    for (std::uint32_t b = first_; b != HistoryPool::kNone; b = block(b).next) ++n;
    return n;
  }

  /// The oldest checkpoint (the state before the oldest entry), or nullptr without blocks.
  const BodyState* first_checkpoint() const noexcept { return has_blocks() ? &block(first_).checkpoint : nullptr; }

  /// Gives every block back.
  void clear() noexcept {
    for (std::uint32_t b = first_; b != HistoryPool::kNone;) {
      const std::uint32_t next = block(b).next;
      pool_->release(b);
      b = next;
    }
    first_ = last_ = HistoryPool::kNone;
    size_ = 0;
  }

  /// Makes room for one more entry at the end, before the state changes: a full (or missing) last
  /// block is followed by a new one whose checkpoint is `current`, the state now. Without a free
  /// block the body's own oldest block is recycled (its history shortened); false if the body has
  /// none either (then no entry may be appended). After it, append() of one entry cannot fail; if
  /// the change is rejected instead, nothing needs undoing (an empty last block's checkpoint is
  /// still the current state).
  bool make_room(const BodyState& current) noexcept {
    if (has_blocks() && block(last_).count < kBlockEntries) return true;
    std::uint32_t b = pool_->acquire();
    if (b == HistoryPool::kNone) {
      if (!has_blocks()) return false;
      b = unlink_first();
    }
    HistoryBlock& fresh = block(b);
    fresh.checkpoint = current;
    fresh.count = 0;
    fresh.next = HistoryPool::kNone;
    fresh.prev = last_;
    if (last_ != HistoryPool::kNone) block(last_).next = b;
    last_ = b;
    if (first_ == HistoryPool::kNone) first_ = b;
    return true;
  }

  /// Appends an entry (after make_room()).
  void append(const HistoryEntry& e) noexcept {
    HistoryBlock& b = block(last_);
    b.entries[b.count++] = e;
    ++size_;
  }

  /// Drops the oldest blocks no longer needed: while another block follows, the oldest goes if
  /// the history holds more than `max_entries`, or if the next block's checkpoint (the state after
  /// the oldest block's last entry) is at or before latest - span_ns, so that every stamp in
  /// [latest - span_ns, latest] keeps a checkpoint at or before it.
  void trim(std::int64_t latest_ns, std::int64_t span_ns, std::size_t max_entries) noexcept {
    while (first_ != last_) {
      const HistoryBlock& oldest = block(first_);
      const bool over = size_ > max_entries;
      const bool aged =
          oldest.count > 0 && static_cast<std::uint64_t>(latest_ns) -
                                      static_cast<std::uint64_t>(oldest.entries[oldest.count - 1].stamp_ns) >=
                                  static_cast<std::uint64_t>(span_ns);
      if (!over && !aged) return;
      pool_->release(unlink_first());
    }
  }

  // ---- positions ------------------------------------------------------------------------------

  Position begin() const noexcept { return {first_, 0}; }
  Position end() const noexcept { return {last_, has_blocks() ? block(last_).count : 0}; }
  bool at_end(Position p) const noexcept {
    return p.block == HistoryPool::kNone || (p.block == last_ && p.offset == block(last_).count);
  }
  const HistoryEntry& at(Position p) const noexcept { return block(p.block).entries[p.offset]; }
  HistoryEntry& at(Position p) noexcept { return block(p.block).entries[p.offset]; }
  /// The next entry's position, normalized past a block's end onto the next block's start.
  Position next(Position p) const noexcept { return normalize({p.block, p.offset + 1}); }
  /// The previous entry's position; false at the first entry.
  bool prev(Position& p) const noexcept {
    while (p.offset == 0) {
      const std::uint32_t before = block(p.block).prev;
      if (before == HistoryPool::kNone) return false;
      p = {before, block(before).count};
    }
    --p.offset;
    return true;
  }
  bool is_first(Position p) const noexcept {
    Position q = p;
    return !prev(q);
  }
  const BodyState& checkpoint_of(Position p) const noexcept { return block(p.block).checkpoint; }

  /// The first position whose entry's stamp is above `stamp_ns` (strict: `after_equal` false) or
  /// at or above it (`after_equal` true); end() if none. Searched from the newest block back.
  Position first_after(std::int64_t stamp_ns, bool after_equal) const noexcept {
    auto beyond = [&](const HistoryEntry& e) { return after_equal ? e.stamp_ns >= stamp_ns : e.stamp_ns > stamp_ns; };
    std::uint32_t b = last_;
    while (b != HistoryPool::kNone) {
      const HistoryBlock& blk = block(b);
      if (blk.count > 0 && !beyond(blk.entries[0])) break;
      if (blk.prev == HistoryPool::kNone) return normalize({b, 0});
      b = blk.prev;
    }
    if (b == HistoryPool::kNone) return end();
    const HistoryBlock& blk = block(b);
    const auto* it = std::find_if(blk.entries, blk.entries + blk.count, beyond);
    return normalize({b, static_cast<int>(it - blk.entries)});
  }

  /// Whether a sample entry with this stamp and seq is held.
  bool holds_sample(std::int64_t stamp_ns, std::uint64_t seq) const noexcept {
    for (Position p = first_after(stamp_ns, true); !at_end(p) && at(p).stamp_ns == stamp_ns; p = next(p))
      if (at(p).is_sample() && at(p).seq == seq) return true;
    return false;
  }

  /// Inserts an entry at `p`, moving the later ones one place on (into a new block at the end if
  /// the last is full). False, and nothing changed, if no block is free for that.
  bool insert(Position p, const HistoryEntry& e) noexcept {
    if (!has_blocks()) return false;
    if (block(last_).count == kBlockEntries) {
      const std::uint32_t b = pool_->acquire();
      if (b == HistoryPool::kNone) return false;
      HistoryBlock& fresh = block(b);
      fresh.prev = last_;
      block(last_).next = b;
      last_ = b;
      if (p.block == fresh.prev && p.offset == kBlockEntries) p = {b, 0};
    }
    HistoryEntry carry = e;
    for (std::uint32_t b = p.block; b != HistoryPool::kNone; b = block(b).next) {
      HistoryBlock& blk = block(b);
      const int from = b == p.block ? p.offset : 0;
      if (blk.count < kBlockEntries) {
        std::move_backward(blk.entries + from, blk.entries + blk.count, blk.entries + blk.count + 1);
        blk.entries[from] = carry;
        ++blk.count;
        break;
      }
      const HistoryEntry spill = blk.entries[kBlockEntries - 1];
      std::move_backward(blk.entries + from, blk.entries + kBlockEntries - 1, blk.entries + kBlockEntries);
      blk.entries[from] = carry;
      carry = spill;
    }
    ++size_;
    return true;
  }

  /// Removes the entry at `p` (the undo of insert()), the later ones moving one place back; an
  /// emptied last block stays (an empty last block is valid).
  void erase(Position p) noexcept {
    for (std::uint32_t b = p.block, from = static_cast<std::uint32_t>(p.offset);; from = 0) {
      HistoryBlock& blk = block(b);
      std::move(blk.entries + from + 1, blk.entries + blk.count, blk.entries + from);
      const std::uint32_t next = blk.next;
      if (next == HistoryPool::kNone || block(next).count == 0) {
        --blk.count;
        break;
      }
      blk.entries[blk.count - 1] = block(next).entries[0];
      b = next;
    }
    --size_;
  }

  /// Re-applies every entry from `p`'s block on, starting from that block's checkpoint, with
  /// `apply(const HistoryEntry&)` (false: stop, failed); each later block's checkpoint is
  /// rewritten with the state reached there. The integrator then holds the current state.
  template <class Apply>
  bool replay(Position p, BodyIntegrator& integrator, Apply&& apply) noexcept {
    integrator.restore(block(p.block).checkpoint);
    for (std::uint32_t b = p.block; b != HistoryPool::kNone; b = block(b).next) {
      HistoryBlock& blk = block(b);
      if (b != p.block) blk.checkpoint = integrator.state();
      for (int i = 0; i < blk.count; ++i)
        if (!apply(blk.entries[i])) return false;
    }
    return true;
  }

  /// Calls f(const HistoryEntry&) for every entry, oldest first.
  template <class F>
  void for_each(F&& f) const {
    for (std::uint32_t b = first_; b != HistoryPool::kNone; b = block(b).next)
      for (int i = 0; i < block(b).count; ++i) f(block(b).entries[i]);
  }

 private:
  HistoryBlock& block(std::uint32_t b) noexcept { return (*pool_)[b]; }
  const HistoryBlock& block(std::uint32_t b) const noexcept { return (*pool_)[b]; }

  Position normalize(Position p) const noexcept {
    while (p.block != last_ && p.offset >= block(p.block).count) p = {block(p.block).next, 0};
    return p;
  }

  /// Detaches the oldest block (its entries leave the history) and returns it.
  std::uint32_t unlink_first() noexcept {
    const std::uint32_t b = first_;
    HistoryBlock& blk = block(b);
    size_ -= blk.count;
    first_ = blk.next;
    if (first_ == HistoryPool::kNone) {
      last_ = HistoryPool::kNone;
    } else {
      block(first_).prev = HistoryPool::kNone;
    }
    blk.count = 0;
    blk.next = blk.prev = HistoryPool::kNone;
    return b;
  }

  HistoryPool* pool_;
  std::uint32_t first_ = HistoryPool::kNone;
  std::uint32_t last_ = HistoryPool::kNone;
  std::size_t size_ = 0;
};

}  // namespace dualpose
