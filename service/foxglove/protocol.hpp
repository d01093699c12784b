#pragma once
// The foxglove.websocket.v1 messages dualposed sends and reads (the public spec of
// foxglove/ws-protocol, docs/spec.md): serverInfo, advertise, status, Message Data (binary) out;
// subscribe, unsubscribe in. Pure functions, no I/O: the server (server.hpp) moves the bytes.
#include "foxglove/channel.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace dualpose::service::foxglove {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";

/// "serverInfo": no optional capability (no client publishing, parameters, services).
std::string server_info(std::string_view name, std::string_view session_id);
/// "advertise" of (channel id, spec) pairs.
std::string advertise(std::span<const std::pair<std::uint32_t, const ChannelSpec*>> channels);
/// "unadvertise" of channel ids (a body's channels, when the body is gone).
std::string unadvertise(std::span<const std::uint32_t> channel_ids);
/// "status": level 0 info, 1 warning, 2 error.
std::string status(int level, std::string_view message);

/// The 13 bytes before a Message Data payload: opcode 0x01, subscription id (uint32 LE), log time
/// (uint64 LE).
inline constexpr std::size_t kMessageDataHeader = 13;
std::array<std::uint8_t, kMessageDataHeader> message_data_header(std::uint32_t subscription_id,
                                                                 std::uint64_t log_time_ns) noexcept;

/// A client's text message, parsed.
struct Subscribe {
  struct Item {
    std::uint32_t id;  // chosen by the client
    std::uint32_t channel_id;
  };
  std::vector<Item> subscriptions;
};
struct Unsubscribe {
  std::vector<std::uint32_t> subscription_ids;
};
/// An op this server does not offer (named, for the status message it answers with).
struct Unsupported {
  std::string op;
};
using ClientMessage = std::variant<Subscribe, Unsubscribe, Unsupported>;

/// Thrown for text that is not a message of the protocol (bad JSON, missing or mistyped fields).
struct ProtocolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
ClientMessage parse_client_message(std::string_view text);

}  // namespace dualpose::service::foxglove
