// dualposed's command line: defaults, then --config FILE, then the flags that set single keys.
// CLI11 only collects each flag's text; parsing it is ours, so that every error names its flag.
#include "config/config.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <charconv>
#include <iostream>
#include <sstream>

#include "wire/enum_text.hpp"

namespace dualpose::service {
namespace {

/// A flag's text that does not give a value; what() is the message after "--flag: ".
struct BadValue : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The whole of `text` as a T (an integer or a floating-point number).
template <class T>
T number(const std::string& text) {
  T value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error == std::errc::result_out_of_range) throw BadValue("\"" + text + "\" is out of range");
  if (error != std::errc{} || end != text.data() + text.size())
    throw BadValue("\"" + text + "\" is not " + (std::is_integral_v<T> ? "an integer" : "a number"));
  return value;
}

template <class E>
E name_of(const std::string& text) {
  if (const std::optional<E> v = parse_enum<E>(text)) return *v;
  throw BadValue("\"" + text + "\" is not one of " + wire::joined_enum_names<E>());
}

/// The non-empty items of a comma-separated list.
std::vector<std::string> items(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) parts.push_back(item);
  return parts;
}

/// A flag that sets one configuration key from its text.
struct KeyFlag {
  const char* flag;       ///< "--order"
  const char* key;        ///< "integrator.order"; also the start of the flag's help
  const char* type_name;  ///< for --help
  std::string help;
  void (*set)(ServiceConfig&, const std::string& text);  ///< throws BadValue
};

