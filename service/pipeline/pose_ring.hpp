#pragma once
// The hand-over from the receive path to a transport that runs on its own thread: the pipeline
// copies each pose update into the ring and never waits for the consumer.
#include "pipeline/pose_sink.hpp"

#include <dualpose/pose.hpp>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dualpose::service {

/// A fixed-capacity ring of pose updates between the pipeline (producer) and a transport's own
/// thread (consumer: the LCM bridge, the Foxglove server). Single producer at a time: the pipeline calls its sinks
/// under its lock, which also orders successive producers on different threads; single consumer. push() and pop() never
/// block, allocate or throw; a push into a full ring drops that update (counted).
class PoseRing {
 public:
  struct Entry {
    BodyName body;
    std::int64_t stamp_ns = 0;
    std::uint64_t seq = 0;
    Pose pose;
    DualVector twist;  ///< the sample's twist in `frame`, when has_twist (PoseUpdate::twist)
    Frame frame = Frame::Space;
    bool has_twist = false;
    /// Not a pose: the body left the instance (PoseSink::forget); only `body` is set.
    bool gone = false;
    /// A body's latest pose again, for new subscribers (a catch-up), not a new sample.
    bool catch_up = false;
  };

  /// `capacity` is rounded up to a power of two (at least 2). Allocates once, here.
  explicit PoseRing(std::size_t capacity);

  bool push(const PoseUpdate& update, bool catch_up = false) noexcept;
  /// The body is gone (idle expiry): an entry with `gone` set, in order with the poses.
  bool push_gone(const BodyName& body) noexcept;
  bool pop(Entry& out) noexcept;
  bool empty() const noexcept;
  /// The producer's side: no push can succeed now (the consumer may make room at any time).
  bool full() const noexcept {
    return head_.load(std::memory_order_relaxed) - tail_.load(std::memory_order_acquire) >= slots_.size();
  }
  /// The producer's side: entries pushed so far, i.e. the position in the ring's order that the
  /// next push gets (from 0; drops take none).
  std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_relaxed); }
  /// The consumer's side: entries popped so far, i.e. the position of the next pop().
  std::uint64_t popped() const noexcept { return tail_.load(std::memory_order_relaxed); }
  std::size_t capacity() const noexcept { return slots_.size(); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<Entry> slots_;
  std::size_t mask_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // next slot to write; the producer's
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // next slot to read; the consumer's
  alignas(64) std::atomic<std::uint64_t> dropped_{0};

  /// The slot to fill next, or nullptr (and the drop counted) when the ring is full.
  Entry* claim() noexcept;
  void commit() noexcept { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
};

inline PoseRing::PoseRing(std::size_t capacity)
    : slots_(std::bit_ceil(std::max<std::size_t>(capacity, 2))), mask_(slots_.size() - 1) {}

inline PoseRing::Entry* PoseRing::claim() noexcept {
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= slots_.size()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  return &slots_[head & mask_];
}

inline bool PoseRing::push(const PoseUpdate& u, bool catch_up) noexcept {
  Entry* e = claim();
  if (e == nullptr) return false;
  e->body = u.body;
  e->stamp_ns = u.stamp_ns;
  e->seq = u.seq;
  e->pose = u.pose;
  e->has_twist = u.twist != nullptr;
  if (u.twist != nullptr) e->twist = *u.twist;
  e->frame = u.frame;
  e->gone = false;
  e->catch_up = catch_up;
  commit();
  return true;
}

inline bool PoseRing::push_gone(const BodyName& body) noexcept {
  Entry* e = claim();
  if (e == nullptr) return false;
  e->body = body;
  e->gone = true;
  e->catch_up = false;
  commit();
  return true;
}

inline bool PoseRing::pop(Entry& out) noexcept {
  const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  if (tail == head_.load(std::memory_order_acquire)) return false;
  out = slots_[tail & mask_];
  tail_.store(tail + 1, std::memory_order_release);
  return true;
}

inline bool PoseRing::empty() const noexcept {
  return tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_acquire);
}

}  // namespace dualpose::service
