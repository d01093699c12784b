#include "foxglove/protocol.hpp"

#include <nlohmann/json.hpp>

#include <limits>

namespace dualpose::service::foxglove {
namespace {

using Json = nlohmann::ordered_json;

std::uint32_t read_id(const Json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_unsigned() ||
      it->get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max())
    throw ProtocolError(std::string("\"") + key + "\" must be an integer in 0..2^32-1");
  return it->get<std::uint32_t>();
}

const Json& read_array(const Json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_array()) throw ProtocolError(std::string("\"") + key + "\" must be an array");
  return *it;
}

}  // namespace

std::string server_info(std::string_view name, std::string_view session_id) {
  return Json{{"op", "serverInfo"},
              {"name", name},
              {"capabilities", Json::array()},
              {"metadata", Json::object()},
              {"sessionId", session_id}}
      .dump();
}

std::string advertise(std::span<const std::pair<std::uint32_t, const ChannelSpec*>> channels) {
  Json list = Json::array();
  for (const auto& [id, spec] : channels)
    list.push_back(Json{{"id", id},
                        {"topic", spec->topic},
                        {"encoding", spec->encoding},
                        {"schemaName", spec->schema_name},
                        {"schema", spec->schema},
                        {"schemaEncoding", spec->schema_encoding}});
  return Json{{"op", "advertise"}, {"channels", std::move(list)}}.dump();
}

std::string unadvertise(std::span<const std::uint32_t> channel_ids) {
  return Json{{"op", "unadvertise"},
              {"channelIds", Json(std::vector<std::uint32_t>(channel_ids.begin(), channel_ids.end()))}}
      .dump();
}

std::string status(int level, std::string_view message) {
  return Json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

std::array<std::uint8_t, kMessageDataHeader> message_data_header(std::uint32_t subscription_id,
                                                                 std::uint64_t log_time_ns) noexcept {
  std::array<std::uint8_t, kMessageDataHeader> h{};
  h[0] = 0x01;
  for (int i = 0; i < 4; ++i) h[1 + i] = static_cast<std::uint8_t>(subscription_id >> (8 * i));
  for (int i = 0; i < 8; ++i) h[5 + i] = static_cast<std::uint8_t>(log_time_ns >> (8 * i));
  return h;
}

ClientMessage parse_client_message(std::string_view text) {
  const Json m = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (m.is_discarded()) throw ProtocolError("not JSON");
  if (!m.is_object()) throw ProtocolError("not a JSON object");
  const auto op = m.find("op");
  if (op == m.end() || !op->is_string()) throw ProtocolError("no \"op\" string");
  const std::string name = op->get<std::string>();
  if (name == "subscribe") {
    Subscribe s;
    for (const Json& item : read_array(m, "subscriptions")) {
      if (!item.is_object()) throw ProtocolError("a subscription must be an object");
      s.subscriptions.push_back({read_id(item, "id"), read_id(item, "channelId")});
    }
    return s;
  }
  if (name == "unsubscribe") {
    Unsubscribe u;
    for (const Json& id : read_array(m, "subscriptionIds")) {
      if (!id.is_number_unsigned() || id.get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max())
        throw ProtocolError("subscription ids must be integers in 0..2^32-1");
      u.subscription_ids.push_back(id.get<std::uint32_t>());
    }
    return u;
  }
  return Unsupported{name};
}

}  // namespace dualpose::service::foxglove
