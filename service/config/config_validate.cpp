// Checking a configuration: the ranges of every key, the keys that depend on each other, and the
// integrator's own checks, each error naming where the value at fault came from.
#include "config/config.hpp"

#include <spdlog/fmt/fmt.h>

#include <arpa/inet.h>

#include <algorithm>
#include <array>
#include <limits>

namespace dualpose::service {

void ConfigSources::from_file(std::string_view key, std::string position) {
  names_.insert_or_assign(std::string(key), std::move(position) + ": " + std::string(key));
}

void ConfigSources::from_flag(std::string_view key, std::string flag) {
  names_.insert_or_assign(std::string(key), std::move(flag));
}

bool ConfigSources::set(std::string_view key) const { return names_.find(key) != names_.end(); }

std::string ConfigSources::name(std::string_view key) const {
  const auto it = names_.find(key);
  return it == names_.end() ? std::string(key) : it->second;
}

namespace {

[[noreturn]] void fail(const ServiceConfig& c, std::string_view key, const std::string& what) {
  throw ConfigError(c.sources.name(key) + ": " + what);
}

/// lo <= value <= hi (NaN is out of every range).
template <class T>
void check_range(const ServiceConfig& c, std::string_view key, T value, T lo, T hi) {
  if (!(value >= lo && value <= hi)) fail(c, key, fmt::format("must be in [{}, {}], got {}", lo, hi, value));
}

/// The configuration key of an IntegratorConfig member.
std::string integrator_key(std::string_view field) {
  return "integrator." + std::string(field == "max_gap_ns" ? "max_gap_s" : field);
}

/// The integrator checks its own configuration; the key blamed is the first of the fault's that
/// was set (a default alone is never at fault), with its source.
void validate_integrator(const ServiceConfig& c) {
  const std::optional<IntegratorConfig::Fault> fault = c.integrator.fault();
  if (!fault) return;
  std::string key = integrator_key(fault->field);
  for (const char* field : {fault->field, fault->also[0], fault->also[1]})
    if (field != nullptr && c.sources.set(integrator_key(field))) {
      key = integrator_key(field);
      break;
    }
  fail(c, key, fault->message);
}

/// The retained history and the reorder window (HistoryConfig::validate's rules, with the keys'
/// sources); a history beyond an hour is a misconfiguration, not a use.
void validate_history(const ServiceConfig& c) {
  const HistoryConfig& h = c.history;
  check_range(c, "integrator.history_s", h.history_s, 0.0, 3600.0);
  check_range(c, "integrator.reorder_window_s", h.reorder_window_s, 0.0, h.history_s);
  if (h.history_s > 0.0)
    check_range(c, "integrator.history_max_samples", h.max_samples, static_cast<std::uint32_t>(kBlockEntries),
                kMaxHistorySamples);
}

void validate_dds(const ServiceConfig& c) {
  if (c.domain) check_range(c, "dds.domain", *c.domain, 0u, wire::kMaxDomainId);
  if (c.prefix.empty()) fail(c, "dds.prefix", "must not be empty");
  if (c.instance.size() > wire::kMaxNameBytes)
    fail(c, "dds.instance", fmt::format("at most {} bytes, got {}", wire::kMaxNameBytes, c.instance.size()));
  if (c.twist_depth < 1) fail(c, "dds.twist_depth", fmt::format("must be >= 1, got {}", c.twist_depth));
  if (c.topics.empty()) fail(c, "dds.topics", "at least one pose topic is needed");
  check_range(c, "dds.coalesce_us", c.coalesce_us, 0.0, 100000.0);
  check_range(c, "dds.liveliness_lease_s", c.liveliness_lease_s, 0.0, 3600.0);
  if (c.liveliness_lease_s > 0.0 && c.liveliness_lease_s < 0.01)
    fail(c, "dds.liveliness_lease_s", fmt::format("must be 0 (off) or at least 0.01 s, got {}", c.liveliness_lease_s));
  const bool rodrigues = std::find(c.topics.begin(), c.topics.end(), wire::PoseKind::Rodrigues) != c.topics.end();
  if (rodrigues && c.rodrigues_orders.empty())
    fail(c, "dds.rodrigues_orders", "at least one order when the rodrigues topic is on");
  for (int n : c.rodrigues_orders) check_range(c, "dds.rodrigues_orders", n, 1, CayleyOrder::kMaxOrder);
}

/// The flight recorder's keys: whether the file can be created is known only at start.
void validate_record(const ServiceConfig& c) {
  if (c.record_max_bytes != 0) {
    if (c.record.empty()) fail(c, "service.record_max_bytes", "needs service.record (the file to rotate)");
    // Below a page a file would hold little but its own header and summary; above 2^63 - 1 the
    // value would not print back as a TOML integer.
    check_range(c, "service.record_max_bytes", c.record_max_bytes, kMinRecordBytes,
                static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()));
  }
  if (c.record_keep_files != 0 && c.record_max_bytes == 0)
    fail(c, "service.record_keep_files", "needs service.record_max_bytes > 0 (files to rotate)");
}

void validate_ros2(const ServiceConfig& c) {
  if (const char* why = wire::ros2::topic_path_error(c.ros2_namespace))
    fail(c, "ros2.namespace",
         "\"" + c.ros2_namespace + "\" " + why +
             " (a ROS 2 namespace without its leading '/', e.g. \"dualpose\" or \"lab/arm\")");
  if (wire::ros2::ros_topic(wire::ros2::TopicNames(c.ros2_namespace).twist()).size() > wire::ros2::kMaxTopicName)
    fail(c, "ros2.namespace",
         "too long for ROS 2 topic names (" + std::to_string(wire::ros2::kMaxTopicName) + " characters)");
  if (const char* why = wire::ros2::frame_id_error(c.ros2_world_frame))
    fail(c, "ros2.world_frame", "\"" + c.ros2_world_frame + "\" " + why + " (a tf frame id, e.g. \"world\")");
}

void validate_foxglove(const ServiceConfig& c) {
  in6_addr address{};
  if (::inet_pton(AF_INET, c.foxglove_bind.c_str(), &address) != 1 &&
      ::inet_pton(AF_INET6, c.foxglove_bind.c_str(), &address) != 1)
    fail(c, "foxglove.bind", "\"" + c.foxglove_bind + "\" is not an IPv4 or IPv6 address (e.g. 127.0.0.1, ::1)");
  if (c.foxglove_client_queue < 1) fail(c, "foxglove.client_queue", "must be >= 1");
}

}  // namespace

