#include "config.hpp"

#include <toml++/toml.h>
#include <CLI/CLI.hpp>

#include <arpa/inet.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace dualpose::service {
namespace {

/// integrator.max_gap_s <-> IntegratorConfig::max_gap_ns. In long double (64-bit mantissa) the
/// product rounds to the nearest ns and ns / 1e9 prints back as the double that was read, so
/// --print-config gives the gap back to the nanosecond over the whole range; in double, gaps beyond
/// ~1e6 s came back some ns off (found by tests/fuzz/config).
std::int64_t gap_ns(double seconds) {
  return static_cast<std::int64_t>(std::llroundl(static_cast<long double>(seconds) * 1e9L));
}
double gap_seconds(std::int64_t ns) { return static_cast<double>(static_cast<long double>(ns) / 1e9L); }

std::string where(const toml::source_region& src) {
  std::ostringstream os;
  if (src.path) os << *src.path << ':';
  os << src.begin.line << ':' << src.begin.column << ": ";
  return os.str();
}

/// One TOML table: typed getters that remember which keys were read, so that finish() can reject
/// the rest (typos) with their position.
class Section {
 public:
  Section(const toml::table* table, std::string name) : table_(table), name_(std::move(name)) {}

  template <class T>
  bool get(std::string_view key, T& out) {
    const toml::node* node = find(key);
    if (node == nullptr) return false;
    if constexpr (std::is_same_v<T, std::string>) {
      if (!node->is_string()) fail(*node, key, "must be a string");
      out = *node->value<std::string>();
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!node->is_boolean()) fail(*node, key, "must be true or false");
      out = *node->value<bool>();
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!node->is_number()) fail(*node, key, "must be a number");
      out = *node->value<double>();
    } else {
      if (!node->is_integer()) fail(*node, key, "must be an integer");
      const std::int64_t v = *node->value<std::int64_t>();
      if (v < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
          static_cast<std::uint64_t>(std::max<std::int64_t>(v, 0)) > std::numeric_limits<T>::max())
        fail(*node, key, "is out of range");
      out = static_cast<T>(v);
    }
    return true;
  }

  /// An array of strings or integers.
  template <class T>
  bool get_array(std::string_view key, std::vector<T>& out) {
    const toml::node* node = find(key);
    if (node == nullptr) return false;
    const toml::array* arr = node->as_array();
    if (arr == nullptr) fail(*node, key, "must be an array");
    out.clear();
    for (const toml::node& item : *arr) {
      auto v = item.value<T>();
      if (!v || (std::is_integral_v<T> && !item.is_integer()))
        fail(item, key, std::is_integral_v<T> ? "must hold integers" : "must hold strings");
      out.push_back(*v);
    }
    return true;
  }

  /// A sub-table; absent gives an empty section.
  Section sub(std::string_view key) {
    const toml::node* node = find(key);
    if (node != nullptr && !node->is_table()) fail(*node, key, "must be a table");
    return Section(node ? node->as_table() : nullptr,
                   name_.empty() ? std::string(key) : name_ + "." + std::string(key));
  }

  /// An enumerated string key, parsed by `parse` (nullopt = not one of `allowed`).
  template <class T, class Parse>
  void get_enum(std::string_view key, T& out, Parse parse, std::string_view allowed) {
    const toml::node* node = find(key);
    if (node == nullptr) return;
    if (!node->is_string()) fail(*node, key, "must be a string");
    const auto v = parse(*node->value<std::string_view>());
    if (!v) fail(*node, key, "must be one of " + std::string(allowed));
    out = *v;
  }

  [[noreturn]] void fail(const toml::node& node, std::string_view key, std::string_view what) const {
    throw ConfigError(where(node.source()) + qualified(key) + " " + std::string(what));
  }

  void finish() const {
    if (table_ == nullptr) return;
    for (const auto& [key, node] : *table_)
      if (!used_.count(std::string(key.str())))
        throw ConfigError(where(key.source()) + "unknown key " + qualified(key.str()));
  }

 private:
  const toml::node* find(std::string_view key) {
    if (table_ == nullptr) return nullptr;
    const toml::node* node = table_->get(key);
    if (node != nullptr) used_.insert(std::string(key));
    return node;
  }
  std::string qualified(std::string_view key) const {
    return name_.empty() ? std::string(key) : name_ + "." + std::string(key);
  }

  const toml::table* table_;
  std::string name_;
  std::set<std::string> used_;
};

