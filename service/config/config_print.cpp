// The configuration as TOML (`dualposed --print-config`): every key, so that the output documents
// the effective values and parse_config() of it gives them back.
#include "config/config.hpp"

#include <toml++/toml.h>

#include <sstream>

namespace dualpose::service {
namespace {

toml::table dds_table(const ServiceConfig& c) {
  toml::array topics, orders;
  for (wire::PoseKind k : c.topics) topics.push_back(enum_name(k));
  for (int n : c.rodrigues_orders) orders.push_back(n);
  toml::table d{{"prefix", c.prefix},
                {"instance", c.instance},
                {"twist_depth", c.twist_depth},
                {"twist_durability", enum_name(c.twist_durability)},
                {"topics", topics},
                {"rodrigues_orders", orders},
                {"coalesce_us", c.coalesce_us},
                {"liveliness_lease_s", c.liveliness_lease_s}};
  if (c.domain) d.insert("domain", static_cast<std::int64_t>(*c.domain));
  return d;
}

toml::table integrator_table(const IntegratorConfig& ic, const HistoryConfig& hc) {
  const Eigen::Vector3d p = ic.initial.position();
  const Eigen::Quaterniond q = ic.initial.rotation();
  return toml::table{{"method", enum_name(ic.method)},
                     {"hold", enum_name(ic.hold)},
                     {"order", ic.order},
                     {"max_step_s", ic.max_step_s},
                     {"max_step_angle", ic.max_step_angle},
                     {"max_gap_s", gap_seconds(ic.max_gap_ns)},
                     {"gap_policy", enum_name(ic.gap_policy)},
                     {"max_angular_rate", ic.max_angular_rate},
                     {"max_linear_rate", ic.max_linear_rate},
                     {"history_s", hc.history_s},
                     {"history_max_samples", static_cast<std::int64_t>(hc.max_samples)},
                     {"reorder_window_s", hc.reorder_window_s},
                     {"initial", toml::table{{"position", toml::array{p.x(), p.y(), p.z()}},
                                             {"orientation", toml::array{q.w(), q.x(), q.y(), q.z()}}}}};
}

}  // namespace

std::string to_toml(const ServiceConfig& c) {
  toml::table root{
      {"dds", dds_table(c)},
      {"integrator", integrator_table(c.integrator, c.history)},
      {"service", toml::table{{"max_bodies", static_cast<std::int64_t>(c.max_bodies)},
                              {"status_period_s", c.status_period_s},
                              {"shutdown_ack_timeout_s", c.shutdown_ack_timeout_s},
                              {"checkpoint", c.checkpoint},
                              {"checkpoint_period_s", c.checkpoint_period_s},
                              {"standby", c.standby},
                              {"shard", enum_name(c.shard)},
                              {"body_idle_s", c.body_idle_s},
                              {"record", c.record},
                              {"record_max_bytes", static_cast<std::int64_t>(c.record_max_bytes)},
                              {"record_keep_files", static_cast<std::int64_t>(c.record_keep_files)}}},
      {"log", toml::table{{"level", enum_name(c.log_level)},
                          {"queue_size", static_cast<std::int64_t>(c.log_queue_size)},
                          {"reject_interval_s", c.reject_log_interval_s}}},
      {"lcm", toml::table{{"enabled", c.lcm_enabled}, {"url", c.lcm_url}}},
      {"ros2", toml::table{{"enabled", c.ros2_enabled},
                           {"namespace", c.ros2_namespace},
                           {"world_frame", c.ros2_world_frame},
                           {"max_odom_bodies", static_cast<std::int64_t>(c.ros2_max_odom_bodies)}}},
      {"foxglove", toml::table{{"enabled", c.foxglove_enabled},
                               {"bind", c.foxglove_bind},
                               {"port", static_cast<std::int64_t>(c.foxglove_port)},
                               {"client_queue", static_cast<std::int64_t>(c.foxglove_client_queue)},
                               {"max_body_channels", static_cast<std::int64_t>(c.foxglove_max_body_channels)}}}};
  std::ostringstream os;
  os << root << '\n';
  return os.str();
}

}  // namespace dualpose::service
