#include "ros2/tf_odom_sink.hpp"

#include "ros2/convert.hpp"
#include "ros2/qos.hpp"

#include <algorithm>
#include <utility>

namespace dualpose::service::ros2 {
namespace {

/// Bodies whose missing output is logged one by one; the rest are only counted.
constexpr std::uint64_t kLoggedBodies = 10;

template <class Msg>
bool write(dds::Writer<Msg>& writer, const Msg& msg, PublishCount& count) noexcept {
  if (writer.write(msg) < 0) {
    ++count.failed;
    return false;
  }
  ++count.written;
  dds_write_flush(writer.handle());  // the DDS sink may have turned write batching on
  return true;
}

}  // namespace

TfOdomSink::TfOdomSink(const dds::Participant& participant, SinkOptions options, std::shared_ptr<spdlog::logger> log,
                       std::function<void()> wake)
    : participant_(participant),
      options_(std::move(options)),
      names_(options_.ns),
      log_(std::move(log)),
      wake_(std::move(wake)),
      tf_(participant, wire::ros2::TopicNames::tf(), default_qos()) {
  tf_message_.transforms._maximum = 1;
  tf_message_.transforms._length = 1;
  tf_message_.transforms._buffer = &transform_;
  tf_message_.transforms._release = false;
  to_decide_.reserve(kDecisionsPerTick);
  deciding_.reserve(kDecisionsPerTick);
}

void TfOdomSink::wake_main_loop() noexcept {
  if (!work_.exchange(true, std::memory_order_acq_rel) && wake_) wake_();
}

void TfOdomSink::ask_for_odom(const BodyName& body, BodyOutputs& outputs) noexcept {
  if (outputs.odom_state != Odom::Undecided || to_decide_.size() == to_decide_.capacity()) return;
  to_decide_.push_back(body);  // within its capacity: no allocation
  outputs.odom_state = Odom::Queued;
  wake_main_loop();
}

TfOdomSink::BodyOutputs* TfOdomSink::outputs_of(const BodyName& body) noexcept {
  const std::string_view name = body.view();
  auto it = bodies_.find(name);
  if (it == bodies_.end()) {
    try {
      it = bodies_.try_emplace(std::string(name)).first;
    } catch (...) {
      return nullptr;  // out of memory: tried again at its next pose
    }
    it->second.tf = name != options_.world_frame && wire::ros2::frame_id_error(name) == nullptr;
  }
  ask_for_odom(body, it->second);
  return &it->second;
}

PublishCount TfOdomSink::publish(const PoseUpdate& u) noexcept {
  PublishCount count;
  BodyOutputs* outputs = nullptr;
  OdomWriter* odom_writer = nullptr;
  {
    const std::lock_guard lock(mutex_);
    outputs = outputs_of(u.body);
    if (outputs != nullptr && outputs->odom_state == Odom::Ready) odom_writer = outputs->odom.get();
  }
  if (outputs == nullptr) {
    ++count.failed;
    return count;
  }
  // The writer stays: only forget() retires it, which the pipeline's lock keeps from running now.
  const bool tf_reader = outputs->tf && tf_.matched() > 0;
  const bool odom_reader = odom_writer != nullptr && odom_writer->matched() > 0 && u.twist != nullptr;
  const bool tf = tf_reader && u.stamp_ns != outputs->tf_sent_ns;
  const bool odom = odom_reader && u.stamp_ns != outputs->odom_sent_ns;
  const std::uint64_t repeated =
      static_cast<std::uint64_t>(tf_reader && !tf) + static_cast<std::uint64_t>(odom_reader && !odom);
  if (repeated != 0) counters_.repeated_stamps.fetch_add(repeated, std::memory_order_relaxed);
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
    if (write(tf_, tf_message_, count)) outputs->tf_sent_ns = u.stamp_ns;
  }
  if (odom) {
    fill(odometry_, stamp, world, u.body.data, u.pose, body_twist(u.pose, *u.twist, u.frame));
    if (write(*odom_writer, odometry_, count)) outputs->odom_sent_ns = u.stamp_ns;
  }
  return count;
}

PublishCount TfOdomSink::catch_up(const PoseUpdate& u) noexcept {
  const std::lock_guard lock(mutex_);
  BodyOutputs* outputs = outputs_of(u.body);
  if (outputs == nullptr) return {};
  outputs->tf_sent_ns = u.stamp_ns;
  outputs->odom_sent_ns = u.stamp_ns;
  return {};
}

void TfOdomSink::forget(const BodyName& body, Leave how) noexcept {
  (void)how;
  const std::lock_guard lock(mutex_);
  const auto it = bodies_.find(body.view());
  if (it == bodies_.end()) return;
  if (it->second.odom) {
    retired_.push_back(std::move(it->second.odom));  // within its capacity (tick() keeps it so)
    wake_main_loop();
  }
  bodies_.erase(it);  // a Queued body is dropped from the queue by tick(): it finds no entry
}