constexpr std::string_view kMethods = "cayley-rk4, cayley-exact, rodrigues-rk4";
constexpr std::string_view kHolds = "forward, backward, linear, cubic";
constexpr std::string_view kDurabilities = "volatile, transient-local";
constexpr std::string_view kLevels = "trace, debug, info, warn, error, critical, off";
constexpr std::string_view kKinds = "dual_quaternion, dual_tensor, position_quaternion, rodrigues, screw";

std::vector<dds::PoseKind> parse_topics(const std::vector<std::string>& names) {
  std::vector<dds::PoseKind> kinds;
  for (const std::string& n : names) {
    auto k = dds::parse_pose_kind(n);
    if (!k) throw ConfigError("topics: \"" + n + "\" is not one of " + std::string(kKinds));
    if (std::find(kinds.begin(), kinds.end(), *k) == kinds.end()) kinds.push_back(*k);
  }
  return kinds;
}

void parse_initial(Section s, Pose& initial) {
  std::vector<double> position{0, 0, 0}, orientation{1, 0, 0, 0};
  const bool has_p = s.get_array("position", position);
  const bool has_q = s.get_array("orientation", orientation);
  s.finish();
  if (!has_p && !has_q) return;
  if (position.size() != 3) throw ConfigError("integrator.initial.position: needs 3 numbers [x, y, z]");
  if (orientation.size() != 4) throw ConfigError("integrator.initial.orientation: needs 4 numbers [w, x, y, z]");
  const Eigen::Quaterniond q(orientation[0], orientation[1], orientation[2], orientation[3]);
  const Eigen::Vector3d p(position[0], position[1], position[2]);
  // Same tolerance as the JSON input forms: a unit quaternion to 1e-6.
  if (!q.coeffs().allFinite() || !p.allFinite() || std::abs(q.norm() - 1.0) > 1e-6)
    throw ConfigError("integrator.initial: orientation must be a unit quaternion (w, x, y, z) and all values finite");
  initial = Pose::from_rotation_position(q.normalized(), p);
}

// ---- [ros2]: the ROS 2 profile (service/ros2/). Its keys and flags, all in this one block. ----

void parse_ros2(Section s, ServiceConfig& c) {
  s.get("enabled", c.ros2_enabled);
  s.get("namespace", c.ros2_namespace);
  s.get("world_frame", c.ros2_world_frame);
  s.finish();
}

void validate_ros2(const ServiceConfig& c) {
  if (const char* why = ros2::topic_path_error(c.ros2_namespace))
    throw ConfigError("ros2.namespace: \"" + c.ros2_namespace + "\" " + why +
                      " (a ROS 2 namespace without its leading '/', e.g. \"dualpose\" or \"lab/arm\")");
  if (ros2::ros_topic(ros2::TopicNames(c.ros2_namespace).twist()).size() > ros2::kMaxTopicName)
    throw ConfigError("ros2.namespace: too long for ROS 2 topic names (" + std::to_string(ros2::kMaxTopicName) +
                      " characters)");
  if (const char* why = ros2::frame_id_error(c.ros2_world_frame))
    throw ConfigError("ros2.world_frame: \"" + c.ros2_world_frame + "\" " + why + " (a tf frame id, e.g. \"world\")");
}

toml::table ros2_toml(const ServiceConfig& c) {
  return toml::table{{"enabled", c.ros2_enabled}, {"namespace", c.ros2_namespace}, {"world_frame", c.ros2_world_frame}};
}

struct Ros2Flags {
  bool on = false;
  std::string ns, world_frame;
  CLI::Option *o_on = nullptr, *o_ns = nullptr, *o_world = nullptr;

