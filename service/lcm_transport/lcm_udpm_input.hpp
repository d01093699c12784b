#pragma once
// The LCM bridge's twist input on udpm:// without liblcm's receive thread. liblcm reads every
// datagram of the group on a thread of its own and hands each message to the dispatching thread
// through a pipe: one more thread wakeup per twist, plus one for every message anyone sends on the
// group, the bridge's own poses included. This socket joins the group as liblcm's does, and a
// kernel (classic BPF) filter passes it only the datagrams of one channel, so the bridge thread
// sleeps on it directly and wakes for twists alone. The framing is LCM's UDP multicast protocol
// (liblcm's lcm_udpm.c): a short message is magic "LC02", seqno, NUL-terminated channel, payload;
// a long one comes in fragments "LC03" whose first one carries the channel.
#include "lcm_transport/udpm_endpoint.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dualpose::service {

/// One channel's messages from a udpm group, read on the caller's thread into a queue of its own:
/// between two messages handled, whatever the kernel holds is moved to the queue, so that a burst
/// waits there (as in liblcm's receive queue) rather than overflowing the socket's buffer while
/// the caller is busy with one message.
class UdpmChannelInput {
 public:
  /// One message as it came: a whole short message, or only the start of a larger one (`partial`:
  /// the first fragment of a long message, or a datagram longer than a slot).
  struct Message {
    std::span<const std::uint8_t> bytes;
    bool partial = false;
  };
  /// Bytes kept of a datagram: far more than the largest twist (LCM header, channel, ~150 bytes).
  static constexpr std::size_t kSlot = 512;

  /// Opens the socket, attaches the channel filter, binds and joins the group; `queue` datagrams
  /// can wait in the queue (at least 1). Throws std::runtime_error naming the group and the failing
  /// call.
  UdpmChannelInput(const UdpmEndpoint& endpoint, std::string_view channel, std::size_t queue = 4096);
  UdpmChannelInput(const UdpmChannelInput&) = delete;
  UdpmChannelInput& operator=(const UdpmChannelInput&) = delete;

  /// Readable when a datagram of the channel is waiting in the kernel (for poll).
  int fd() const noexcept { return socket_.fd(); }

  /// Handles at most `budget` datagrams, oldest first, without blocking: f(const Message&) for each
  /// that is the channel's (the bytes are valid during the call). Returns how many were taken
  /// (0: none waiting).
  template <class F>
  int receive(int budget, F&& f) {
    int taken = 0;
    fill();
    while (taken < budget && count_ > 0) {
      if (const std::optional<Message> m = parse(head_)) f(*m);
      head_ = (head_ + 1) % lengths_.size();
      --count_;
      ++taken;
      fill();
    }
    return taken;
  }

  /// The datagrams that passed the filter and were still not the channel's (a foreign framing).
  std::uint64_t discarded() const noexcept { return discarded_; }
  /// recvmmsg failures other than "nothing waiting".
  std::uint64_t read_errors() const noexcept { return read_errors_; }

 private:
  /// Moves what the kernel holds into the free slots.
  void fill() noexcept;
  std::optional<Message> parse(std::size_t slot) noexcept;

  std::string channel_;
  UdpSocket socket_;
  std::vector<std::uint8_t> buffers_;  // one kSlot-byte slot per queue entry
  std::vector<std::size_t> lengths_;   // per slot: the datagram's size (may exceed kSlot: cut)
  std::size_t head_ = 0, count_ = 0;   // the queue: slots head_ .. head_ + count_ - 1 (mod size)
  std::uint64_t discarded_ = 0;
  std::uint64_t read_errors_ = 0;
};

}  // namespace dualpose::service
