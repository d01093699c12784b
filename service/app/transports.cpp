#include "app/transports.hpp"

#include "foxglove/json_channels.hpp"
#include "foxglove_ros2/foxglove_channels.hpp"
#include "ros2/qos.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>

namespace dualpose::service {
namespace {

/// lcm.* of the configuration.
LcmBridgeOptions lcm_bridge_options(const ServiceConfig& config) {
  LcmBridgeOptions o;
  o.url = config.lcm_url;
  o.kinds = config.topics;
  o.rodrigues_orders = config.rodrigues_orders;
  o.reject_log_interval_ns = log_interval_ns(config.reject_log_interval_s);
  // Diagnostics, and the LCM benchmarks' baselines (BENCHMARKS.md): liblcm receives, or sends, on udpm too.
  if (const char* input = std::getenv("DUALPOSE_LCM_INPUT"); input && std::string_view(input) == "liblcm")
    o.udpm_own_socket = false;
  if (const char* output = std::getenv("DUALPOSE_LCM_OUTPUT"); output && std::string_view(output) == "liblcm")
    o.udpm_own_output = false;
  return o;
}

/// ros2.* of the configuration.
ros2::SinkOptions ros2_sink_options(const ServiceConfig& c) {
  return {c.ros2_namespace, c.ros2_world_frame, c.ros2_max_odom_bodies};
}

/// foxglove.* of the configuration.
foxglove::ServerOptions foxglove_options(const ServiceConfig& c) {
  foxglove::ServerOptions o;
  o.bind = c.foxglove_bind;
  o.port = c.foxglove_port;
  o.client_queue = c.foxglove_client_queue;
  o.max_body_channels = c.foxglove_max_body_channels;
  o.name = "dualposed " + c.instance;
  o.drop_log_interval_s = c.reject_log_interval_s;
  return o;
}

std::chrono::nanoseconds coalesce_window(const ServiceConfig& c) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(c.coalesce_us * 1e3)));
}

}  // namespace

Transports::Transports(const ServiceConfig& config, const dds::Participant& participant,
                       std::shared_ptr<spdlog::logger> log, std::function<void()> wake)
    : config_(config),
      participant_(participant),
      names_{config.prefix},
      log_(std::move(log)),
      dds_sink_(participant, names_, config.topics, config.rodrigues_orders, coalesce_window(config), wake) {
  sinks_.push_back(&dds_sink_);
  if (config.lcm_enabled) sinks_.push_back(&lcm_.emplace(lcm_bridge_options(config), log_).sink());
  if (config.ros2_enabled) sinks_.push_back(&ros2_sink_.emplace(participant, ros2_sink_options(config), log_, wake));
  if (config.foxglove_enabled) {
    foxglove_.emplace(foxglove_options(config), log_);
    for (auto& channel : foxglove::json_channels({config.prefix, config.rodrigues_orders, config.ros2_world_frame}))
      foxglove_->add_channel(std::move(channel));
    if (ros2_sink_) {  // the same messages as ROS 2 CDR
      for (auto& channel : ros2::foxglove_channels(ros2_sink_options(config)))
        foxglove_->add_channel(std::move(channel));
      foxglove_->add_body_channels(ros2::foxglove_body_channels(ros2_sink_options(config)));
    }
    sinks_.push_back(&foxglove_->sink());
    foxglove_->start(wake);
  }
}

Transports::~Transports() {
  stop_inputs();
  stop();
}

void Transports::start_inputs(Pipeline& pipeline) {
  twists_.emplace(participant_, names_, dds::twist_qos(config_.twist_depth, config_.twist_durability), pipeline, log_,
                  Writers::All);
  if (config_.twist_durability == dds::Durability::TransientLocal)
    volatile_twists_.emplace(participant_, names_, dds::twist_qos(config_.twist_depth, dds::Durability::Volatile),
                             pipeline, log_, Writers::VolatileOnly);
  set_poses_.emplace(participant_, names_, pipeline);
  if (ros2_sink_) {
    // The reader keeps at least ROS's default depth, and as many samples as the dualpose twist reader.
    ros2_twists_.emplace(participant_, ros2_sink_->names(), std::max(ros2::kDefaultDepth, config_.twist_depth),
                         pipeline);
    log_->info("ros2: {} (geometry_msgs/msg/TwistStamped) -> /tf and /{}/<body>/odom, world frame \"{}\"",
               wire::ros2::ros_topic(ros2_sink_->names().twist()), config_.ros2_namespace, config_.ros2_world_frame);
  }
  if (lcm_) lcm_->start(pipeline);
}

void Transports::stop_inputs() noexcept {
  if (twists_) twists_->stop();
  if (volatile_twists_) volatile_twists_->stop();
  if (set_poses_) set_poses_->stop();
  if (ros2_twists_) ros2_twists_->stop();
  if (lcm_) lcm_->stop();  // LCM input too; the poses left in its ring are sent
}

void Transports::wait_for_acks(std::chrono::steady_clock::time_point deadline) noexcept {
  dds_sink_.wait_for_acks(deadline - std::chrono::steady_clock::now());
  // The ROS 2 writers get what the DDS writers left of the time.
  if (ros2_sink_) ros2_sink_->wait_for_acks(deadline - std::chrono::steady_clock::now());
}

std::vector<Periodic*> Transports::parts() noexcept {
  std::vector<Periodic*> out;
  if (ros2_sink_) out.push_back(&*ros2_sink_);
  return out;
}

void Transports::stop() noexcept {
  if (foxglove_) foxglove_->stop();
}

void Transports::add_counters(Counters& counters) const {
  dds_sink_.add_counters(counters);
  if (lcm_) lcm_->add_counters(counters);
  if (ros2_sink_) ros2_sink_->add_counters(counters);
  if (foxglove_) foxglove_->add_counters(counters);
}

}  // namespace dualpose::service