  void add(CLI::App& app) {
    o_on =
        app.add_flag("--ros2", on, "ros2.enabled: turn the ROS 2 profile on (rt/<ns>/twist in; rt/tf, odometry out)");
    o_ns = app.add_option("--ros2-namespace", ns, "ros2.namespace: ROS 2 namespace of the profile's topics");
    o_world = app.add_option("--ros2-world-frame", world_frame, "ros2.world_frame: tf parent frame of every body");
  }
  void apply(ServiceConfig& c) const {
    if (o_on->count()) c.ros2_enabled = on;
    if (o_ns->count()) c.ros2_namespace = ns;
    if (o_world->count()) c.ros2_world_frame = world_frame;
  }
};

// ---- end of [ros2] ----

void parse_into(const toml::table& root, ServiceConfig& c) {
  Section top(&root, "");
  {
    Section s = top.sub("dds");
    std::int64_t domain = -1;
    if (s.get("domain", domain)) {
      // DDS domain ids are 0..232 (the RTPS port mapping); DDS_DOMAIN_DEFAULT is not a number here.
      if (domain < 0 || domain > 232) throw ConfigError("dds.domain: must be in 0..232, got " + std::to_string(domain));
      c.domain = static_cast<std::uint32_t>(domain);
    }
    s.get("prefix", c.prefix);
    s.get("instance", c.instance);
    s.get("twist_depth", c.twist_depth);
    s.get_enum("twist_durability", c.twist_durability, dds::parse_durability, kDurabilities);
    std::vector<std::string> topics;
    if (s.get_array("topics", topics)) c.topics = parse_topics(topics);
    s.get_array("rodrigues_orders", c.rodrigues_orders);
    s.get("coalesce_us", c.coalesce_us);
    s.finish();
  }
  {
    Section s = top.sub("integrator");
    IntegratorConfig& ic = c.integrator;
    s.get_enum(
        "method", ic.method, [](std::string_view v) { return parse_method(v); }, kMethods);
    s.get_enum(
        "hold", ic.hold, [](std::string_view v) { return parse_hold(v); }, kHolds);
    s.get_enum(
        "gap_policy", ic.gap_policy, [](std::string_view v) { return parse_gap_policy(v); }, "reset, hold");
    s.get("order", ic.order);
    s.get("max_step_s", ic.max_step_s);
    s.get("max_step_angle", ic.max_step_angle);
    double gap_s = 0;
    if (s.get("max_gap_s", gap_s)) {
      if (!(gap_s > 0 && gap_s < 9e9) || gap_ns(gap_s) < 1)
        throw ConfigError("integrator.max_gap_s: must be at least 1e-9 (1 ns) and below 9e9");
      ic.max_gap_ns = gap_ns(gap_s);
    }
    s.get("max_angular_rate", ic.max_angular_rate);
    s.get("max_linear_rate", ic.max_linear_rate);
    parse_initial(s.sub("initial"), ic.initial);
    s.finish();
  }
  {
    Section s = top.sub("service");
    s.get("max_bodies", c.max_bodies);
    s.get("status_period_s", c.status_period_s);
    s.get("shutdown_ack_timeout_s", c.shutdown_ack_timeout_s);
    s.finish();
  }
  {
    Section s = top.sub("log");
    s.get("level", c.log_level);
    s.get("queue_size", c.log_queue_size);
    s.get("reject_interval_s", c.reject_log_interval_s);
    s.finish();
  }
  {
    Section s = top.sub("lcm");
    s.get("enabled", c.lcm_enabled);
    s.get("url", c.lcm_url);
    s.finish();
  }
  parse_ros2(top.sub("ros2"), c);
  // ---- [foxglove] (issue 11) ----
  {
    Section s = top.sub("foxglove");
    s.get("enabled", c.foxglove_enabled);
    s.get("bind", c.foxglove_bind);
    s.get("port", c.foxglove_port);
    s.get("client_queue", c.foxglove_client_queue);
    s.finish();
  }
  // ---- [foxglove] end ----
  top.finish();
}