std::vector<KeyFlag> key_flags() {
  using C = ServiceConfig;
  using S = const std::string&;
  return {
      {"--domain", "dds.domain", "UINT", "DDS domain id (default: CYCLONEDDS_URI's, else 0)",
       [](C& c, S t) { c.domain = number<std::uint32_t>(t); }},
      {"--prefix", "dds.prefix", "TEXT", "topic prefix (default " + std::string(wire::kDefaultTopicPrefix) + ")",
       [](C& c, S t) { c.prefix = t; }},
      {"--instance", "dds.instance", "TEXT", "key of the status topic", [](C& c, S t) { c.instance = t; }},
      {"--twist-depth", "dds.twist_depth", "INT", "keep-last depth of the twist reader",
       [](C& c, S t) { c.twist_depth = number<std::int32_t>(t); }},
      {"--twist-durability", "dds.twist_durability", "TEXT", wire::joined_enum_names<dds::Durability>(" | "),
       [](C& c, S t) { c.twist_durability = name_of<dds::Durability>(t); }},
      {"--topics", "dds.topics", "TEXT", "comma-separated pose topics to publish",
       [](C& c, S t) {
         c.topics.clear();
         for (const std::string& item : items(t))
           if (const auto k = name_of<wire::PoseKind>(item);
               std::find(c.topics.begin(), c.topics.end(), k) == c.topics.end())
             c.topics.push_back(k);
       }},
      {"--rodrigues-orders", "dds.rodrigues_orders", "TEXT", "comma-separated orders, e.g. 1,2",
       [](C& c, S t) {
         c.rodrigues_orders.clear();
         for (const std::string& item : items(t)) c.rodrigues_orders.push_back(number<int>(item));
       }},
      {"--coalesce-us", "dds.coalesce_us", "FLOAT", "pose-write coalescing window, us (0: off)",
       [](C& c, S t) { c.coalesce_us = number<double>(t); }},
      {"--method", "integrator.method", "TEXT", wire::joined_enum_names<Method>(" | "),
       [](C& c, S t) { c.integrator.method = name_of<Method>(t); }},
      {"--hold", "integrator.hold", "TEXT", wire::joined_enum_names<Hold>(" | "),
       [](C& c, S t) { c.integrator.hold = name_of<Hold>(t); }},
      {"--order", "integrator.order", "INT", "Cayley order n (1.." + std::to_string(CayleyOrder::kMaxOrder) + ")",
       [](C& c, S t) { c.integrator.order = number<int>(t); }},
      {"--liveliness-lease", "dds.liveliness_lease_s", "FLOAT",
       "lease (s) of the state writer's liveliness, for a standby or shards, and of the DDS participant (0: no state "
       "topic, Cyclone's participant lease)",
       [](C& c, S t) { c.liveliness_lease_s = number<double>(t); }},
      {"--checkpoint", "service.checkpoint", "FILE", "checkpoint file: every body's state, restored at start",
       [](C& c, S t) { c.checkpoint = t; }},
      {"--checkpoint-period", "service.checkpoint_period_s", "FLOAT", "seconds between checkpoints",
       [](C& c, S t) { c.checkpoint_period_s = number<double>(t); }},
      {"--history-s", "integrator.history_s", "FLOAT", "retained history per body, s (0: no rewind, no reorder)",
       [](C& c, S t) { c.history.history_s = number<double>(t); }},
      {"--history-max-samples", "integrator.history_max_samples", "UINT", "retained history per body, samples at most",
       [](C& c, S t) { c.history.max_samples = number<decltype(c.history.max_samples)>(t); }},
      {"--reorder-window-s", "integrator.reorder_window_s", "FLOAT",
       "late samples this close are reordered, s (0: off)",
       [](C& c, S t) { c.history.reorder_window_s = number<double>(t); }},
      {"--max-bodies", "service.max_bodies", "UINT", "most bodies kept",
       [](C& c, S t) { c.max_bodies = number<std::uint32_t>(t); }},
      {"--body-idle-s", "service.body_idle_s", "FLOAT",
       "a body this long (s) without an accepted twist is forgotten, its poses disposed (0: never)",
       [](C& c, S t) { c.body_idle_s = number<double>(t); }},
      {"--record", "service.record", "FILE", "flight recorder: what was integrated and published, into an MCAP file",
       [](C& c, S t) { c.record = t; }},
      {"--record-max-bytes", "service.record_max_bytes", "UINT",
       "rotate the recording: each file at most this many bytes (FILE_0001.mcap, ...; 0: one file)",
       [](C& c, S t) { c.record_max_bytes = number<std::uint64_t>(t); }},
      {"--record-keep", "service.record_keep_files", "UINT",
       "with --record-max-bytes: keep the newest N files (0: all)",
       [](C& c, S t) { c.record_keep_files = number<std::uint32_t>(t); }},
      {"--ros2-namespace", "ros2.namespace", "TEXT", "ROS 2 namespace of the profile's topics",
       [](C& c, S t) { c.ros2_namespace = t; }},
      {"--ros2-world-frame", "ros2.world_frame", "TEXT", "tf parent frame of every body",
       [](C& c, S t) { c.ros2_world_frame = t; }},
      {"--log-level", "log.level", "TEXT", wire::joined_enum_names<spdlog::level::level_enum>(" | "),
       [](C& c, S t) { c.log_level = name_of<spdlog::level::level_enum>(t); }},
  };
}

std::string default_instance() {
  char host[256] = {};
  if (::gethostname(host, sizeof(host) - 1) != 0) return "dualposed";
  return std::string("dualposed@") + host;
}

/// The flags' texts, as CLI11 collected them.
struct Flags {
  std::vector<KeyFlag> keys = key_flags();
  std::vector<std::string> texts = std::vector<std::string>(keys.size());
  std::vector<CLI::Option*> options;
  std::string config_file, lcm_url, foxglove_port;
  CLI::Option* lcm = nullptr;
  CLI::Option* foxglove = nullptr;
  bool ros2 = false;
  bool standby = false;
  CLI::Option* standby_option = nullptr;
  bool shard = false;
  CLI::Option* shard_option = nullptr;
  CLI::Option* ros2_option = nullptr;
  bool print_config = false;
};

