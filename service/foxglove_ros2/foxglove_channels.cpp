#include "foxglove_ros2/foxglove_channels.hpp"

#include "foxglove/foxglove_assets.hpp"
#include "ros2/cdr.hpp"
#include "ros2/convert.hpp"
#include "wire/ros2_names.hpp"

#include <set>
#include <stdexcept>

namespace dualpose::service::ros2 {
namespace {

bool is_primitive(std::string_view t) {
  static const std::set<std::string_view, std::less<>> kPrimitives{"bool",   "byte",    "char",    "int8",   "uint8",
                                                                   "int16",  "uint16",  "int32",   "uint32", "int64",
                                                                   "uint64", "float32", "float64", "string", "wstring"};
  return kPrimitives.count(t) > 0;
}

std::string_view msg_text(const std::string& pkg, const std::string& name) {
  const std::string path = pkg + "/msg/" + name + ".msg";
  for (const foxglove::Asset& a : foxglove::ros2_msg_files())
    if (a.path == path) return a.data;
  throw std::logic_error("ros2: no compiled-in definition " + path);
}

void visit(const std::string& pkg, const std::string& name, bool root, std::set<std::string>& seen, std::string& out) {
  const std::string key = pkg + "/" + name;
  if (!seen.insert(key).second) return;
  const std::string_view text = msg_text(pkg, name);
  if (!root) out += "\n" + std::string(80, '=') + "\nMSG: " + key + "\n";
  out += text;
  std::size_t from = 0;
  while (from < text.size()) {
    const std::size_t eol = std::min(text.find('\n', from), text.size());
    std::string_view line = text.substr(from, eol - from);
    from = eol + 1;
    line = line.substr(0, line.find('#'));
    const std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string_view::npos) continue;
    std::string_view type = line.substr(start, line.find_first_of(" \t", start) - start);
    type = type.substr(0, type.find('['));   // arrays and sequences
    type = type.substr(0, type.find("<="));  // bounded strings
    if (is_primitive(type)) continue;
    const std::size_t slash = type.find('/');
    const std::size_t last = type.rfind('/');
    const std::string dep_pkg = slash == std::string_view::npos ? pkg : std::string(type.substr(0, slash));
    const std::string dep_name(last == std::string_view::npos ? type : type.substr(last + 1));
    if (dep_pkg == "builtin_interfaces" && (dep_name == "Time" || dep_name == "Duration")) continue;
    visit(dep_pkg, dep_name, false, seen, out);
  }
}

class TfChannel final : public foxglove::Channel {
 public:
  explicit TfChannel(std::string world_frame) : world_(std::move(world_frame)) {
    spec_ = {"/tf", "cdr", "tf2_msgs/msg/TFMessage", "ros2msg", ros2msg_definition("tf2_msgs/msg/TFMessage")};
  }
  const foxglove::ChannelSpec& spec() const noexcept override { return spec_; }
  Feed feed() const noexcept override { return Feed::Poses; }
  /// One TFMessage a batch; the bodies rt/tf leaves out (TfOdomSink's rule) are left out here too.
  void encode(std::span<const PoseRing::Entry> batch, foxglove::Messages& out) override {
    transforms_.clear();
    for (const PoseRing::Entry& e : batch) {
      Time stamp;
      if (!has_transform(e.body.view()) || !to_ros_time(e.stamp_ns, stamp)) continue;
      fill(transforms_.emplace_back(), stamp, world_.c_str(), e.body.data, e.pose);
    }
    if (transforms_.empty()) return;
    TFMessage m{};
    m.transforms._maximum = m.transforms._length = static_cast<std::uint32_t>(transforms_.size());
    m.transforms._buffer = transforms_.data();
    m.transforms._release = false;
    const std::span<const std::byte> bytes = encoder_.encode(m);
    out.add(static_cast<std::uint64_t>(batch.back().stamp_ns),
            std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  }

 private:
  bool has_transform(std::string_view body) const noexcept {
    return body != world_ && wire::ros2::frame_id_error(body) == nullptr;
  }

  std::string world_;
  foxglove::ChannelSpec spec_;
  std::vector<TransformStamped> transforms_;  // point into the batch's names and world_
  CdrEncoder encoder_;
};

/// One body's nav_msgs/msg/Odometry, the messages of rt/<ns>/<body>/odom (TfOdomSink's): a
/// message per pose update that carries its sample's twist (a catch-up or a set pose has none,
/// and is not sent, as on DDS).
class OdometryChannel final : public foxglove::Channel {
 public:
  OdometryChannel(foxglove::ChannelSpec spec, std::string world_frame, std::string_view body)
      : spec_(std::move(spec)), world_(std::move(world_frame)), body_(body) {}
  const foxglove::ChannelSpec& spec() const noexcept override { return spec_; }
  Feed feed() const noexcept override { return Feed::Poses; }
  void encode(std::span<const PoseRing::Entry> batch, foxglove::Messages& out) override {
    for (const PoseRing::Entry& e : batch) {
      Time stamp;
      if (!e.has_twist || !to_ros_time(e.stamp_ns, stamp)) continue;
      fill(odometry_, stamp, world_.c_str(), body_.c_str(), e.pose, body_twist(e.pose, e.twist, e.frame));
      const std::span<const std::byte> bytes = encoder_.encode(odometry_);
      out.add(static_cast<std::uint64_t>(e.stamp_ns),
              std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    }
  }

 private:
  foxglove::ChannelSpec spec_;
  std::string world_;
  std::string body_;
  Odometry odometry_{};  // points into world_ and body_
  CdrEncoder encoder_;
};

class OdometryChannels final : public foxglove::BodyChannels {
 public:
  explicit OdometryChannels(const SinkOptions& options)
      : names_(options.ns), world_(options.world_frame), schema_(ros2msg_definition("nav_msgs/msg/Odometry")) {}
  std::unique_ptr<foxglove::Channel> make(std::string_view body) override {
    const std::string topic = names_.odom(body);
    if (topic.empty()) return nullptr;  // as rt/<ns>/<body>/odom: TfOdomSink counts it
    return std::make_unique<OdometryChannel>(
        foxglove::ChannelSpec{wire::ros2::ros_topic(topic), "cdr", "nav_msgs/msg/Odometry", "ros2msg", schema_}, world_,
        body);
  }

 private:
  wire::ros2::TopicNames names_;
  std::string world_;
  std::string schema_;
};

}  // namespace

std::string ros2msg_definition(std::string_view type) {
  const std::size_t first = type.find('/');
  const std::size_t last = type.rfind('/');
  if (first == std::string_view::npos) throw std::logic_error("ros2: not a pkg/msg/Name type: " + std::string(type));
  std::set<std::string> seen;
  std::string out;
  visit(std::string(type.substr(0, first)), std::string(type.substr(last + 1)), true, seen, out);
  return out;
}

std::vector<std::unique_ptr<foxglove::Channel>> foxglove_channels(const SinkOptions& options) {
  std::vector<std::unique_ptr<foxglove::Channel>> out;
  out.push_back(std::make_unique<TfChannel>(options.world_frame));
  return out;
}

std::unique_ptr<foxglove::BodyChannels> foxglove_body_channels(const SinkOptions& options) {
  return std::make_unique<OdometryChannels>(options);
}

}  // namespace dualpose::service::ros2