std::string default_instance() {
  char host[256] = {};
  if (::gethostname(host, sizeof(host) - 1) != 0) return "dualposed";
  return std::string("dualposed@") + host;
}

bool valid_level(std::string_view l) {
  for (std::string_view v : {"trace", "debug", "info", "warn", "error", "critical", "off"})
    if (l == v) return true;
  return false;
}

}  // namespace

ServiceConfig parse_config(std::string_view toml_text, std::string_view source) {
  ServiceConfig c;
  try {
    const toml::table root = toml::parse(toml_text, source);
    parse_into(root, c);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ':' << e.source().begin.line << ':' << e.source().begin.column << ": " << e.description();
    throw ConfigError(os.str());
  }
  return c;
}

ServiceConfig load_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot read config file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_config(text.str(), path);
}

void validate(const ServiceConfig& c) {
  if (c.prefix.empty()) throw ConfigError("dds.prefix: must not be empty");
  if (c.instance.size() > dds::kMaxBodyLength) throw ConfigError("dds.instance: at most 63 bytes");
  if (c.twist_depth < 1) throw ConfigError("dds.twist_depth: must be >= 1, got " + std::to_string(c.twist_depth));
  if (c.topics.empty()) throw ConfigError("dds.topics: at least one pose topic is needed");
  if (!(c.coalesce_us >= 0 && c.coalesce_us <= 100000)) throw ConfigError("dds.coalesce_us: must be in [0, 100000]");
  const bool rodrigues = std::find(c.topics.begin(), c.topics.end(), dds::PoseKind::Rodrigues) != c.topics.end();
  if (rodrigues && c.rodrigues_orders.empty())
    throw ConfigError("dds.rodrigues_orders: at least one order when the rodrigues topic is on");
  for (int n : c.rodrigues_orders)
    if (n < 1 || n > 16) throw ConfigError("dds.rodrigues_orders: orders are 1..16, got " + std::to_string(n));
  if (c.max_bodies < 1) throw ConfigError("service.max_bodies: must be >= 1");
  if (!(c.status_period_s >= 0.01 && c.status_period_s <= 3600))
    throw ConfigError("service.status_period_s: must be in [0.01, 3600]");
  if (!(c.shutdown_ack_timeout_s >= 0 && c.shutdown_ack_timeout_s <= 60))
    throw ConfigError("service.shutdown_ack_timeout_s: must be in [0, 60]");
  if (!valid_level(c.log_level))
    throw ConfigError("log.level: \"" + c.log_level + "\" is not one of " + std::string(kLevels));
  if (c.log_queue_size < 16) throw ConfigError("log.queue_size: must be >= 16");
  if (!(c.reject_log_interval_s >= 0)) throw ConfigError("log.reject_interval_s: must be >= 0");
  if (c.lcm_url.empty()) throw ConfigError("lcm.url: must not be empty");
  validate_ros2(c);
  // ---- [foxglove] (issue 11) ----
  in6_addr address{};
  if (::inet_pton(AF_INET, c.foxglove_bind.c_str(), &address) != 1 &&
      ::inet_pton(AF_INET6, c.foxglove_bind.c_str(), &address) != 1)
    throw ConfigError("foxglove.bind: \"" + c.foxglove_bind +
                      "\" is not an IPv4 or IPv6 address (e.g. 127.0.0.1, ::1)");
  if (c.foxglove_client_queue < 1) throw ConfigError("foxglove.client_queue: must be >= 1");
  // ---- [foxglove] end ----
  try {
    // The integrator validates its own configuration: build one body to hear about it now, at
    // start, rather than at the first twist.
    BodyIntegrator probe(c.integrator);
    (void)probe;
  } catch (const std::exception& e) {
    throw ConfigError(std::string("integrator: ") + e.what());
  }
}

