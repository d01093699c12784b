#pragma once
// What the bridge's own udpm sockets (lcm_udpm_input.hpp, lcm_udpm_output.hpp) share: the group,
// port and options of a udpm:// URL read as liblcm reads them, the socket's owner, the group
// membership, and LCM's UDP multicast framing (liblcm's lcm_udpm.c and udpm_util.h:
// lcm2_header_short_t, lcm2_header_long_t), big-endian.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <netinet/in.h>

namespace dualpose::service {

/// What a udpm:// URL says: group, port, receive buffer, multicast TTL (liblcm's defaults for what
/// it omits).
struct UdpmEndpoint {
  in_addr group{};
  std::uint16_t port = 0;  ///< host order
  int recv_buf_size = 0;   ///< SO_RCVBUF to ask for; 0 keeps the kernel's
  int ttl = 0;             ///< IP_MULTICAST_TTL of what is sent (liblcm's default 0: this host only)
};

/// The endpoint of a udpm:// URL liblcm accepts; nullopt for any other provider, or for a URL this
/// parser does not read the way liblcm does (the bridge then lets liblcm receive and send).
std::optional<UdpmEndpoint> parse_udpm_url(std::string_view url);

/// Throws std::runtime_error("lcm: udpm <group>:<port>: <what>: <strerror(errno)>").
[[noreturn]] void throw_udpm_error(const std::string& what, const UdpmEndpoint& endpoint);

/// One UDP socket, closed with its owner. Setup errors throw through throw_udpm_error.
class UdpSocket {
 public:
  /// socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | extra_flags); `role` names it in the error.
  UdpSocket(const UdpmEndpoint& endpoint, int extra_flags, const char* role);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  int fd() const noexcept { return fd_; }
  /// setsockopt of one int; `what` names the option in the error.
  void set(int level, int option, int value, const char* what) const;
  /// Binds to the endpoint's port on every address, as liblcm's receive socket: what any socket
  /// bound so gets of the group is every datagram sent to it.
  void bind_port() const;
  /// Joins the endpoint's group on the default interface, as liblcm joins with both its sockets.
  void join_group() const;

 private:
  UdpmEndpoint endpoint_;
  int fd_ = -1;
};

namespace udpm_wire {
inline constexpr std::uint32_t kMagicShort = 0x4c433032;  // "LC02": a whole message in one datagram
inline constexpr std::uint32_t kMagicLong = 0x4c433033;   // "LC03": one fragment of a long message
inline constexpr std::size_t kShortHeader = 8;            // magic, seqno
inline constexpr std::size_t kLongHeader =
    20;  // magic, seqno, msg_size, fragment_offset, fragment_no (u16), count (u16)
inline constexpr std::size_t kFragmentNoOffset = 16;
inline constexpr std::size_t kMaxChannel = 63;  // LCM_MAX_CHANNEL_NAME_LENGTH
/// LCM_SHORT_MESSAGE_MAX_SIZE off Apple: channel, NUL and payload of the largest "LC02" datagram;
/// liblcm fragments only what is longer.
inline constexpr std::size_t kMaxShortPayload = 65499;
}  // namespace udpm_wire

}  // namespace dualpose::service
