#include "lcm_transport/lcm_udpm_output.hpp"

#include <arpa/inet.h>

#include <cerrno>
#include <cstring>

namespace dualpose::service {

namespace {

void put_be32(std::uint8_t* p, std::uint32_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

}  // namespace

UdpmBatchSender::UdpmBatchSender(const UdpmEndpoint& e) : socket_(e, 0, "send"), slots_(kSlot * kBatch) {
  // As liblcm's send socket: the URL's TTL (0 keeps the datagrams on this host), loopback on so
  // that the readers on this host get them, and the group joined.
  socket_.set(IPPROTO_IP, IP_MULTICAST_TTL, e.ttl, "IP_MULTICAST_TTL");
  socket_.set(IPPROTO_IP, IP_MULTICAST_LOOP, 1, "IP_MULTICAST_LOOP");
  socket_.join_group();
  destination_.sin_family = AF_INET;
  destination_.sin_addr = e.group;
  destination_.sin_port = htons(e.port);
  // The headers point at fixed slots: a flush only sets the lengths.
  for (std::size_t i = 0; i < kBatch; ++i) {
    iov_[i].iov_base = slots_.data() + i * kSlot;
    msgs_[i].msg_hdr.msg_name = &destination_;
    msgs_[i].msg_hdr.msg_namelen = sizeof(destination_);
    msgs_[i].msg_hdr.msg_iov = &iov_[i];
    msgs_[i].msg_hdr.msg_iovlen = 1;
  }
}

bool UdpmBatchSender::add(std::string_view channel, std::span<const std::uint8_t> payload) noexcept {
  if (channel.size() > udpm_wire::kMaxChannel || channel.find('\0') != std::string_view::npos ||
      udpm_wire::kShortHeader + channel.size() + 1 + payload.size() > kSlot)
    return false;
  if (count_ == kBatch) flush();
  std::uint8_t* p = slots_.data() + count_ * kSlot;
  put_be32(p, udpm_wire::kMagicShort);
  put_be32(p + 4, seqno_++);
  p += udpm_wire::kShortHeader;
  std::memcpy(p, channel.data(), channel.size());
  p[channel.size()] = 0;
  std::memcpy(p + channel.size() + 1, payload.data(), payload.size());
  iov_[count_++].iov_len = udpm_wire::kShortHeader + channel.size() + 1 + payload.size();
  return true;
}

void UdpmBatchSender::flush() noexcept {
  std::size_t next = 0;
  while (next < count_) {
    const int r = ::sendmmsg(socket_.fd(), msgs_.data() + next, static_cast<unsigned>(count_ - next), 0);
    if (r > 0) {
      done_.sent += static_cast<std::uint64_t>(r);
      next += static_cast<std::size_t>(r);
    } else if (r < 0 && errno == EINTR) {
      continue;
    } else {
      // sendmmsg reports the error of the first datagram it did not send only when it sent none:
      // that one is refused, the rest still go.
      last_error_ = r < 0 ? errno : EIO;
      ++done_.failed;
      ++next;
    }
  }
  count_ = 0;
}

SendCount UdpmBatchSender::take() noexcept {
  const SendCount out = done_;
  done_ = {};
  return out;
}

}  // namespace dualpose::service
