#include "lcm_transport/lcm_udpm_input.hpp"

#include <arpa/inet.h>
#include <linux/filter.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace dualpose::service {

namespace {

using udpm_wire::kFragmentNoOffset;
using udpm_wire::kLongHeader;
using udpm_wire::kMagicLong;
using udpm_wire::kMagicShort;
using udpm_wire::kMaxChannel;
using udpm_wire::kShortHeader;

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

}  // namespace

UdpmChannelInput::UdpmChannelInput(const UdpmEndpoint& e, std::string_view channel, std::size_t queue)
    : channel_(channel),
      socket_(e, SOCK_NONBLOCK, "receive"),
      buffers_(std::max<std::size_t>(queue, 1) * kSlot),
      lengths_(std::max<std::size_t>(queue, 1)) {
  if (channel.empty() || channel.size() > kMaxChannel)
    throw std::invalid_argument("lcm: bad channel name '" + std::string(channel) + "'");
  std::vector<sock_filter> prog = channel_filter(channel);
  // Filter first: nothing of another channel is queued even between bind and attach.
  const sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};
  if (::setsockopt(socket_.fd(), SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof(fprog)) < 0)
    throw_udpm_error("SO_ATTACH_FILTER", e);
  // As liblcm: other receivers on this host share the port.
  socket_.set(SOL_SOCKET, SO_REUSEADDR, 1, "SO_REUSEADDR");
  if (e.recv_buf_size > 0) socket_.set(SOL_SOCKET, SO_RCVBUF, e.recv_buf_size, "SO_RCVBUF");
  socket_.bind_port();
  socket_.join_group();
}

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
    const int r = ::recvmmsg(socket_.fd(), msgs, static_cast<unsigned>(n), MSG_DONTWAIT | MSG_TRUNC, nullptr);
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
