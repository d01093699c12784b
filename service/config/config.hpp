#pragma once
// dualposed configuration: defaults (docs/protocol.md §Integration, §DDS, §Service), the TOML file (every key is
// documented in deploy/dualposed.toml) and command-line overrides of single keys. Each job has its
// own file: config_toml.cpp reads the file, command_line.cpp the flags, config_validate.cpp checks
// ranges, config_print.cpp writes TOML back.
#include "dds/qos.hpp"
#include "dds/twist_publisher.hpp"
#include "wire/limits.hpp"
#include "wire/pose_kinds.hpp"
#include "wire/ros2_names.hpp"

#include <dualpose/body_timeline.hpp>
#include <dualpose/enum_names.hpp>
#include <dualpose/integrator.hpp>

#include <spdlog/common.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

template <>
struct dualpose::EnumTable<spdlog::level::level_enum> {
  using L = spdlog::level::level_enum;
  static constexpr std::array<EnumEntry<L>, 7> entries{{
      {L::trace, "trace", "everything"},
      {L::debug, "debug", "adds a status line each period"},
      {L::info, "info", "start, stop and the rejections' summaries"},
      {L::warn, "warn", "rejected twists (rate-limited) and failures"},
      {L::err, "error", "failures only"},
      {L::critical, "critical", "nothing but fatal errors"},
      {L::off, "off", "no log"},
  }};
};

namespace dualpose::service {

/// A configuration that cannot run; what() is the one line dualposed prints before exiting. It
/// starts with the source of the value at fault: "path:line:column: key: ..." for the TOML file,
/// "--flag: ..." for the command line.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Where each key (dotted: "integrator.order") got its value, for error messages. A key not
/// recorded here holds its default.
class ConfigSources {
 public:
  /// The key's value came from the TOML file at `position` ("path:line:column").
  void from_file(std::string_view key, std::string position);
  /// The key's value came from a command-line flag ("--order").
  void from_flag(std::string_view key, std::string flag);
  bool set(std::string_view key) const;
  /// The key with its source, as error messages start: "path:line:column: key", "--flag", or
  /// "key" for a default.
  std::string name(std::string_view key) const;

 private:
  std::map<std::string, std::string, std::less<>> names_;
};

/// log.reject_interval_s's default (s): at most one log line per rejection reason a second.
inline constexpr double kDefaultRejectLogInterval = 1.0;
/// The longest log.reject_interval_s (s): an hour, like service.status_period_s. Beyond some 9.2e9 s
/// the interval in nanoseconds, and the next report time, would not fit an int64.
inline constexpr double kMaxRejectLogInterval = 3600.0;
/// A rate-limiting interval in nanoseconds; `seconds` is clamped to [0, kMaxRejectLogInterval]
/// (NaN gives 0), so that adding it to a steady-clock time cannot overflow.
inline std::int64_t log_interval_ns(double seconds) noexcept {
  const double s = std::clamp(std::isnan(seconds) ? 0.0 : seconds, 0.0, kMaxRejectLogInterval);
  return static_cast<std::int64_t>(std::llround(s * 1e9));
}

/// service.body_idle_s at most (s): a day. Idle expiry is for names that churn; a body quiet for
/// longer than a day and still wanted is better kept (0) than expired.
inline constexpr double kMaxBodyIdle = 86400.0;

/// integrator.history_max_samples at most: some 80 MiB of one body's history.
inline constexpr std::uint32_t kMaxHistorySamples = 1u << 20;

/// service.record_max_bytes at least (when not 0).
inline constexpr std::uint64_t kMinRecordBytes = 4096;

/// service.shard: whether this instance is one shard of several (docs/scaling.md §Shards).
enum class ShardMode : std::uint8_t { Off, Auto };

}  // namespace dualpose::service

template <>
struct dualpose::EnumTable<dualpose::service::ShardMode> {
  using M = dualpose::service::ShardMode;
  static constexpr std::array<EnumEntry<M>, 2> entries{{
      {M::Off, "off", "this instance integrates and publishes every body"},
      {M::Auto, "auto", "the bodies are split with the other shards found on the domain"},
  }};
};

