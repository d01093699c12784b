#pragma once
// One Foxglove channel (foxglove.websocket.v1 "advertise"): what it is called and how it is
// encoded, and the code that turns pose updates or a status into its messages. The server owns the
// channels; each transport module registers its own (the JSON forms and foxglove.FrameTransforms
// here, json_channels.hpp; ROS 2 CDR channels in the ROS 2 profile) with Server::add_channel()
// before Server::start(). A channel of one body (the ROS 2 profile's odometry, a ROS topic per
// body) comes from a BodyChannels factory instead, when the body's first pose reaches the server.
#include "pipeline/pose_ring.hpp"

#include "dualpose.h"  // dualpose_msg_ServiceStatus (idlc)

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dualpose::service::foxglove {

/// The advertised description (spec: "advertise"): e.g. encoding "json" with schemaEncoding
/// "jsonschema" and a JSON Schema, or encoding "cdr" with schemaEncoding "ros2msg" and the
/// concatenated .msg definitions.
struct ChannelSpec {
  std::string topic;
  std::string encoding;
  std::string schema_name;
  std::string schema_encoding;
  std::string schema;
};

/// A message payload (bytes: JSON text or CDR), shared by every client subscribed to the channel.
using Payload = std::shared_ptr<const std::string>;

/// Where a channel puts the messages it makes: (log time in ns, payload) pairs, in order.
class Messages {
 public:
  void add(std::uint64_t log_time_ns, std::string payload) {
    items_.emplace_back(log_time_ns, std::make_shared<const std::string>(std::move(payload)));
  }
  const std::vector<std::pair<std::uint64_t, Payload>>& items() const noexcept { return items_; }
  void clear() noexcept { items_.clear(); }

 private:
  std::vector<std::pair<std::uint64_t, Payload>> items_;
};

/// What a channel publishes from. Called on the server's thread only, and only while at least one
/// client subscribes to the channel; may allocate and throw (the server counts the failure and
/// drops that batch for this channel).
/// What the service reports once a period: its status, and every counter by name.
struct StatusReport {
  dualpose_msg_ServiceStatus status{};
  std::vector<std::pair<std::string, std::uint64_t>> counters;
};

class Channel {
 public:
  enum class Feed { Poses, Status };
  virtual ~Channel() = default;
  virtual const ChannelSpec& spec() const noexcept = 0;
  virtual Feed feed() const noexcept = 0;
  /// Feed::Poses: the pose updates taken from the receive path since the last call, oldest first
  /// (a body may occur more than once).
  virtual void encode(std::span<const PoseRing::Entry> batch, Messages& out) { (void)batch, (void)out; }
  /// Feed::Status: the status the service just published on DDS and its counters by name
  /// (StatusReport), with the server's own counters.
  struct ServerCounters {
    std::uint32_t clients = 0;
    std::uint64_t messages_dropped = 0;  // for clients that did not read fast enough
    std::uint64_t updates_dropped = 0;   // pose updates the server thread did not take in time
  };
  virtual void encode(const StatusReport& status, const ServerCounters& server, Messages& out) {
    (void)status, (void)server, (void)out;
  }
};

/// Makes the channels of one body: advertised to every client when the body's first pose reaches
/// the server, unadvertised when the body is gone (idle expiry). Such a channel's encode() gets
/// only its body's updates. Called on the server's thread; may allocate and throw (the body then
/// has no channel of this factory, counted).
class BodyChannels {
 public:
  virtual ~BodyChannels() = default;
  /// The body's channel, or nullptr when it gets none (a name that cannot be part of a topic name).
  virtual std::unique_ptr<Channel> make(std::string_view body) = 0;
};

}  // namespace dualpose::service::foxglove
