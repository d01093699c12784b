// Reading the TOML file: types, shapes and names of values, each error at its file position.
// Ranges are config_validate.cpp's (they apply to flags too).
#include "config/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "wire/enum_text.hpp"

namespace dualpose::service {
namespace {

/// "path:line:column" of a TOML node.
std::string position(const toml::source_region& src) {
  std::ostringstream os;
  if (src.path) os << *src.path << ':';
  os << src.begin.line << ':' << src.begin.column;
  return os.str();
}

/// One TOML table: typed getters that remember which keys were read (so that finish() can reject
/// the rest, typos, with their position) and where each value is (ServiceConfig::sources).
class Section {
 public:
  Section(const toml::table* table, std::string name, ConfigSources& sources)
      : table_(table), name_(std::move(name)), sources_(sources) {}

  /// An integer node as T, failing with the key when it does not fit.
  template <class T>
  T integer_in_range(const toml::node& node, std::string_view key) {
    const std::int64_t v = *node.value<std::int64_t>();
    if (v < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
        static_cast<std::uint64_t>(std::max<std::int64_t>(v, 0)) > std::numeric_limits<T>::max())
      fail(node, key, "is out of range");
    return static_cast<T>(v);
  }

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
      out = integer_in_range<T>(*node, key);
    }
    return true;
  }

  /// An array of strings, integers or numbers.
  template <class T>
  bool get_array(std::string_view key, std::vector<T>& out) {
    return for_each_item(key, out, [&](const toml::node& item) {
      // The type is checked before value<T>(): toml++ converts a float such as 9e91 to an integer
      // type without a range check, which is undefined behaviour (found by the config fuzzer).
      if constexpr (std::is_integral_v<T>) {
        if (!item.is_integer()) fail(item, key, "must hold integers");
        out.push_back(integer_in_range<T>(item, key));
      } else if constexpr (std::is_floating_point_v<T>) {
        if (!item.is_number()) fail(item, key, "must hold numbers");
        out.push_back(*item.value<T>());
      } else {
        if (!item.is_string()) fail(item, key, "must hold strings");
        out.push_back(*item.value<T>());
      }
    });
  }

  /// An array of names of E, each parsed by its table; repeats are dropped.
  template <class E>
  bool get_enum_array(std::string_view key, std::vector<E>& out) {
    return for_each_item(key, out, [&](const toml::node& item) {
      const std::optional<E> v = item.is_string() ? parse_enum<E>(*item.value<std::string_view>()) : std::nullopt;
      if (!v) fail(item, key, "must hold names, each one of " + wire::joined_enum_names<E>());
      if (std::find(out.begin(), out.end(), *v) == out.end()) out.push_back(*v);
    });
  }

  /// A name of E, parsed by its table.
  template <class E>
  void get_enum(std::string_view key, E& out) {
    const toml::node* node = find(key);
    if (node == nullptr) return;
    if (!node->is_string()) fail(*node, key, "must be a string");
    const auto v = parse_enum<E>(*node->value<std::string_view>());
    if (!v) fail(*node, key, "must be one of " + wire::joined_enum_names<E>());
    out = *v;
  }

  /// A sub-table; absent gives an empty section.
  Section sub(std::string_view key) {
    const toml::node* node = find(key);
    if (node != nullptr && !node->is_table()) fail(*node, key, "must be a table");
    return Section(node ? node->as_table() : nullptr, qualified(key), sources_);
  }

  /// The node of a key already read (for checks across the values of a table).
  const toml::node* node(std::string_view key) const { return table_ ? table_->get(key) : nullptr; }

  [[noreturn]] void fail(const toml::node& node, std::string_view key, std::string_view what) const {
    throw ConfigError(position(node.source()) + ": " + qualified(key) + " " + std::string(what));
  }

  void finish() const {
    if (table_ == nullptr) return;
    for (const auto& [key, node] : *table_)
      if (!used_.count(std::string(key.str())))
        throw ConfigError(position(key.source()) + ": unknown key " + qualified(key.str()));
  }

  std::string qualified(std::string_view key) const {
    return name_.empty() ? std::string(key) : name_ + "." + std::string(key);
  }

 private:
  const toml::node* find(std::string_view key) {
    if (table_ == nullptr) return nullptr;
    const toml::node* node = table_->get(key);
    if (node != nullptr) {
      used_.insert(std::string(key));
      sources_.from_file(qualified(key), position(node->source()));
    }
    return node;
  }

  /// `out` cleared, then f(item) for each item of the array at `key`; false if it is absent.
  template <class T, class F>
  bool for_each_item(std::string_view key, std::vector<T>& out, F&& f) {
    const toml::node* node = find(key);
    if (node == nullptr) return false;
    const toml::array* arr = node->as_array();
    if (arr == nullptr) fail(*node, key, "must be an array");
    out.clear();
    for (const toml::node& item : *arr) f(item);
    return true;
  }

