#include "lcm_transport/udpm_endpoint.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>

namespace dualpose::service {

namespace {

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
  // liblcm leaves the port of "udpm://<group>" at 0 (its parameters start zeroed): not a port
  // anyone can meet it on, and not one to guess at.
  if (colon == std::string_view::npos) return std::nullopt;
  const std::string address(network.substr(0, colon));
  if (::inet_pton(AF_INET, address.c_str(), &e.group) != 1) return std::nullopt;
  int port = 0;
  if (!parse_int(network.substr(colon + 1), port) || port <= 0 || port > 65535) return std::nullopt;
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
    } else if (key == "ttl") {
      // liblcm keeps the TTL in a uint8_t: a value outside 0..255 would wrap there.
      if (!parse_int(value, e.ttl) || e.ttl < 0 || e.ttl > 255) return std::nullopt;
    } else {
      return std::nullopt;
    }
  }
  return e;
}

void throw_udpm_error(const std::string& what, const UdpmEndpoint& e) {
  const int err = errno;
  char group[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &e.group, group, sizeof(group));
  throw std::runtime_error("lcm: udpm " + std::string(group) + ":" + std::to_string(e.port) + ": " + what + ": " +
                           std::strerror(err));
}

UdpSocket::UdpSocket(const UdpmEndpoint& endpoint, int extra_flags, const char* role) : endpoint_(endpoint) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | extra_flags, 0);
  if (fd_ < 0) throw_udpm_error(std::string("socket (") + role + ")", endpoint_);
}

UdpSocket::~UdpSocket() { ::close(fd_); }

void UdpSocket::set(int level, int option, int value, const char* what) const {
  if (::setsockopt(fd_, level, option, &value, sizeof(value)) < 0) throw_udpm_error(what, endpoint_);
}

void UdpSocket::bind_port() const {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(endpoint_.port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) < 0) throw_udpm_error("bind", endpoint_);
}

void UdpSocket::join_group() const {
  ip_mreq mreq{};
  mreq.imr_multiaddr = endpoint_.group;
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) < 0)
    throw_udpm_error("IP_ADD_MEMBERSHIP (is there a multicast route?)", endpoint_);
}

}  // namespace dualpose::service
