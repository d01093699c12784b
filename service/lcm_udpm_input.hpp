#pragma once
// The LCM bridge's twist input on udpm:// without liblcm's receive thread. liblcm reads every
// datagram of the group on a thread of its own and hands each message to the dispatching thread
// through a pipe: one more thread wakeup per twist, plus one for every message anyone sends on the
// group, the bridge's own poses included. This socket joins the group as liblcm's does, and a
// kernel (classic BPF) filter passes it only the datagrams of one channel, so the bridge thread
// sleeps on it directly and wakes for twists alone. The framing is LCM's UDP multicast protocol
// (liblcm's lcm_udpm.c): a short message is magic "LC02", seqno, NUL-terminated channel, payload;
// a long one comes in fragments "LC03" whose first one carries the channel.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <netinet/in.h>

namespace dualpose::service {

/// What a udpm:// URL says about receiving: group, port, receive buffer (liblcm's defaults for
/// what it omits).
struct UdpmEndpoint {
  in_addr group{};
  std::uint16_t port = 0;  ///< host order
  int recv_buf_size = 0;   ///< SO_RCVBUF to ask for; 0 keeps the kernel's
};

/// The endpoint of a udpm:// URL liblcm accepts; nullopt for any other provider, or for a URL this
/// parser does not read the way liblcm does (the bridge then lets liblcm receive).
std::optional<UdpmEndpoint> parse_udpm_url(std::string_view url);

/// One channel's messages from a udpm group, read on the caller's thread.
class UdpmChannelInput {
 public:
  /// One message as it came: a whole short message, or only the start of a larger one (`partial`:
  /// the first fragment of a long message, or a datagram longer than any twist).
  struct Message {
    std::span<const std::uint8_t> bytes;
    bool partial = false;
  };

  /// Opens the socket, attaches the channel filter, binds and joins the group. Throws
  /// std::runtime_error naming the group and the failing call.
  UdpmChannelInput(const UdpmEndpoint& endpoint, std::string_view channel);
  ~UdpmChannelInput();
  UdpmChannelInput(const UdpmChannelInput&) = delete;
  UdpmChannelInput& operator=(const UdpmChannelInput&) = delete;

  /// Readable when a datagram of the channel is waiting (for poll).
  int fd() const noexcept { return fd_; }

  /// Reads the datagrams waiting, without blocking, at most `budget`; calls f(const Message&) for
  /// each that is the channel's. Returns how many datagrams were read (0: none waiting).
  template <class F>
  int receive(int budget, F&& f) {
    int total = 0;
    while (total < budget) {
      const int n = read_batch(budget - total);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i)
        if (const std::optional<Message> m = parse(i)) f(*m);
      total += n;
    }
    return total;
  }

  /// The datagrams that passed the filter and were still not the channel's (a foreign framing).
  std::uint64_t discarded() const noexcept { return discarded_; }
  /// recvmmsg failures other than "nothing waiting".
  std::uint64_t read_errors() const noexcept { return read_errors_; }

 private:
  int read_batch(int max) noexcept;
  std::optional<Message> parse(int i) noexcept;

  std::string channel_;
  int fd_ = -1;
  std::vector<std::uint8_t> buffers_;  // kBatch slots of kSlot bytes
  std::vector<std::size_t> lengths_;   // per slot: the datagram's size (may exceed kSlot: truncated)
  std::uint64_t discarded_ = 0;
  std::uint64_t read_errors_ = 0;
};

}  // namespace dualpose::service
