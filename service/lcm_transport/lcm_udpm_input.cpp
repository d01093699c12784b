#include "lcm_transport/lcm_udpm_input.hpp"

#include <arpa/inet.h>
#include <linux/filter.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>

namespace dualpose::service {

namespace {

// LCM's UDP framing (liblcm lcm_udpm.c, lcm2_header_short_t / lcm2_header_long_t), big-endian.
constexpr std::uint32_t kMagicShort = 0x4c433032;  // "LC02"
constexpr std::uint32_t kMagicLong = 0x4c433033;   // "LC03"
constexpr std::size_t kShortHeader = 8;            // magic, seqno
constexpr std::size_t kLongHeader = 20;  // magic, seqno, msg_size, fragment_offset, fragment_no (u16), count (u16)
constexpr std::size_t kFragmentNoOffset = 16;
constexpr std::size_t kMaxChannel = 63;  // LCM_MAX_CHANNEL_NAME_LENGTH

// A socket filter sees a UDP datagram from its UDP header on.
constexpr std::uint32_t kUdpHeader = 8;

constexpr std::size_t kBatch = 64;  // datagrams a recvmmsg call

std::uint32_t be32(const std::uint8_t* p) noexcept {
  return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 | p[3];
}

/// A classic BPF program that accepts a short message on `channel`, or the first fragment of a long
/// one on it, and drops every other datagram in the kernel (a load past the end drops, too).
std::vector<sock_filter> channel_filter(std::string_view channel) {
  std::vector<sock_filter> prog;
  std::vector<std::size_t> to_drop;  // jumps whose false branch is the final "drop"
  auto jump_if_not = [&](std::uint32_t k) {
    to_drop.push_back(prog.size());
    prog.push_back(BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, k, 0, 0));
  };
  // The channel and its NUL at `offset` (from the UDP header), compared 4, 2, then 1 byte a load.
  auto compare_channel = [&](std::uint32_t offset) {
    std::string text(channel);
    text.push_back('\0');
    std::size_t i = 0;
    while (i < text.size()) {
      const std::size_t left = text.size() - i;
      const std::size_t width = left >= 4 ? 4 : left >= 2 ? 2 : 1;
      std::uint32_t k = 0;
      for (std::size_t j = 0; j < width; ++j) k = k << 8 | static_cast<std::uint8_t>(text[i + j]);
      const std::uint16_t size = width == 4 ? BPF_W : width == 2 ? BPF_H : BPF_B;
      prog.push_back(BPF_STMT(BPF_LD | size | BPF_ABS, offset + static_cast<std::uint32_t>(i)));
      jump_if_not(k);
      i += width;
    }
    prog.push_back(BPF_STMT(BPF_RET | BPF_K, 0xffffffffu));  // accept, whole
  };
  prog.push_back(BPF_STMT(BPF_LD | BPF_W | BPF_ABS, kUdpHeader));  // the magic
  const std::size_t is_short = prog.size();
  prog.push_back(BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, kMagicShort, 0, 0));  // false: to the long check
  compare_channel(kUdpHeader + kShortHeader);
  const std::size_t long_check = prog.size();
  prog[is_short].jf = static_cast<std::uint8_t>(long_check - is_short - 1);
  jump_if_not(kMagicLong);
  prog.push_back(BPF_STMT(BPF_LD | BPF_H | BPF_ABS, kUdpHeader + kFragmentNoOffset));
  jump_if_not(0);  // only the first fragment names the channel
  compare_channel(kUdpHeader + kLongHeader);
  const std::size_t drop = prog.size();
  prog.push_back(BPF_STMT(BPF_RET | BPF_K, 0));
  for (const std::size_t j : to_drop) {
    if (drop - j - 1 > 255) throw std::invalid_argument("lcm: channel name too long for the socket filter");
    prog[j].jf = static_cast<std::uint8_t>(drop - j - 1);
  }
  return prog;
}

[[noreturn]] void fail(const std::string& what, const UdpmEndpoint& e) {
  const int err = errno;
  char group[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &e.group, group, sizeof(group));
  throw std::runtime_error("lcm: udpm " + std::string(group) + ":" + std::to_string(e.port) + ": " + what + ": " +
                           std::strerror(err));
}

bool parse_int(std::string_view s, int& out) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}

}  // namespace