TfOdomSink::Clock::time_point TfOdomSink::next_tick() const noexcept {
  return work_.load(std::memory_order_acquire) ? Clock::now() : Clock::time_point::max();
}

void TfOdomSink::tick(Clock::time_point) noexcept {
  if (!work_.exchange(false, std::memory_order_acq_rel)) return;
  {
    const std::lock_guard lock(mutex_);
    std::swap(retired_, dying_);  // both keep room for every writer (decide())
    deciding_.swap(to_decide_);   // both of capacity kDecisionsPerTick
  }
  odom_writers_ -= dying_.size();
  dying_.clear();  // the writers and their topics are deleted here, off the receive path
  for (const BodyName& body : deciding_) {
    try {
      decide(body);
    } catch (const std::exception& e) {  // out of memory, or the logger's: the body gets no odometry
      counters_.odom_writer_failures.fetch_add(1, std::memory_order_relaxed);
      try {
        log_->error("ros2: no odometry for body \"{}\": {}", body.view(), e.what());
      } catch (...) {
      }
    }
  }
  deciding_.clear();
}

void TfOdomSink::decide(const BodyName& body) {
  const std::string_view name = body.view();
  bool tf = false;
  {
    const std::lock_guard lock(mutex_);
    const auto it = bodies_.find(name);
    if (it == bodies_.end() || it->second.odom_state != Odom::Queued) return;  // gone meanwhile
    tf = it->second.tf;
  }
  if (!tf && counters_.bodies_without_tf.fetch_add(1, std::memory_order_relaxed) < kLoggedBodies)
    log_->warn("ros2: body \"{}\" gets no transform on /tf: as a tf frame id it {}", name,
               name == options_.world_frame ? "is the world frame" : wire::ros2::frame_id_error(name));
  std::unique_ptr<OdomWriter> writer;
  const std::string topic = names_.odom(name);
  if (topic.empty()) {
    if (counters_.bodies_without_odom.fetch_add(1, std::memory_order_relaxed) < kLoggedBodies)
      log_->warn("ros2: body \"{}\" gets no odometry topic: in a ROS 2 topic name it {}", name,
                 wire::ros2::topic_path_error(name) ? wire::ros2::topic_path_error(name) : "makes the name too long");
  } else if (odom_writers_ >= options_.max_odom_bodies) {
    if (counters_.bodies_over_odom_cap.fetch_add(1, std::memory_order_relaxed) < kLoggedBodies)
      log_->warn("ros2: body \"{}\" gets no odometry topic: {} bodies have one (ros2.max_odom_bodies)", name,
                 options_.max_odom_bodies);
  } else {
    // Room for one more writer in both lists first, so that forget() hands it back without
    // allocating (and tick() swaps the lists without allocating).
    dying_.reserve(odom_writers_ + 1);
    {
      const std::lock_guard lock(mutex_);
      retired_.reserve(odom_writers_ + 1);
    }
    try {
      writer = std::make_unique<OdomWriter>(participant_, topic, default_qos());
      ++odom_writers_;
      counters_.odom_writers_made.fetch_add(1, std::memory_order_relaxed);
    } catch (const std::exception& e) {
      if (counters_.odom_writer_failures.fetch_add(1, std::memory_order_relaxed) < kLoggedBodies)
        log_->error("ros2: no odometry for body \"{}\": {}", name, e.what());
    }
  }
  const std::lock_guard lock(mutex_);
  const auto it = bodies_.find(name);
  if (it == bodies_.end() || it->second.odom_state != Odom::Queued) {
    if (writer) {  // it left meanwhile: deleted at the next tick
      retired_.push_back(std::move(writer));
      work_.store(true, std::memory_order_release);
    }
    return;
  }
  it->second.odom_state = writer ? Odom::Ready : Odom::None;
  it->second.odom = std::move(writer);
}

void TfOdomSink::wait_for_acks(std::chrono::nanoseconds timeout) noexcept {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const auto wait = [&](dds_entity_t writer) {
    const auto left =
        std::max(deadline - std::chrono::steady_clock::now(), std::chrono::steady_clock::duration::zero());
    (void)dds_wait_for_acks(writer, std::chrono::duration_cast<std::chrono::nanoseconds>(left).count());
  };
  wait(tf_.handle());
  const std::lock_guard lock(mutex_);
  for (const auto& [name, outputs] : bodies_)
    if (outputs.odom) wait(outputs.odom->handle());
}

void TfOdomSink::add_counters(Counters& counters) const {
  counters.add("ros2_bodies_without_tf", counters_.bodies_without_tf);
  counters.add("ros2_bodies_without_odom", counters_.bodies_without_odom);
  counters.add("ros2_bodies_over_odom_cap", counters_.bodies_over_odom_cap);
  counters.add("ros2_odom_writer_failures", counters_.odom_writer_failures);
  counters.add("ros2_stamps_out_of_range", counters_.stamps_out_of_range);
  counters.add("ros2_repeated_stamps", counters_.repeated_stamps);
  counters.add("ros2_odom_writers_made", counters_.odom_writers_made);
}

}  // namespace dualpose::service::ros2