void validate(const ServiceConfig& c) {
  validate_dds(c);
  validate_integrator(c);
  validate_history(c);
  if (c.max_bodies < 1) fail(c, "service.max_bodies", "must be >= 1");
  check_range(c, "service.status_period_s", c.status_period_s, 0.01, 3600.0);
  check_range(c, "service.shutdown_ack_timeout_s", c.shutdown_ack_timeout_s, 0.0, 60.0);
  check_range(c, "service.checkpoint_period_s", c.checkpoint_period_s, 0.001, 3600.0);
  check_range(c, "service.body_idle_s", c.body_idle_s, 0.0, kMaxBodyIdle);
  if (c.standby && c.liveliness_lease_s <= 0.0)
    fail(c, "service.standby", "needs dds.liveliness_lease_s > 0 (the active instance's lease it watches)");
  if (c.shard == ShardMode::Auto && c.liveliness_lease_s <= 0.0)
    fail(c, "service.shard", "needs dds.liveliness_lease_s > 0 (how the shards notice each other's loss)");
  if (c.shard == ShardMode::Auto && c.standby)
    fail(c, "service.shard", "cannot be combined with service.standby (every shard is the others' standby)");
  if (c.log_queue_size < 16) fail(c, "log.queue_size", fmt::format("must be >= 16, got {}", c.log_queue_size));
  check_range(c, "log.reject_interval_s", c.reject_log_interval_s, 0.0, kMaxRejectLogInterval);
  if (c.lcm_url.empty()) fail(c, "lcm.url", "must not be empty");
  validate_record(c);
  validate_ros2(c);
  validate_foxglove(c);
}

}  // namespace dualpose::service
