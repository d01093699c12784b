#pragma once
// The LCM bridge's pose output on udpm:// in batches. liblcm's lcm_publish sends each message
// with a sendmsg of its own under its transmit lock: a twist's six pose messages are six
// syscalls. The sender here frames each message exactly as liblcm frames a short one (LCM's UDP
// multicast protocol, liblcm's lcm_udpm.c: magic "LC02", a sequence number of its own, the
// NUL-terminated channel, the payload) into a queue, and sends the queue with one sendmmsg: what
// one drain of the bridge's ring makes leaves in one call (or one per kBatch datagrams). Its socket
// is set up as liblcm's send socket: the URL's TTL, multicast loopback on, the group joined, no
// IP_MULTICAST_IF (liblcm has no interface option: the route to the group picks it), the group
// and port as destination. liblcm fragments ("LC03") only a message longer than 65 499 bytes on
// Linux; a slot here holds the longest dualpose message many times over, so nothing fragments.
#include "lcm_transport/udpm_endpoint.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <sys/socket.h>

namespace dualpose::service {

/// What the sender sent since the last take: datagrams the kernel took, and those it refused
/// (each is a lost message).
struct SendCount {
  std::uint64_t sent = 0;
  std::uint64_t failed = 0;
};

/// Short LCM messages to one udpm group, queued and sent with one sendmmsg per batch. One thread.
class UdpmBatchSender {
 public:
  static constexpr std::size_t kSlot = 512;  ///< bytes of one datagram: header, channel, NUL, payload
  static constexpr std::size_t kBatch = 64;  ///< datagrams a sendmmsg
  /// The longest payload a message on a channel of the longest name can carry here.
  static constexpr std::size_t kMaxPayload = kSlot - udpm_wire::kShortHeader - udpm_wire::kMaxChannel - 1;
  static_assert(kSlot <= udpm_wire::kMaxShortPayload, "a slot must be one LC02 datagram to liblcm");

  /// Opens the send socket; throws std::runtime_error naming the group and the failing call.
  explicit UdpmBatchSender(const UdpmEndpoint& endpoint);

  /// Frames `payload` on `channel` into the queue, sending the queue first when it is full. False,
  /// nothing queued, when the channel name or the message is too long (the caller counts it).
  bool add(std::string_view channel, std::span<const std::uint8_t> payload) noexcept;
  /// Sends every queued datagram, in order (blocking while the socket's buffer is full, as
  /// liblcm's send does).
  void flush() noexcept;
  /// What was sent and refused since the last take(), queued messages not included.
  SendCount take() noexcept;
  /// errno of the last refused datagram (0: none yet).
  int last_error() const noexcept { return last_error_; }
  bool empty() const noexcept { return count_ == 0; }

 private:
  UdpSocket socket_;
  sockaddr_in destination_{};
  std::uint32_t seqno_ = 0;          // per message, as liblcm's msg_seqno (receivers key fragments on it)
  std::vector<std::uint8_t> slots_;  // kBatch slots of kSlot bytes
  std::array<iovec, kBatch> iov_{};
  std::array<mmsghdr, kBatch> msgs_{};
  std::size_t count_ = 0;
  SendCount done_{};
  int last_error_ = 0;
};

}  // namespace dualpose::service