  const toml::table* table_;
  std::string name_;
  ConfigSources& sources_;
  std::set<std::string> used_;
};

void parse_initial(Section s, Pose& initial) {
  std::vector<double> position{0, 0, 0}, orientation{1, 0, 0, 0};
  const bool has_p = s.get_array("position", position);
  const bool has_q = s.get_array("orientation", orientation);
  s.finish();
  if (has_p && position.size() != 3) s.fail(*s.node("position"), "position", "needs 3 numbers [x, y, z]");
  if (has_q && orientation.size() != 4) s.fail(*s.node("orientation"), "orientation", "needs 4 numbers [w, x, y, z]");
  if (!has_p && !has_q) return;
  const Eigen::Quaterniond q(orientation[0], orientation[1], orientation[2], orientation[3]);
  const Eigen::Vector3d p(position[0], position[1], position[2]);
  if (!p.allFinite()) s.fail(*s.node("position"), "position", "must be finite");
  // Same tolerance as the JSON input forms: a unit quaternion to 1e-6.
  if (has_q && (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6))
    s.fail(*s.node("orientation"), "orientation", "must be a finite unit quaternion (w, x, y, z)");
  initial = Pose::from_rotation_position(q.normalized(), p);
}

void parse_dds(Section s, ServiceConfig& c) {
  std::uint32_t domain = 0;
  if (s.get("domain", domain)) c.domain = domain;
  s.get("prefix", c.prefix);
  s.get("instance", c.instance);
  s.get("twist_depth", c.twist_depth);
  s.get_enum("twist_durability", c.twist_durability);
  s.get_enum_array("topics", c.topics);
  s.get_array("rodrigues_orders", c.rodrigues_orders);
  s.get("coalesce_us", c.coalesce_us);
  s.get("liveliness_lease_s", c.liveliness_lease_s);
  s.finish();
}

void parse_integrator(Section s, IntegratorConfig& ic, HistoryConfig& hc) {
  s.get_enum("method", ic.method);
  s.get_enum("hold", ic.hold);
  s.get_enum("gap_policy", ic.gap_policy);
  s.get("order", ic.order);
  s.get("max_step_s", ic.max_step_s);
  s.get("max_step_angle", ic.max_step_angle);
  double gap_s = 0;
  if (s.get("max_gap_s", gap_s)) {
    // Checked here, not in validate(): beyond ~9.2e9 s the nanoseconds would not fit an int64.
    if (!(gap_s > 0 && gap_s < 9e9) || gap_ns(gap_s) < 1)
      s.fail(*s.node("max_gap_s"), "max_gap_s", "must be at least 1e-9 (1 ns) and below 9e9");
    ic.max_gap_ns = gap_ns(gap_s);
  }
  s.get("max_angular_rate", ic.max_angular_rate);
  s.get("max_linear_rate", ic.max_linear_rate);
  s.get("history_s", hc.history_s);
  s.get("history_max_samples", hc.max_samples);
  s.get("reorder_window_s", hc.reorder_window_s);
  parse_initial(s.sub("initial"), ic.initial);
  s.finish();
}

void parse_into(const toml::table& root, ServiceConfig& c) {
  Section top(&root, "", c.sources);
  parse_dds(top.sub("dds"), c);
  parse_integrator(top.sub("integrator"), c.integrator, c.history);
  {
    Section s = top.sub("service");
    s.get("max_bodies", c.max_bodies);
    s.get("status_period_s", c.status_period_s);
    s.get("shutdown_ack_timeout_s", c.shutdown_ack_timeout_s);
    s.get("checkpoint", c.checkpoint);
    s.get("checkpoint_period_s", c.checkpoint_period_s);
    s.get("standby", c.standby);
    s.get_enum("shard", c.shard);
    s.get("body_idle_s", c.body_idle_s);
    s.get("record", c.record);
    s.get("record_max_bytes", c.record_max_bytes);
    s.get("record_keep_files", c.record_keep_files);
    s.finish();
  }
  {
    Section s = top.sub("log");
    s.get_enum("level", c.log_level);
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
  {
    Section s = top.sub("ros2");
    s.get("enabled", c.ros2_enabled);
    s.get("namespace", c.ros2_namespace);
    s.get("world_frame", c.ros2_world_frame);
    s.get("max_odom_bodies", c.ros2_max_odom_bodies);
    s.finish();
  }
  {
    Section s = top.sub("foxglove");
    s.get("enabled", c.foxglove_enabled);
    s.get("bind", c.foxglove_bind);
    s.get("port", c.foxglove_port);
    s.get("client_queue", c.foxglove_client_queue);
    s.get("max_body_channels", c.foxglove_max_body_channels);
    s.finish();
  }
  top.finish();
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

}  // namespace dualpose::service
