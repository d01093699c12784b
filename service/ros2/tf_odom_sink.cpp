#include "ros2/tf_odom_sink.hpp"

#include "ros2/convert.hpp"
#include "ros2/qos.hpp"

#include <algorithm>

namespace dualpose::service::ros2 {
namespace {

/// Bodies whose missing output is logged one by one; the rest are only counted.
constexpr std::uint64_t kLoggedBodies = 10;

template <class Msg>
void write(dds::Writer<Msg>& writer, const Msg& msg, PublishCount& count) noexcept {
  if (writer.write(msg) < 0) {
    ++count.failed;
    return;
  }
  ++count.written;
  dds_write_flush(writer.handle());  // the DDS sink may have turned write batching on
}

}  // namespace

TfOdomSink::TfOdomSink(const dds::Participant& participant, SinkOptions options, std::shared_ptr<spdlog::logger> log)
    : participant_(participant),
      options_(std::move(options)),
      names_(options_.ns),
      log_(std::move(log)),
      tf_(participant, wire::ros2::TopicNames::tf(), default_qos()) {
  tf_message_.transforms._maximum = 1;
  tf_message_.transforms._length = 1;
  tf_message_.transforms._buffer = &transform_;
  tf_message_.transforms._release = false;
}

TfOdomSink::BodyOutputs TfOdomSink::make_outputs(std::string_view body) {
  BodyOutputs out;
  const char* tf_error = body == options_.world_frame ? "is the world frame" : wire::ros2::frame_id_error(body);
  out.tf = tf_error == nullptr;
  if (!out.tf && counters_.bodies_without_tf.fetch_add(1, std::memory_order_relaxed) < kLoggedBodies)
    log_->warn("ros2: body \"{}\" gets no transform on /tf: as a tf frame id it {}", body, tf_error);
  const std::string topic = names_.odom(body);
  if (topic.empty()) {
    if (counters_.bodies_without_odom.fetch_add(1, std::memory_order_relaxed) < kLoggedBodies)
      log_->warn("ros2: body \"{}\" gets no odometry topic: in a ROS 2 topic name it {}", body,
                 wire::ros2::topic_path_error(body) ? wire::ros2::topic_path_error(body) : "makes the name too long");
    return out;
  }
  if (odom_writers_ >= options_.max_odom_bodies) {
    if (counters_.bodies_over_odom_cap.fetch_add(1, std::memory_order_relaxed) < kLoggedBodies)
      log_->warn("ros2: body \"{}\" gets no odometry topic: {} bodies have one (ros2.max_odom_bodies)", body,
                 options_.max_odom_bodies);
    return out;
  }
  out.odom.emplace(participant_, topic, default_qos());
  ++odom_writers_;
  return out;
}

TfOdomSink::BodyOutputs* TfOdomSink::outputs_of(std::string_view body) noexcept {
  if (const auto it = bodies_.find(body); it != bodies_.end()) return &it->second;
  try {
    return &bodies_.emplace(std::string(body), make_outputs(body)).first->second;
  } catch (const std::exception& e) {
    try {
      log_->error("ros2: no outputs for body \"{}\": {}", body, e.what());
    } catch (...) {
    }
    return nullptr;  // tried again at its next pose
  }
}

PublishCount TfOdomSink::publish(const PoseUpdate& u) noexcept {
  PublishCount count;
  BodyOutputs* outputs = outputs_of(u.body.view());
  if (outputs == nullptr) {
    ++count.failed;
    return count;
  }
  const bool tf = outputs->tf && tf_.matched() > 0;
  const bool odom = outputs->odom && outputs->odom->matched() > 0 && u.twist != nullptr;
  if (!tf && !odom) return count;
  Time stamp;
  if (!to_ros_time(u.stamp_ns, stamp)) {
    counters_.stamps_out_of_range.fetch_add(1, std::memory_order_relaxed);
    count.failed += static_cast<std::uint32_t>(tf) + static_cast<std::uint32_t>(odom);
    return count;
  }
  const char* world = options_.world_frame.c_str();
  if (tf) {
    fill(transform_, stamp, world, u.body.data, u.pose);
    write(tf_, tf_message_, count);
  }
  if (odom) {
    fill(odometry_, stamp, world, u.body.data, u.pose, body_twist(u.pose, *u.twist, u.frame));
    write(*outputs->odom, odometry_, count);
  }
  return count;
}

void TfOdomSink::forget(const BodyName& body, Leave how) noexcept {
  (void)how;
  const auto it = bodies_.find(body.view());
  if (it == bodies_.end()) return;
  if (it->second.odom) --odom_writers_;
  bodies_.erase(it);
}

void TfOdomSink::wait_for_acks(std::chrono::nanoseconds timeout) noexcept {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const auto wait = [&](dds_entity_t writer) {
    const auto left =
        std::max(deadline - std::chrono::steady_clock::now(), std::chrono::steady_clock::duration::zero());
    (void)dds_wait_for_acks(writer, std::chrono::duration_cast<std::chrono::nanoseconds>(left).count());
  };
  wait(tf_.handle());
  for (const auto& [name, outputs] : bodies_)
    if (outputs.odom) wait(outputs.odom->handle());
}

void TfOdomSink::add_counters(Counters& counters) const {
  counters.add("ros2_bodies_without_tf", counters_.bodies_without_tf);
  counters.add("ros2_bodies_without_odom", counters_.bodies_without_odom);
  counters.add("ros2_bodies_over_odom_cap", counters_.bodies_over_odom_cap);
  counters.add("ros2_stamps_out_of_range", counters_.stamps_out_of_range);
}

}  // namespace dualpose::service::ros2
