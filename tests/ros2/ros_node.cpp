#include "ros_node.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

namespace ros2_node {
namespace {

dds_entity_t check(dds_entity_t e, const char* what) {
  if (e < 0) throw std::runtime_error(std::string(what) + ": " + dds_strretcode(e));
  return e;
}

/// ROS 2's default QoS as rmw_cyclonedds sets it (reliable, volatile, liveliness automatic, no
/// autodispose), but keeping every sample, so that the tests lose none to a burst: history is
/// local, it takes no part in matching (a ROS 2 node's default is keep-last 10).
dds_qos_t* ros_qos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_writer_data_lifecycle(q, false);
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  return q;
}

template <class Msg>
std::vector<Received<Msg>> take_all(RawReader& reader) {
  std::vector<Bytes> cdr;
  std::vector<std::shared_ptr<void>> samples;
  reader.take(cdr, samples);
  std::vector<Received<Msg>> out;
  for (std::size_t i = 0; i < cdr.size(); ++i)
    out.push_back({std::move(cdr[i]), std::static_pointer_cast<Msg>(samples[i])});
  return out;
}

bool poll_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

RawReader::RawReader(dds_entity_t participant, const dds_topic_descriptor_t* type, const std::string& topic)
    : type_(type) {
  topic_ = check(dds_create_topic(participant, type, topic.c_str(), nullptr, nullptr), "dds_create_topic");
  dds_qos_t* q = ros_qos();
  reader_ = check(dds_create_reader(participant, topic_, q, nullptr), "dds_create_reader");
  dds_delete_qos(q);
  waitset_ = check(dds_create_waitset(participant), "dds_create_waitset");
  condition_ = check(dds_create_readcondition(reader_, DDS_ANY_STATE), "dds_create_readcondition");
  check(dds_waitset_attach(waitset_, condition_, 0), "dds_waitset_attach");
}

RawReader::~RawReader() {
  dds_delete(waitset_);
  dds_delete(reader_);
  dds_delete(topic_);
}

std::size_t RawReader::take(std::vector<Bytes>& cdr, std::vector<std::shared_ptr<void>>& samples) {
  std::size_t total = 0;
  for (;;) {
    struct ddsi_serdata* data[16] = {};
    dds_sample_info_t info[16];
    const dds_return_t n = dds_takecdr(reader_, data, 16, info, DDS_ANY_STATE);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (info[i].valid_data) {
        Bytes bytes(ddsi_serdata_size(data[i]));
        ddsi_serdata_to_ser(data[i], 0, bytes.size(), bytes.data());
        void* sample = dds_alloc(type_->m_size);
        const dds_topic_descriptor_t* type = type_;
        std::shared_ptr<void> owned(sample, [type](void* p) { dds_sample_free(p, type, DDS_FREE_ALL); });
        if (!ddsi_serdata_to_sample(data[i], sample, nullptr, nullptr))
          throw std::runtime_error("ddsi_serdata_to_sample failed");
        cdr.push_back(std::move(bytes));
        samples.push_back(std::move(owned));
        ++total;
      }
      ddsi_serdata_unref(data[i]);
    }
    if (n < 16) break;
  }
  return total;
}

bool RawReader::wait_for_writer(std::chrono::milliseconds timeout) const {
  return poll_until(
      [this] {
        dds_subscription_matched_status_t s;
        return dds_get_subscription_matched_status(reader_, &s) == DDS_RETCODE_OK && s.current_count > 0;
      },
      timeout);
}

bool RawReader::wait_for_data(std::chrono::milliseconds timeout) const {
  return dds_waitset_wait(waitset_, nullptr, 0, DDS_MSECS(timeout.count())) > 0;
}