std::string to_toml(const ServiceConfig& c) {
  toml::array topics, orders;
  for (dds::PoseKind k : c.topics) topics.push_back(dds::to_string(k));
  for (int n : c.rodrigues_orders) orders.push_back(n);
  toml::table d{{"prefix", c.prefix},
                {"instance", c.instance},
                {"twist_depth", c.twist_depth},
                {"twist_durability", dds::to_string(c.twist_durability)},
                {"topics", topics},
                {"rodrigues_orders", orders},
                {"coalesce_us", c.coalesce_us}};
  if (c.domain) d.insert("domain", static_cast<std::int64_t>(*c.domain));
  const IntegratorConfig& ic = c.integrator;
  const Eigen::Vector3d p = ic.initial.position();
  const Eigen::Quaterniond q = ic.initial.rotation();
  toml::table integ{{"method", to_string(ic.method)},
                    {"hold", to_string(ic.hold)},
                    {"order", ic.order},
                    {"max_step_s", ic.max_step_s},
                    {"max_step_angle", ic.max_step_angle},
                    {"max_gap_s", gap_seconds(ic.max_gap_ns)},
                    {"gap_policy", to_string(ic.gap_policy)},
                    {"max_angular_rate", ic.max_angular_rate},
                    {"max_linear_rate", ic.max_linear_rate},
                    {"initial", toml::table{{"position", toml::array{p.x(), p.y(), p.z()}},
                                            {"orientation", toml::array{q.w(), q.x(), q.y(), q.z()}}}}};
  toml::table root{{"dds", d},
                   {"integrator", integ},
                   {"service", toml::table{{"max_bodies", static_cast<std::int64_t>(c.max_bodies)},
                                           {"status_period_s", c.status_period_s},
                                           {"shutdown_ack_timeout_s", c.shutdown_ack_timeout_s}}},
                   {"log", toml::table{{"level", c.log_level},
                                       {"queue_size", static_cast<std::int64_t>(c.log_queue_size)},
                                       {"reject_interval_s", c.reject_log_interval_s}}},
                   {"lcm", toml::table{{"enabled", c.lcm_enabled}, {"url", c.lcm_url}}},
                   {"ros2", ros2_toml(c)},
                   // [foxglove] (issue 11)
                   {"foxglove", toml::table{{"enabled", c.foxglove_enabled},
                                            {"bind", c.foxglove_bind},
                                            {"port", static_cast<std::int64_t>(c.foxglove_port)},
                                            {"client_queue", static_cast<std::int64_t>(c.foxglove_client_queue)}}}};
  std::ostringstream os;
  os << root << '\n';
  return os.str();
}