void add_flags(CLI::App& app, Flags& f) {
  app.add_option("--config", f.config_file, "TOML configuration file (keys: deploy/dualposed.toml)");
  for (std::size_t i = 0; i < f.keys.size(); ++i) {
    const KeyFlag& k = f.keys[i];
    f.options.push_back(app.add_option(k.flag, f.texts[i], std::string(k.key) + ": " + k.help)->type_name(k.type_name));
  }
  f.lcm = app.add_option("--lcm", f.lcm_url, "turn the LCM bridge on (lcm.enabled), optionally with its URL (lcm.url)")
              ->expected(0, 1);
  f.ros2_option =
      app.add_flag("--ros2", f.ros2, "ros2.enabled: turn the ROS 2 profile on (rt/<ns>/twist in; rt/tf, odometry out)");
  f.foxglove = app.add_option("--foxglove", f.foxglove_port,
                              "turn the Foxglove WebSocket server and web view on (foxglove.enabled), optionally "
                              "with its port (foxglove.port, default 8765)")
                   ->expected(0, 1);
  f.standby_option =
      app.add_flag("--standby", f.standby,
                   "service.standby: a hot standby, publishing nothing until the active instance's liveliness is lost");
  f.shard_option = app.add_flag("--shard", f.shard,
                                "service.shard = auto: split the bodies with the other shards on the domain "
                                "(docs/scaling.md §Shards; needs --liveliness-lease)");
  app.add_flag("--print-config", f.print_config, "print the effective configuration as TOML and exit");
  app.set_version_flag("--version", "dualposed 0.1.0");
}

/// The flags given, on top of `c` (the defaults or the file), each key's source the flag.
void apply_flags(const Flags& f, ServiceConfig& c) {
  for (std::size_t i = 0; i < f.keys.size(); ++i) {
    if (f.options[i]->count() == 0) continue;
    const KeyFlag& k = f.keys[i];
    try {
      k.set(c, f.texts[i]);
    } catch (const BadValue& e) {
      throw ConfigError(std::string(k.flag) + ": " + e.what());
    }
    c.sources.from_flag(k.key, k.flag);
  }
  if (f.lcm->count()) {
    c.lcm_enabled = true;
    c.sources.from_flag("lcm.enabled", "--lcm");
    if (!f.lcm_url.empty()) c.lcm_url = f.lcm_url, c.sources.from_flag("lcm.url", "--lcm");
  }
  if (f.ros2_option->count()) {
    c.ros2_enabled = f.ros2;
    c.sources.from_flag("ros2.enabled", "--ros2");
  }
  if (f.standby_option->count()) {
    c.standby = f.standby;
    c.sources.from_flag("service.standby", "--standby");
  }
  if (f.shard_option->count() && f.shard) {
    c.shard = ShardMode::Auto;
    c.sources.from_flag("service.shard", "--shard");
  }
  if (f.foxglove->count()) {
    c.foxglove_enabled = true;
    c.sources.from_flag("foxglove.enabled", "--foxglove");
    if (!f.foxglove_port.empty()) {
      try {
        c.foxglove_port = number<std::uint16_t>(f.foxglove_port);
      } catch (const BadValue&) {
        throw ConfigError("--foxglove: \"" + f.foxglove_port + "\" is not a port number (0..65535)");
      }
      c.sources.from_flag("foxglove.port", "--foxglove");
    }
  }
}

}  // namespace

CommandLine parse_command_line(int argc, const char* const* argv) {
  CLI::App app{"dualposed: integrates dual twists from DDS (and LCM) into poses on every parameterization topic"};
  Flags flags;
  add_flags(app, flags);
  CommandLine out;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    out.exit_code = app.exit(e);
    out.exit_now = true;
    return out;
  } catch (const CLI::CallForVersion& e) {
    out.exit_code = app.exit(e);
    out.exit_now = true;
    return out;
  } catch (const CLI::ParseError& e) {
    throw ConfigError(std::string(e.what()) + " (see --help)");
  }

  ServiceConfig& c = out.config;
  if (!flags.config_file.empty()) c = load_config(flags.config_file);
  apply_flags(flags, c);
  if (c.instance.empty()) c.instance = default_instance();
  validate(c);
  if (flags.print_config) {
    std::cout << to_toml(c);
    out.exit_now = true;
  }
  return out;
}

}  // namespace dualpose::service