Node::Node(dds_domainid_t domain, const std::string& ns, OwnTwists own) : ns_(ns) {
  participant_ = check(dds_create_participant(domain, nullptr, nullptr), "dds_create_participant");
  twist_topic_ = check(dds_create_topic(participant_, &geometry_msgs_msg_dds__TwistStamped__desc,
                                        ("rt/" + ns + "/twist").c_str(), nullptr, nullptr),
                       "dds_create_topic");
  dds_qos_t* q = ros_qos();
  twist_writer_ = check(dds_create_writer(participant_, twist_topic_, q, nullptr), "dds_create_writer");
  dds_delete_qos(q);
  if (own == OwnTwists::read_back)
    own_twists_ =
        std::make_unique<RawReader>(participant_, &geometry_msgs_msg_dds__TwistStamped__desc, "rt/" + ns + "/twist");
  tf_ = std::make_unique<RawReader>(participant_, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf");
}

Node::~Node() {
  if (type_probe_ != nullptr) ddsi_serdata_unref(type_probe_);
  odometry_.clear();
  own_twists_.reset();
  tf_.reset();
  dds_delete(participant_);
}

bool Node::wait_for_service(std::chrono::milliseconds timeout) const {
  const bool matched = poll_until(
      [this] {
        dds_publication_matched_status_t s;
        // dualposed's subscription, and our own loop-back reader's if there is one.
        const std::int32_t readers = own_twists_ ? 2 : 1;
        return dds_get_publication_matched_status(twist_writer_, &s) == DDS_RETCODE_OK && s.current_count >= readers;
      },
      timeout);
  return matched && tf_->wait_for_writer(timeout);
}

bool Node::send(const char* frame_id, std::int32_t sec, std::uint32_t nanosec, const double linear[3],
                const double angular[3]) {
  geometry_msgs_msg_dds__TwistStamped_ msg{};
  msg.header.stamp.sec = sec;
  msg.header.stamp.nanosec = nanosec;
  msg.header.frame_id = const_cast<char*>(frame_id);
  msg.twist.linear = {linear[0], linear[1], linear[2]};
  msg.twist.angular = {angular[0], angular[1], angular[2]};
  return dds_write(twist_writer_, &msg) == DDS_RETCODE_OK;
}

std::vector<Received<geometry_msgs_msg_dds__TwistStamped_>> Node::take_own_twists() {
  if (!own_twists_) throw std::logic_error("take_own_twists on a node made with OwnTwists::not_read");
  std::vector<Bytes> cdr;
  std::vector<std::shared_ptr<void>> samples;
  // Keep one serdata of the topic for send_cdr: Cyclone needs the topic's type object to wrap bytes.
  if (type_probe_ == nullptr) {
    struct ddsi_serdata* data[1] = {};
    dds_sample_info_t info[1];
    if (dds_readcdr(own_twists_->reader(), data, 1, info, DDS_ANY_STATE) == 1) type_probe_ = data[0];
  }
  own_twists_->take(cdr, samples);
  std::vector<Received<geometry_msgs_msg_dds__TwistStamped_>> out;
  for (std::size_t i = 0; i < cdr.size(); ++i)
    out.push_back({std::move(cdr[i]), std::static_pointer_cast<geometry_msgs_msg_dds__TwistStamped_>(samples[i])});
  return out;
}

bool Node::send_cdr(const Bytes& cdr) {
  if (type_probe_ == nullptr) throw std::logic_error("send_cdr before any own twist was taken back");
  ddsrt_iovec_t iov;
  iov.iov_base = const_cast<std::uint8_t*>(cdr.data());
  iov.iov_len = static_cast<ddsrt_iov_len_t>(cdr.size());
  struct ddsi_serdata* data = ddsi_serdata_from_ser_iov(type_probe_->type, SDK_DATA, 1, &iov, cdr.size());
  if (data == nullptr) return false;
  return dds_writecdr(twist_writer_, data) == DDS_RETCODE_OK;  // consumes the reference
}

std::vector<Received<tf2_msgs_msg_dds__TFMessage_>> Node::take_tf() {
  return take_all<tf2_msgs_msg_dds__TFMessage_>(*tf_);
}

bool Node::wait_for_tf(std::chrono::milliseconds timeout) const { return tf_->wait_for_data(timeout); }

bool Node::subscribe_odometry(const std::string& body, std::chrono::milliseconds timeout) {
  for (auto& [name, reader] : odometry_)
    if (name == body) return reader->wait_for_writer(timeout);
  odometry_.emplace_back(body, std::make_unique<RawReader>(participant_, &nav_msgs_msg_dds__Odometry__desc,
                                                           "rt/" + ns_ + "/" + body + "/odom"));
  return odometry_.back().second->wait_for_writer(timeout);
}

std::vector<Received<nav_msgs_msg_dds__Odometry_>> Node::take_odometry(const std::string& body) {
  for (auto& [name, reader] : odometry_)
    if (name == body) return take_all<nav_msgs_msg_dds__Odometry_>(*reader);
  return {};
}

std::vector<Endpoint> Node::endpoints(dds_entity_t builtin_topic) const {
  std::vector<Endpoint> out;
  const dds_entity_t reader = dds_create_reader(participant_, builtin_topic, nullptr, nullptr);
  if (reader < 0) return out;
  dds_guid_t own{};
  dds_get_guid(participant_, &own);
  void* samples[64] = {};
  dds_sample_info_t info[64];
  const dds_return_t n = dds_read(reader, samples, info, 64, 64);
  for (dds_return_t i = 0; i < n; ++i) {
    if (!info[i].valid_data) continue;
    const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    if (std::memcmp(&e->participant_key, &own, sizeof own) == 0) continue;
    Endpoint ep;
    ep.topic = e->topic_name;
    ep.type = e->type_name;
    dds_reliability_kind_t rk;
    dds_duration_t blocking;
    if (dds_qget_reliability(e->qos, &rk, &blocking)) ep.reliable = rk == DDS_RELIABILITY_RELIABLE;
    dds_durability_kind_t dk;
    if (dds_qget_durability(e->qos, &dk)) ep.transient_local = dk == DDS_DURABILITY_TRANSIENT_LOCAL;
    uint32_t count = 0;
    dds_data_representation_id_t* ids = nullptr;
    if (dds_qget_data_representation(e->qos, &count, &ids)) {
      ep.representations.assign(ids, ids + count);
      dds_free(ids);
    }
    out.push_back(std::move(ep));
  }
  if (n > 0) dds_return_loan(reader, samples, n);
  dds_delete(reader);
  return out;
}

std::vector<Endpoint> Node::publications() const { return endpoints(DDS_BUILTIN_TOPIC_DCPSPUBLICATION); }
std::vector<Endpoint> Node::subscriptions() const { return endpoints(DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION); }

}  // namespace ros2_node
