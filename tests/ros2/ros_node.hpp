#pragma once
/// @file ros2/ros_node.hpp
/// What a ROS 2 Humble node is on the wire, for the tests: built from idl/ros2/ (the ROS 2 message
/// types) and Cyclone DDS's C API only, with no dualpose code, as rmw_cyclonedds sets up its
/// endpoints: ROS 2 topic names under "rt/", the default QoS (reliable, volatile), plain CDR.
/// It publishes geometry_msgs/msg/TwistStamped, subscribes to /tf and odometry (keeping the raw
/// CDR bytes of every message next to the decoded sample) and reads discovery's built-in topics.

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "geometry_msgs.h"
#include "nav_msgs.h"
#include "tf2_msgs.h"

namespace ros2_node {

/// The CDR bytes of one message as it came off (or goes onto) the wire, encapsulation header
/// included.
using Bytes = std::vector<std::uint8_t>;

/// One message received: its raw bytes and Cyclone's decoding of them (owned: freed with it).
template <class Msg>
struct Received {
  Bytes cdr;
  std::shared_ptr<Msg> msg;
};

/// A discovered endpoint (DCPSPublication / DCPSSubscription).
struct Endpoint {
  std::string topic, type;
  bool reliable = false;
  bool transient_local = false;
  std::vector<dds_data_representation_id_t> representations;  ///< as announced (empty: none announced)
};

/// A typed reader of one topic that keeps each sample's CDR (dds_takecdr).
class RawReader {
 public:
  RawReader(dds_entity_t participant, const dds_topic_descriptor_t* type, const std::string& topic);
  ~RawReader();
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;
  /// Takes every sample available: its bytes and its decoding into a fresh `size`-byte sample.
  std::size_t take(std::vector<Bytes>& cdr, std::vector<std::shared_ptr<void>>& samples);
  bool wait_for_writer(std::chrono::milliseconds timeout) const;
  bool wait_for_data(std::chrono::milliseconds timeout) const;
  dds_entity_t reader() const { return reader_; }

 private:
  const dds_topic_descriptor_t* type_;
  dds_entity_t topic_, reader_, waitset_, condition_;
};

class Node {
 public:
  /// Whether the node also reads its own TwistStamped back (take_own_twists, send_cdr): a
  /// subscription to the twist topic, which a node under DDS Security may not be granted.
  enum class OwnTwists { read_back, not_read };
  /// A participant on `domain` with the profile's endpoints under namespace `ns`.
  Node(dds_domainid_t domain, const std::string& ns, OwnTwists own = OwnTwists::read_back);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Waits until the twist publisher and the /tf subscription are matched to dualposed.
  bool wait_for_service(std::chrono::milliseconds timeout) const;

  /// Publishes one TwistStamped (dds_write: Cyclone serializes it).
  bool send(const char* frame_id, std::int32_t sec, std::uint32_t nanosec, const double linear[3],
            const double angular[3]);
  /// Publishes the bytes of one TwistStamped as they are (dds_writecdr), e.g. another serializer's.
  /// Needs one send() first, looped back to this node, for Cyclone's type object of the topic.
  bool send_cdr(const Bytes& cdr);
  /// The TwistStamped messages this node published, as they came back on its own subscription.
  std::vector<Received<geometry_msgs_msg_dds__TwistStamped_>> take_own_twists();

  std::vector<Received<tf2_msgs_msg_dds__TFMessage_>> take_tf();
  /// Subscribes to /<ns>/<body>/odom (once per body); true once a writer is matched.
  bool subscribe_odometry(const std::string& body, std::chrono::milliseconds timeout);
  std::vector<Received<nav_msgs_msg_dds__Odometry_>> take_odometry(const std::string& body);
  /// Waits until /tf has data, or `timeout` passes.
  bool wait_for_tf(std::chrono::milliseconds timeout) const;

  /// Every endpoint of other participants seen by discovery so far.
  std::vector<Endpoint> publications() const;
  std::vector<Endpoint> subscriptions() const;

 private:
  std::vector<Endpoint> endpoints(dds_entity_t builtin_topic) const;

  std::string ns_;
  dds_entity_t participant_;
  dds_entity_t twist_topic_, twist_writer_;
  std::unique_ptr<RawReader> own_twists_, tf_;
  std::vector<std::pair<std::string, std::unique_ptr<RawReader>>> odometry_;
  struct ddsi_serdata* type_probe_ = nullptr;  ///< a taken TwistStamped: its sertype serves send_cdr
};

}  // namespace ros2_node