namespace dualpose::service {

struct ServiceConfig {
  // [dds]
  std::optional<std::uint32_t> domain;  // nullopt: CYCLONEDDS_URI's domain, else 0
  std::string prefix{wire::kDefaultTopicPrefix};
  std::string instance;  // ServiceStatus key; empty in a file means "dualposed@<hostname>"
  std::int32_t twist_depth = dds::kDefaultTwistDepth;
  /// Transient-local: the reader also gets each transient-local writer's retained history (a
  /// restart replays what it missed) and still reads volatile writers (dds_transport/dds_twist_source.hpp).
  dds::Durability twist_durability = dds::Durability::TransientLocal;
  /// The state writer's liveliness lease (s) for a standby to watch; 0: no state topic
  /// (docs/state-and-recovery.md §Hot standby).
  double liveliness_lease_s = 0.0;
  std::vector<wire::PoseKind> topics{wire::kAllPoseKinds.begin(), wire::kAllPoseKinds.end()};
  std::vector<int> rodrigues_orders{wire::kDefaultRodriguesOrders.begin(), wire::kDefaultRodriguesOrders.end()};
  double coalesce_us = 100.0;  // pose-write coalescing window (dds_transport/write_coalescer.hpp); 0: off
  // [integrator]
  IntegratorConfig integrator{};
  HistoryConfig history{};  // integrator.history_s, .history_max_samples, .reorder_window_s
  // [service]
  std::uint32_t max_bodies = 100000;
  double status_period_s = 1.0;
  double shutdown_ack_timeout_s = 2.0;
  std::string checkpoint;               ///< the checkpoint file; empty: none (docs/state-and-recovery.md)
  double checkpoint_period_s = 0.1;     ///< between checkpoint writes, and state topic writes
  bool standby = false;                 ///< a hot standby: publish nothing until the active instance is gone
  ShardMode shard = ShardMode::Off;     ///< split the bodies with the other shards on the domain (docs/scaling.md)
  double body_idle_s = 0.0;             ///< a body this long without an accepted twist is forgotten; 0: never
  std::string record;                   ///< the flight recorder's MCAP file; empty: none (docs/mcap.md)
  std::uint64_t record_max_bytes = 0;   ///< rotate: each file at most this size; 0: one file
  std::uint32_t record_keep_files = 0;  ///< with rotation: keep the newest N files; 0: all
  // [log]
  spdlog::level::level_enum log_level = spdlog::level::info;
  std::uint32_t log_queue_size = 8192;
  double reject_log_interval_s = kDefaultRejectLogInterval;
  // [lcm]
  bool lcm_enabled = false;
  std::string lcm_url{wire::kDefaultLcmUrl};
  // [ros2]: the ROS 2 profile (service/ros2/, docs/ros2.md)
  bool ros2_enabled = false;
  std::string ros2_namespace{wire::ros2::kDefaultNamespace};
  std::string ros2_world_frame{wire::ros2::kDefaultWorldFrame};
  std::uint32_t ros2_max_odom_bodies = 1024;  ///< bodies with an rt/<ns>/<body>/odom writer; later ones get none
  // [foxglove]: the Foxglove WebSocket server and web view (service/foxglove/)
  bool foxglove_enabled = false;
  std::string foxglove_bind = "127.0.0.1";
  std::uint16_t foxglove_port = 8765;
  std::uint32_t foxglove_client_queue = 1024;  ///< Message Data frames waiting per client, then drop oldest
  /// Bodies with channels of their own (the ROS 2 profile's /<ns>/<body>/odom); later bodies get
  /// none (logged, counted): every client is sent every advertised channel's schema.
  std::uint32_t foxglove_max_body_channels = 1024;

  /// Where the values above came from (not configuration itself: to_toml leaves it out).
  ConfigSources sources;
};

/// Parses TOML text on top of the defaults; `source` names it in error messages. Unknown keys are
/// errors (a typo must not silently fall back to a default). Throws ConfigError.
/// integrator.max_gap_s (s) <-> IntegratorConfig::max_gap_ns. In long double (64-bit mantissa) the
/// product rounds to the nearest ns and ns / 1e9 prints back as the double that was read, so
/// --print-config gives the gap back to the nanosecond over the whole range; in double, gaps beyond
/// ~1e6 s came back some ns off (found by tests/fuzz/config).
inline std::int64_t gap_ns(double seconds) {
  return static_cast<std::int64_t>(std::llroundl(static_cast<long double>(seconds) * 1e9L));
}
inline double gap_seconds(std::int64_t ns) { return static_cast<double>(static_cast<long double>(ns) / 1e9L); }

ServiceConfig parse_config(std::string_view toml_text, std::string_view source = "config");
/// Reads and parses a file. Throws ConfigError.
ServiceConfig load_config(const std::string& path);
/// Throws ConfigError for a configuration that parses but cannot run (ranges, integrator), naming
/// the source of the value at fault.
void validate(const ServiceConfig&);
/// The configuration as TOML (`dualposed --print-config`); parse_config of it gives it back.
std::string to_toml(const ServiceConfig&);

/// What the command line asks for.
struct CommandLine {
  ServiceConfig config;
  bool exit_now = false;  // --help, --version, --print-config: output written, exit with exit_code
  int exit_code = 0;
};
/// Defaults, then --config FILE, then the single-key flags; validated. Usage errors and bad
/// configurations throw ConfigError.
CommandLine parse_command_line(int argc, const char* const* argv);

}  // namespace dualpose::service