CommandLine parse_command_line(int argc, const char* const* argv) {
  CLI::App app{"dualposed: integrates dual twists from DDS (and LCM) into poses on every parameterization topic"};
  std::string config_file, prefix, instance, method, hold, durability, log_level, lcm_url, orders_text, topics_text;
  std::uint32_t domain = 0, max_bodies = 0;
  int order = 0;
  std::int32_t depth = 0;
  double coalesce_us = 0;
  bool print_config = false;
  app.add_option("--config", config_file, "TOML configuration file (keys: deploy/dualposed.toml)");
  auto* o_domain = app.add_option("--domain", domain, "dds.domain: DDS domain id (default: CYCLONEDDS_URI's, else 0)");
  auto* o_prefix = app.add_option("--prefix", prefix, "dds.prefix: topic prefix (default dualpose/)");
  auto* o_instance = app.add_option("--instance", instance, "dds.instance: key of the status topic");
  auto* o_depth = app.add_option("--twist-depth", depth, "dds.twist_depth: keep-last depth of the twist reader");
  auto* o_dur = app.add_option("--twist-durability", durability, "dds.twist_durability: volatile | transient-local");
  auto* o_topics = app.add_option("--topics", topics_text, "dds.topics: comma-separated pose topics to publish");
  auto* o_orders =
      app.add_option("--rodrigues-orders", orders_text, "dds.rodrigues_orders: comma-separated orders, e.g. 1,2");
  auto* o_coalesce =
      app.add_option("--coalesce-us", coalesce_us, "dds.coalesce_us: pose-write coalescing window, us (0: off)");
  auto* o_method = app.add_option("--method", method, "integrator.method: cayley-rk4 | cayley-exact | rodrigues-rk4");
  auto* o_hold = app.add_option("--hold", hold, "integrator.hold: forward | backward | linear | cubic");
  auto* o_order = app.add_option("--order", order, "integrator.order: Cayley order n (1..16)");
  auto* o_bodies = app.add_option("--max-bodies", max_bodies, "service.max_bodies");
  auto* o_level =
      app.add_option("--log-level", log_level, "log.level: trace | debug | info | warn | error | critical | off");
  auto* o_lcm =
      app.add_option("--lcm", lcm_url, "turn the LCM bridge on (lcm.enabled), optionally with its URL (lcm.url)")
          ->expected(0, 1);
  Ros2Flags ros2_flags;
  ros2_flags.add(app);
  // [foxglove] (issue 11)
  std::string foxglove_port;
  auto* o_foxglove = app.add_option("--foxglove", foxglove_port,
                                    "turn the Foxglove WebSocket server and web view on (foxglove.enabled), optionally "
                                    "with its port (foxglove.port, default 8765)")
                         ->expected(0, 1);
  app.add_flag("--print-config", print_config, "print the effective configuration as TOML and exit");
  app.set_version_flag("--version", "dualposed 0.1.0");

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
  if (!config_file.empty()) c = load_config(config_file);
  auto split = [](const std::string& text) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');)
      if (!item.empty()) parts.push_back(item);
    return parts;
  };
  if (o_domain->count()) {
    if (domain > 232) throw ConfigError("--domain: must be in 0..232");
    c.domain = domain;
  }
  if (o_prefix->count()) c.prefix = prefix;
  if (o_instance->count()) c.instance = instance;
  if (o_depth->count()) c.twist_depth = depth;
  if (o_dur->count()) {
    auto d = dds::parse_durability(durability);
    if (!d) throw ConfigError("--twist-durability: \"" + durability + "\" is not one of " + std::string(kDurabilities));
    c.twist_durability = *d;
  }
  if (o_topics->count()) c.topics = parse_topics(split(topics_text));
  if (o_coalesce->count()) c.coalesce_us = coalesce_us;
  if (o_orders->count()) {
    c.rodrigues_orders.clear();
    for (const std::string& s : split(orders_text)) {
      std::size_t used = 0;
      int n = 0;
      try {
        n = std::stoi(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != s.size()) throw ConfigError("--rodrigues-orders: \"" + s + "\" is not an integer");
      c.rodrigues_orders.push_back(n);
    }
  }
  if (o_method->count()) {
    auto m = parse_method(method);
    if (!m) throw ConfigError("--method: \"" + method + "\" is not one of " + std::string(kMethods));
    c.integrator.method = *m;
  }
  if (o_hold->count()) {
    auto h = parse_hold(hold);
    if (!h) throw ConfigError("--hold: \"" + hold + "\" is not one of " + std::string(kHolds));
    c.integrator.hold = *h;
  }
  if (o_order->count()) c.integrator.order = order;
  if (o_bodies->count()) c.max_bodies = max_bodies;
  if (o_level->count()) c.log_level = log_level;
  if (o_lcm->count()) {
    c.lcm_enabled = true;
    if (!lcm_url.empty()) c.lcm_url = lcm_url;
  }
  ros2_flags.apply(c);
  // [foxglove] (issue 11)
  if (o_foxglove->count()) {
    c.foxglove_enabled = true;
    if (!foxglove_port.empty()) {
      std::size_t used = 0;
      long port = -1;
      try {
        port = std::stol(foxglove_port, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != foxglove_port.size() || port < 0 || port > 65535)
        throw ConfigError("--foxglove: \"" + foxglove_port + "\" is not a port number (0..65535)");
      c.foxglove_port = static_cast<std::uint16_t>(port);
    }
  }
  if (c.instance.empty()) c.instance = default_instance();
  validate(c);
  if (print_config) {
    std::cout << to_toml(c);
    out.exit_now = true;
  }
  return out;
}

}  // namespace dualpose::service
