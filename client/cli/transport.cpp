#include "cli/transport.hpp"

#include <algorithm>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include <Eigen/Core>

#include "cli/lcm_transport.hpp"
#include "dds/convert.hpp"
#include "dds/entity.hpp"
#include "dds/pose_subscriber.hpp"
#include "dds/twist_publisher.hpp"
#include "json/pose_json.hpp"
#include "process/stop_signal.hpp"

namespace dualpose::cli {

namespace {

dds::Participant make_participant(const TransportOptions& options) {
  return dds::Participant(options.domain ? static_cast<dds_domainid_t>(*options.domain) : DDS_DOMAIN_DEFAULT);
}

class DdsTwistOutput final : public TwistOutput {
 public:
  DdsTwistOutput(const TransportOptions& options, std::int32_t depth, dds::Durability durability, dds::History history)
      : participant_(make_participant(options)),
        publisher_(participant_, make_options(options, depth, durability, history)) {}
  void publish(std::string_view body, const TwistSample& sample) override {
    const auto start = std::chrono::steady_clock::now();
    // A timed-out write wrote nothing: trying again loses no sample, however long the reader holds it.
    const bool retried = !publisher_.try_publish(body, sample);
    if (retried)
      while (!publisher_.try_publish(body, sample))
        if (process::stop_requested())
          throw std::runtime_error("interrupted while the writer's history was full (a reader not acknowledging)");
    const std::chrono::nanoseconds took = std::chrono::steady_clock::now() - start;
    stalls_.longest = std::max(stalls_.longest, took);
    if (retried) ++stalls_.retried_writes, stalls_.retried_time += took;
  }
  std::optional<WriteStalls> write_stalls() const override { return stalls_; }
  std::int32_t matched_readers() const override { return publisher_.matched_readers(); }
  bool wait_for_readers(std::int32_t n, std::chrono::nanoseconds timeout) const override {
    return publisher_.wait_for_readers(n, timeout);
  }
  bool wait_for_acks(std::chrono::nanoseconds timeout) override { return publisher_.wait_for_acks(timeout); }

 private:
  static dds::TwistPublisherOptions make_options(const TransportOptions& options, std::int32_t depth,
                                                 dds::Durability durability, dds::History history) {
    dds::TwistPublisherOptions o;
    o.names.prefix = options.prefix;
    o.depth = depth;
    o.durability = durability;
    o.history = history;
    return o;
  }
  dds::Participant participant_;  // outlives the publisher (declared first)
  dds::TwistPublisher publisher_;
  WriteStalls stalls_;
};

/// A 3x3 row-major wire matrix.
Eigen::Matrix3d rows(const double (&m)[9]) { return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m); }

/// The codec's JSON value of a wire pose, each through the most direct core value (so that the
/// printed numbers are the published ones, bit for bit).
ReceivedPose received(const dds::PoseMessage& message) {
  ReceivedPose out;
  out.body = std::string(dds::body_of(message));
  out.stamp_ns = dds::stamp_of(message);
  out.seq = dds::seq_of(message);
  std::visit(
      [&out](const auto& msg) {
        using Msg = std::decay_t<decltype(msg)>;
        if constexpr (std::is_same_v<Msg, dualpose_msg_DualQuaternionPose>) {
          out.value = json::dual_quaternion_to_json(dds::to_core(msg.pose));
          out.pose = dds::to_pose(msg);
        } else if constexpr (std::is_same_v<Msg, dualpose_msg_DualTensorPose>) {
          out.value = json::dual_tensor_to_json(DualTensor{rows(msg.primal), rows(msg.dual)});
          out.pose = dds::to_pose(msg);
        } else if constexpr (std::is_same_v<Msg, dualpose_msg_PositionQuaternionPose>) {
          out.value = json::position_quaternion_to_json(dds::to_core(msg.position), dds::to_core(msg.orientation));
          out.pose = dds::to_pose(msg);
        } else if constexpr (std::is_same_v<Msg, dualpose_msg_RodriguesPose>) {
          out.value = json::rodrigues_to_json(dds::to_core(msg));
          out.order = msg.order;
        } else {
          static_assert(std::is_same_v<Msg, dualpose_msg_ScrewPose>);
          out.value = json::screw_to_json(dds::to_core(msg));
        }
      },
      message);
  return out;
}

class DdsPoseInput final : public PoseInput {
 public:
  DdsPoseInput(const TransportOptions& options, wire::PoseKind kind)
      : participant_(make_participant(options)), subscriber_(participant_, kind, make_options(options)) {}
  std::optional<ReceivedPose> wait(std::chrono::nanoseconds timeout) override {
    if (const std::optional<dds::PoseMessage> m = subscriber_.wait(timeout)) return received(*m);
    return std::nullopt;
  }
  std::int32_t matched_writers() const override { return subscriber_.matched_writers(); }

 private:
  static dds::PoseSubscriberOptions make_options(const TransportOptions& options) {
    dds::PoseSubscriberOptions o;
    o.names.prefix = options.prefix;
    return o;
  }
  dds::Participant participant_;
  dds::PoseSubscriber subscriber_;
};

[[noreturn]] void unknown_transport(const std::string& name) {
  throw std::invalid_argument("transport \"" + name + "\" is not available in this build (available: dds, lcm)");
}

}  // namespace

void add_transport_options(CLI::App& sub, TransportOptions& options) {
  sub.add_option("--transport", options.transport, "Transport")
      ->check(CLI::IsMember({"dds", "lcm"}))
      ->capture_default_str();
  add_domain_option(sub, options.domain);
  sub.add_option("--prefix", options.prefix, "Topic prefix")->capture_default_str();
  add_lcm_transport_options(sub, options);
}

CLI::Option* add_domain_option(CLI::App& sub, std::optional<std::uint32_t>& domain) {
  return sub.add_option("--domain", domain, "DDS domain id (default: CYCLONEDDS_URI's domain, else 0)")
      ->check(CLI::Range(0u, wire::kMaxDomainId));
}

std::unique_ptr<TwistOutput> open_twist_output(const TransportOptions& options, std::int32_t depth,
                                               dds::Durability durability, dds::History history) {
  if (options.transport == "dds") return std::make_unique<DdsTwistOutput>(options, depth, durability, history);
  if (options.transport == "lcm") return open_lcm_twist_output(options);
  unknown_transport(options.transport);
}

std::unique_ptr<PoseInput> open_pose_input(const TransportOptions& options, wire::PoseKind kind) {
  if (options.transport == "dds") return std::make_unique<DdsPoseInput>(options, kind);
  if (options.transport == "lcm") return open_lcm_pose_input(options, kind);
  unknown_transport(options.transport);
}

}  // namespace dualpose::cli
