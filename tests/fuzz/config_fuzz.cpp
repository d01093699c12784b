// Fuzzes dualposed's configuration (service/config/config.hpp): parse_config(text, source) on any text,
// then validate(). Invariants: the only exception either throws is ConfigError (a one-line message
// dualposed prints before exiting); and a configuration both accept prints as TOML (to_toml, what
// --print-config shows) that parses and validates back to the same configuration: every field
// equal (the initial pose to rounding: it is printed as a quaternion and renormalized), and
// printed again, the same text.
#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include "config/config.hpp"
#include "fuzz_support.hpp"

using namespace dualpose;
using service::ConfigError;
using service::ServiceConfig;

namespace {

/// The first field in which two configurations differ, or "" (the initial pose to 1e-15).
std::string difference(const ServiceConfig& a, const ServiceConfig& b) {
  const IntegratorConfig &x = a.integrator, &y = b.integrator;
  const DualQuaternion p = x.initial.dual_quaternion(), q = y.initial.dual_quaternion();
  const double pose_off = std::max(
      (p.real.coeffs() - q.real.coeffs()).cwiseAbs().maxCoeff(),
      (p.dual.coeffs() - q.dual.coeffs()).cwiseAbs().maxCoeff() / std::max(1.0, p.dual.coeffs().cwiseAbs().maxCoeff()));
  const std::pair<bool, const char*> fields[] = {
      {a.domain == b.domain, "dds.domain"},
      {a.prefix == b.prefix, "dds.prefix"},
      {a.instance == b.instance, "dds.instance"},
      {a.twist_depth == b.twist_depth, "dds.twist_depth"},
      {a.twist_durability == b.twist_durability, "dds.twist_durability"},
      {a.topics == b.topics, "dds.topics"},
      {a.rodrigues_orders == b.rodrigues_orders, "dds.rodrigues_orders"},
      {a.coalesce_us == b.coalesce_us, "dds.coalesce_us"},
      {x.method == y.method, "integrator.method"},
      {x.hold == y.hold, "integrator.hold"},
      {x.order == y.order, "integrator.order"},
      {x.max_step_s == y.max_step_s, "integrator.max_step_s"},
      {x.max_step_angle == y.max_step_angle, "integrator.max_step_angle"},
      {x.max_gap_ns == y.max_gap_ns, "integrator.max_gap_s"},
      {x.gap_policy == y.gap_policy, "integrator.gap_policy"},
      {x.max_angular_rate == y.max_angular_rate, "integrator.max_angular_rate"},
      {x.max_linear_rate == y.max_linear_rate, "integrator.max_linear_rate"},
      {pose_off <= 1e-15, "integrator.initial"},
      {a.history.history_s == b.history.history_s, "integrator.history_s"},
      {a.history.max_samples == b.history.max_samples, "integrator.history_max_samples"},
      {a.history.reorder_window_s == b.history.reorder_window_s, "integrator.reorder_window_s"},
      {a.max_bodies == b.max_bodies, "service.max_bodies"},
      {a.status_period_s == b.status_period_s, "service.status_period_s"},
      {a.shutdown_ack_timeout_s == b.shutdown_ack_timeout_s, "service.shutdown_ack_timeout_s"},
      {a.log_level == b.log_level, "log.level"},
      {a.log_queue_size == b.log_queue_size, "log.queue_size"},
      {a.reject_log_interval_s == b.reject_log_interval_s, "log.reject_interval_s"},
      {a.lcm_enabled == b.lcm_enabled, "lcm.enabled"},
      {a.lcm_url == b.lcm_url, "lcm.url"},
  };
  for (const auto& [same, name] : fields)
    if (!same) return name;
  return "";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  ServiceConfig config;
  try {
    config = service::parse_config(text, "fuzz.toml");
    service::validate(config);
  } catch (const ConfigError&) {
    return 0;
  }
  const std::string printed = service::to_toml(config);
  ServiceConfig reparsed;
  try {
    reparsed = service::parse_config(printed, "printed.toml");
    service::validate(reparsed);
  } catch (const ConfigError& e) {
    FUZZ_CHECK(false, "the printed configuration is refused: %s\n--- printed:\n%s", e.what(), printed.c_str());
  }
  const std::string field = difference(config, reparsed);
  FUZZ_CHECK(field.empty(), "%s changed through the printed configuration\n--- printed:\n%s", field.c_str(),
             printed.c_str());
  const std::string again = service::to_toml(reparsed);
  FUZZ_CHECK(again == printed, "printed twice, the configuration differs\n--- first:\n%s\n--- then:\n%s",
             printed.c_str(), again.c_str());
  return 0;
}