std::optional<UdpmEndpoint> parse_udpm_url(std::string_view url) {
  constexpr std::string_view kScheme = "udpm://";
  if (url.substr(0, kScheme.size()) != kScheme) return std::nullopt;
  url.remove_prefix(kScheme.size());
  const std::size_t q = url.find('?');
  std::string_view network = url.substr(0, q);
  std::string_view query = q == std::string_view::npos ? std::string_view{} : url.substr(q + 1);
  if (network.empty()) network = "239.255.76.67:7667";  // liblcm's default
  UdpmEndpoint e;
  const std::size_t colon = network.find(':');
  const std::string address(network.substr(0, colon));
  if (::inet_pton(AF_INET, address.c_str(), &e.group) != 1) return std::nullopt;
  int port = 7667;
  if (colon != std::string_view::npos && !parse_int(network.substr(colon + 1), port)) return std::nullopt;
  if (port <= 0 || port > 65535) return std::nullopt;
  e.port = static_cast<std::uint16_t>(port);
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    const std::size_t eq = pair.find('=');
    if (eq == std::string_view::npos) return std::nullopt;
    const std::string_view key = pair.substr(0, eq), value = pair.substr(eq + 1);
    if (key == "recv_buf_size") {
      if (!parse_int(value, e.recv_buf_size) || e.recv_buf_size < 0) return std::nullopt;
    } else if (key != "ttl") {  // the sending side's, liblcm's business
      return std::nullopt;
    }
  }
  return e;
}

UdpmChannelInput::UdpmChannelInput(const UdpmEndpoint& e, std::string_view channel, std::size_t queue)
    : channel_(channel), buffers_(std::max<std::size_t>(queue, 1) * kSlot), lengths_(std::max<std::size_t>(queue, 1)) {
  if (channel.empty() || channel.size() > kMaxChannel)
    throw std::invalid_argument("lcm: bad channel name '" + std::string(channel) + "'");
  std::vector<sock_filter> prog = channel_filter(channel);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) fail("socket", e);
  try {
    const int one = 1;
    // Filter first: nothing of another channel is queued even between bind and attach.
    const sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};
    if (::setsockopt(fd_, SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof(fprog)) < 0) fail("SO_ATTACH_FILTER", e);
    // As liblcm: other receivers on this host share the port.
    if (::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) < 0) fail("SO_REUSEADDR", e);
    if (e.recv_buf_size > 0 && ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &e.recv_buf_size, sizeof(e.recv_buf_size)) < 0)
      fail("SO_RCVBUF", e);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_ANY);
    addr.sin_port = htons(e.port);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) < 0) fail("bind", e);
    ip_mreq mreq{};
    mreq.imr_multiaddr = e.group;
    mreq.imr_interface.s_addr = htonl(INADDR_ANY);
    if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) < 0)
      fail("IP_ADD_MEMBERSHIP (is there a multicast route?)", e);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

UdpmChannelInput::~UdpmChannelInput() { ::close(fd_); }

void UdpmChannelInput::fill() noexcept {
  const std::size_t size = lengths_.size();
  while (count_ < size) {
    const std::size_t tail = (head_ + count_) % size;
    // Free slots from the tail on, without wrapping: one recvmmsg fills them in order.
    const std::size_t n = std::min({size - count_, size - tail, kBatch});
    mmsghdr msgs[kBatch];
    iovec iov[kBatch];
    for (std::size_t i = 0; i < n; ++i) {
      iov[i] = {buffers_.data() + (tail + i) * kSlot, kSlot};
      msgs[i] = {};
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    const int r = ::recvmmsg(fd_, msgs, static_cast<unsigned>(n), MSG_DONTWAIT | MSG_TRUNC, nullptr);
    if (r < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++read_errors_;
      return;
    }
    for (int i = 0; i < r; ++i) lengths_[tail + static_cast<std::size_t>(i)] = msgs[i].msg_len;  // MSG_TRUNC: real size
    count_ += static_cast<std::size_t>(r);
    if (static_cast<std::size_t>(r) < n) return;  // the kernel holds no more
  }
}

std::optional<UdpmChannelInput::Message> UdpmChannelInput::parse(std::size_t slot) noexcept {
  const std::uint8_t* p = buffers_.data() + slot * kSlot;
  const std::size_t size = lengths_[slot];
  const std::size_t kept = size < kSlot ? size : kSlot;
  const std::uint32_t magic = kept >= 4 ? be32(p) : 0;
  const std::size_t header = magic == kMagicShort ? kShortHeader : magic == kMagicLong ? kLongHeader : 0;
  const std::size_t name_end = header + channel_.size();
  // The filter checked this already; the socket may have queued datagrams before it was attached.
  if (header == 0 || kept <= name_end || std::memcmp(p + header, channel_.data(), channel_.size()) != 0 ||
      p[name_end] != 0) {
    ++discarded_;
    return std::nullopt;
  }
  return Message{std::span<const std::uint8_t>(p + name_end + 1, kept - name_end - 1),
                 magic == kMagicLong || size > kSlot};
}

}  // namespace dualpose::service
