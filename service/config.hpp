#pragma once
// dualposed configuration: defaults (docs/protocol.md §Integration, §DDS, §Service), the TOML file (every key is
// documented in deploy/dualposed.toml) and command-line overrides of single keys.
#include "dds/qos.hpp"
#include "dds/topics.hpp"
#include "ros2/names.hpp"

#include <dualpose/integrator.hpp>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dualpose::service {

/// A configuration that cannot run; what() is the one line dualposed prints before exiting.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr std::string_view kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

struct ServiceConfig {
  // [dds]
  std::optional<std::uint32_t> domain;  // nullopt: CYCLONEDDS_URI's domain, else 0
  std::string prefix{dds::kDefaultPrefix};
  std::string instance;  // ServiceStatus key; empty in a file means "dualposed@<hostname>"
  std::int32_t twist_depth = 64;
  dds::Durability twist_durability = dds::Durability::Volatile;
  std::vector<dds::PoseKind> topics{dds::kAllPoseKinds.begin(), dds::kAllPoseKinds.end()};
  std::vector<int> rodrigues_orders{1, 2};
  double coalesce_us = 100.0;  // pose-write coalescing window (service/write_coalescer.hpp); 0: off
  // [integrator]
  IntegratorConfig integrator{};
  // [service]
  std::uint32_t max_bodies = 100000;
  double status_period_s = 1.0;
  double shutdown_ack_timeout_s = 2.0;
  // [log]
  std::string log_level = "info";
  std::uint32_t log_queue_size = 8192;
  double reject_log_interval_s = 1.0;
  // [lcm]
  bool lcm_enabled = false;
  std::string lcm_url{kDefaultLcmUrl};
  // [ros2]: the ROS 2 profile (service/ros2/, README "ROS 2")
  bool ros2_enabled = false;
  std::string ros2_namespace{ros2::kDefaultNamespace};
  std::string ros2_world_frame{ros2::kDefaultWorldFrame};
  // [foxglove] (issue 11, service/foxglove/) -- one block, to be re-homed with the split of config.cpp
  bool foxglove_enabled = false;
  std::string foxglove_bind = "127.0.0.1";
  std::uint16_t foxglove_port = 8765;
  std::uint32_t foxglove_client_queue = 1024;  // Message Data frames waiting per client, then drop oldest
  // [foxglove] end
};

/// Parses TOML text on top of the defaults; `source` names it in error messages. Unknown keys are
/// errors (a typo must not silently fall back to a default). Throws ConfigError.
ServiceConfig parse_config(std::string_view toml_text, std::string_view source = "config");
/// Reads and parses a file. Throws ConfigError.
ServiceConfig load_config(const std::string& path);
/// Throws ConfigError for a configuration that parses but cannot run (ranges, integrator).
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
