#include "cli/lcm_transport.hpp"

#include <algorithm>
#include <deque>
#include <set>
#include <stdexcept>
#include <string>

#include "json/pose_json.hpp"
#include "lcm/convert.hpp"
#include "lcm/subscriber.hpp"
#include "lcm/twist_publisher.hpp"

namespace dualpose::cli {

namespace {

using Clock = std::chrono::steady_clock;

/// Receive queue of a pose subscription: deep enough that a replayed burst is not dropped by
/// liblcm while `echo` prints (liblcm's default is 30 messages).
constexpr int kPoseQueue = 4096;

template <class Msg>
ReceivedPose header(const Msg& m) {
  ReceivedPose out;
  out.body = m.body;
  out.stamp_ns = m.stamp_ns;
  out.seq = static_cast<std::uint64_t>(m.seq);  // bit for bit (lcm/convert.hpp)
  return out;
}

/// The dualposed instances heard on DUALPOSE_STATUS: LCM's stand-in for DDS matching.
class ServiceWatch {
 public:
  explicit ServiceWatch(lcm::Lcm& lcm)
      : sub_(lcm, [this](const service_status_t& m, std::int64_t) {
          if (instances_.size() < kMaxInstances) instances_.insert(m.instance);
        }) {}
  std::int32_t heard() const { return static_cast<std::int32_t>(instances_.size()); }

 private:
  static constexpr std::size_t kMaxInstances = 1024;
  std::set<std::string> instances_;
  lcm::Subscriber<service_status_t> sub_;  // last: unsubscribed first
};

/// Dispatches what is waiting, without blocking.
void dispatch_pending(lcm::Lcm& lcm) {
  for (int i = 0; i < 10000 && lcm.handle(std::chrono::milliseconds(0)) > 0; ++i) {
  }
}

/// Waits for `done()` up to `timeout`, dispatching.
template <class Pred>
bool dispatch_until(lcm::Lcm& lcm, std::chrono::nanoseconds timeout, Pred done) {
  const auto deadline = Clock::now() + timeout;
  while (!done()) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    if (lcm.handle(std::min(left, std::chrono::milliseconds(100))) < 0)
      throw std::runtime_error("lcm: receive failed on " + lcm.url());
  }
  return true;
}

class LcmTwistOutput final : public TwistOutput {
 public:
  explicit LcmTwistOutput(const TransportOptions& options)
      : lcm_(std::make_unique<lcm::Lcm>(options.lcm_url)), publisher_(*lcm_), watch_(*lcm_) {}

  void publish(std::string_view body, const TwistSample& sample) override {
    const lcm::WireError e = publisher_.publish(body, sample);
    switch (e) {
      case lcm::WireError::kNone: return;
      case lcm::WireError::kNameTooLong:
      case lcm::WireError::kBadString:
        throw std::invalid_argument("body \"" + std::string(body) + "\": " + std::string(lcm::to_string(e)) +
                                    " (at most " + std::to_string(wire::kMaxNameBytes) + " bytes, no NUL)");
      case lcm::WireError::kNonFinite: throw std::invalid_argument("twist: not finite");
      default:
        throw std::runtime_error("lcm: publishing on " + publisher_.channel() + " (" + lcm_->url() +
                                 ") failed: " + std::string(lcm::to_string(e)));
    }
  }
  std::int32_t matched_readers() const override {
    dispatch_pending(*lcm_);
    return watch_.heard();
  }
  bool wait_for_readers(std::int32_t n, std::chrono::nanoseconds timeout) const override {
    return dispatch_until(*lcm_, timeout, [&] { return watch_.heard() >= n; });
  }

 private:
  std::unique_ptr<lcm::Lcm> lcm_;  // dispatching is not const; the seam's queries are
  lcm::TwistPublisher publisher_;
  ServiceWatch watch_;
};

template <class Msg>
class LcmPoseInput final : public PoseInput {
 public:
  explicit LcmPoseInput(const TransportOptions& options)
      : lcm_(std::make_unique<lcm::Lcm>(options.lcm_url)),
        watch_(*lcm_),
        sub_(
            *lcm_, std::string(lcm::default_channel<Msg>()),
            [this](const Msg& m, std::int64_t) { queue_.push_back(received(m)); }, {}, kPoseQueue) {}

  std::optional<ReceivedPose> wait(std::chrono::nanoseconds timeout) override {
    dispatch_until(*lcm_, timeout, [&] { return !queue_.empty(); });
    if (queue_.empty()) return std::nullopt;
    ReceivedPose p = std::move(queue_.front());
    queue_.pop_front();
    got_any_ = true;
    return p;
  }
  std::int32_t matched_writers() const override {
    dispatch_pending(*lcm_);
    return std::max(watch_.heard(), got_any_ || !queue_.empty() ? 1 : 0);
  }

 private:
  std::unique_ptr<lcm::Lcm> lcm_;
  std::deque<ReceivedPose> queue_;
  bool got_any_ = false;
  ServiceWatch watch_;
  lcm::Subscriber<Msg> sub_;
};

}  // namespace

ReceivedPose received(const dual_quaternion_pose_t& m) {
  ReceivedPose out = header(m);
  out.value = json::dual_quaternion_to_json(lcm::to_core(m.pose));
  out.pose = lcm::to_pose(m);
  return out;
}

ReceivedPose received(const dual_tensor_pose_t& m) {
  ReceivedPose out = header(m);
  const DualTensor t = lcm::to_core(m);
  out.value = json::dual_tensor_to_json(t);
  out.pose = Pose::from_dual_tensor(t);
  return out;
}

ReceivedPose received(const position_quaternion_pose_t& m) {
  ReceivedPose out = header(m);
  out.value = json::position_quaternion_to_json(lcm::to_core(m.position), lcm::to_core(m.orientation));
  out.pose = lcm::to_pose(m);
  return out;
}

ReceivedPose received(const rodrigues_pose_t& m) {
  ReceivedPose out = header(m);
  out.value = json::rodrigues_to_json(lcm::to_core(m));
  out.order = m.order;
  return out;
}

ReceivedPose received(const screw_pose_t& m) {
  ReceivedPose out = header(m);
  out.value = json::screw_to_json(lcm::to_core(m));
  return out;
}

void add_lcm_transport_options(CLI::App& sub, TransportOptions& options) {
  sub.add_option("--lcm-url", options.lcm_url, "LCM URL (--transport lcm); the DDS options do not apply to it")
      ->capture_default_str();
}

std::unique_ptr<TwistOutput> open_lcm_twist_output(const TransportOptions& options) {
  return std::make_unique<LcmTwistOutput>(options);
}

std::unique_ptr<PoseInput> open_lcm_pose_input(const TransportOptions& options, wire::PoseKind kind) {
  return wire::visit_pose_kind(kind, [&](auto k) -> std::unique_ptr<PoseInput> {
    return std::make_unique<LcmPoseInput<lcm::PoseMessage<decltype(k)::value>>>(options);
  });
}

}  // namespace dualpose::cli
