#include "foxglove/json_channels.hpp"

#include "foxglove/foxglove_assets.hpp"

#include "dds/convert.hpp"
#include "json/pose_json.hpp"
#include "json/pose_schema.hpp"

#include <dualpose/cayley_order.hpp>

namespace dualpose::service::foxglove {
namespace {

using json::Json;

/// The envelope of every pose message: the line of `dualpose integrate` for one form.
Json pose_message_schema(std::string_view title, std::string_view form, Json form_schema) {
  Json properties{{"body", {{"type", "string"}}},
                  {"stamp_ns", {{"type", "integer"}}},
                  {"seq", {{"type", "integer"}, {"minimum", 0}}},
                  {"timestamp", json::time_schema()}};
  properties[std::string(form)] = std::move(form_schema);
  return Json{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
              {"title", title},
              {"type", "object"},
              {"properties", properties},
              {"required", Json::array({"body", "stamp_ns", "seq", "timestamp", form})}};
}

class PoseFormChannel final : public Channel {
 public:
  PoseFormChannel(const std::string& prefix, json::Form form, int order)
      : form_(form), order_(cayley_order(form == json::Form::Rodrigues ? order : 1)) {
    const std::string name(json::form_name(form));
    spec_.topic = prefix + "pose/" + name;
    spec_.schema_name = "dualpose.json." + name;
    if (form == json::Form::Rodrigues) {
      spec_.topic += "/" + std::to_string(order);
      spec_.schema_name += "_" + std::to_string(order);
    }
    spec_.encoding = "json";
    spec_.schema_encoding = "jsonschema";
    spec_.schema = pose_message_schema(spec_.schema_name, name, json::form_schema(form)).dump();
  }
  const ChannelSpec& spec() const noexcept override { return spec_; }
  Feed feed() const noexcept override { return Feed::Poses; }
  void encode(std::span<const PoseRing::Entry> batch, Messages& out) override {
    for (const PoseRing::Entry& e : batch) {
      Json m{{"body", e.body.view()},
             {"stamp_ns", e.stamp_ns},
             {"seq", e.seq},
             {"timestamp", json::time_to_json(e.stamp_ns)}};
      m[std::string(json::form_name(form_))] = json::pose_to_json(e.pose, form_, order_);
      out.add(static_cast<std::uint64_t>(e.stamp_ns), m.dump());
    }
  }

 private:
  json::Form form_;
  const CayleyOrder& order_;
  ChannelSpec spec_;
};

class FrameTransformsChannel final : public Channel {
 public:
  FrameTransformsChannel(const std::string& prefix, std::string world_frame) : world_(std::move(world_frame)) {
    spec_ = {prefix + "tf", "json", "foxglove.FrameTransforms", "jsonschema", frame_transforms_schema()};
  }
  const ChannelSpec& spec() const noexcept override { return spec_; }
  Feed feed() const noexcept override { return Feed::Poses; }
  /// One message a batch: Foxglove keeps every transform with its timestamp.
  void encode(std::span<const PoseRing::Entry> batch, Messages& out) override {
    if (batch.empty()) return;
    Json transforms = Json::array();
    for (const PoseRing::Entry& e : batch) {
      const Eigen::Vector3d p = e.pose.position();
      const Eigen::Quaterniond q = e.pose.rotation();
      transforms.push_back(Json{{"timestamp", json::time_to_json(e.stamp_ns)},
                                {"parent_frame_id", world_},
                                {"child_frame_id", e.body.view()},
                                {"translation", {{"x", p.x()}, {"y", p.y()}, {"z", p.z()}}},
                                {"rotation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}});
    }
    out.add(static_cast<std::uint64_t>(batch.back().stamp_ns), Json{{"transforms", std::move(transforms)}}.dump());
  }

 private:
  std::string world_;
  ChannelSpec spec_;
};

class StatusChannel final : public Channel {
 public:
  explicit StatusChannel(const std::string& prefix) {
    const Json count{{"type", "integer"}, {"minimum", 0}};
    const Json latency{{"type", Json::array({"number", "null"})}};  // null: no sample in the period
    Json server{{"type", "object"},
                {"properties", {{"clients", count}, {"messages_dropped", count}, {"updates_dropped", count}}}};
    Json schema{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                {"title", "dualpose.json.status"},
                {"type", "object"},
                {"properties",
                 {{"instance", {{"type", "string"}}},
                  {"stamp_ns", {{"type", "integer"}}},
                  {"timestamp", json::time_schema()},
                  {"bodies", count},
                  {"twists_received", count},
                  {"twists_rejected", count},
                  {"poses_published", count},
                  {"latency_p50_us", latency},
                  {"latency_p99_us", latency},
                  {"counters", {{"type", "object"}, {"additionalProperties", count}}},
                  {"foxglove", server}}}};
    spec_ = {prefix + "status", "json", "dualpose.json.status", "jsonschema", schema.dump()};
  }
  const ChannelSpec& spec() const noexcept override { return spec_; }
  Feed feed() const noexcept override { return Feed::Status; }
  void encode(const StatusReport& report, const ServerCounters& c, Messages& out) override {
    const dualpose_msg_ServiceStatus& s = report.status;
    Json counters = Json::object();
    for (const auto& [name, value] : report.counters) counters[name] = value;
    const Json m{
        {"instance", dds::key_view(s.instance)},
        {"stamp_ns", s.stamp_ns},
        {"timestamp", json::time_to_json(s.stamp_ns)},
        {"bodies", s.bodies},
        {"twists_received", s.twists_received},
        {"twists_rejected", s.twists_rejected},
        {"poses_published", s.poses_published},
        {"latency_p50_us", s.latency_p50_us},  // NaN is written as null
        {"latency_p99_us", s.latency_p99_us},
        {"counters", std::move(counters)},
        {"foxglove",
         {{"clients", c.clients}, {"messages_dropped", c.messages_dropped}, {"updates_dropped", c.updates_dropped}}}};
    out.add(static_cast<std::uint64_t>(s.stamp_ns), m.dump());
  }

 private:
  ChannelSpec spec_;
};

}  // namespace

const std::string& frame_transforms_schema() {
  static const std::string schema(asset_text("schemas/FrameTransforms.json"));
  return schema;
}

std::vector<std::unique_ptr<Channel>> json_channels(const JsonChannelOptions& o) {
  std::vector<std::unique_ptr<Channel>> out;
  for (json::Form form : json::kAllForms) {
    if (form == json::Form::Rodrigues) {
      for (int n : o.rodrigues_orders) out.push_back(std::make_unique<PoseFormChannel>(o.prefix, form, n));
    } else {
      out.push_back(std::make_unique<PoseFormChannel>(o.prefix, form, 1));
    }
  }
  out.push_back(std::make_unique<FrameTransformsChannel>(o.prefix, o.world_frame));
  out.push_back(std::make_unique<StatusChannel>(o.prefix));
  return out;
}

}  // namespace dualpose::service::foxglove
