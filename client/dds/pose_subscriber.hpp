#pragma once
// Client API: subscribe to any pose parameterization `<prefix>pose/<kind>` (docs/protocol.md §DDS),
// chosen at run time, with a callback or a blocking wait.
#include "dds/pubsub.hpp"

#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace dualpose::dds {

namespace detail {
/// Variant<Of<wire type of kind 0>, Of<wire type of kind 1>, ...>.
template <template <class...> class Variant, template <class> class Of, std::size_t... I>
Variant<Of<typename PoseWire<static_cast<wire::PoseKind>(I)>::type>...> per_pose_kind(std::index_sequence<I...>);
template <class T>
using Itself = T;
template <template <class> class Of>
using PoseVariant = decltype(per_pose_kind<std::variant, Of>(std::make_index_sequence<wire::kAllPoseKinds.size()>{}));
}  // namespace detail

/// One received pose; the alternative index is the wire::PoseKind.
using PoseMessage = detail::PoseVariant<detail::Itself>;

wire::PoseKind kind_of(const PoseMessage&) noexcept;
std::string_view body_of(const PoseMessage&) noexcept;
std::int64_t stamp_of(const PoseMessage&) noexcept;
std::uint64_t seq_of(const PoseMessage&) noexcept;

struct PoseSubscriberOptions {
  TopicNames names{};
  /// Reader-side keep-last depth per instance (history is not matched against the writer's
  /// keep-last 1): large enough that polling with take()/wait() loses no pose of a stream.
  std::int32_t depth = 1000;
};

class PoseSubscriber {
 public:
  using Callback = std::function<void(const PoseMessage&)>;
  /// With a callback, every pose is handed to it on Cyclone's receive thread (take()/wait() then
  /// find nothing); without one, poll with take() or wait(). Transient-local: the latest pose of
  /// every body arrives at once after matching.
  PoseSubscriber(const Participant& participant, wire::PoseKind kind, const PoseSubscriberOptions& options = {},
                 Callback callback = {});
  wire::PoseKind kind() const noexcept { return kind_; }
  std::vector<PoseMessage> take();
  std::optional<PoseMessage> wait(std::chrono::nanoseconds timeout);
  std::int32_t matched_writers() const;
  bool wait_for_writers(std::int32_t n, std::chrono::nanoseconds timeout) const;

 private:
  using AnyReader = detail::PoseVariant<Reader>;
  static AnyReader make_reader(const Participant&, wire::PoseKind, const PoseSubscriberOptions&, Callback);

  wire::PoseKind kind_;
  AnyReader reader_;
};

/// Reader-side QoS for poses and status: the contract's (reliable, transient-local) with a
/// deeper keep-last.
Qos pose_reader_qos(std::int32_t depth);

/// `<prefix>status` (ServiceStatus), polled or with a callback.
Reader<dualpose_msg_ServiceStatus> make_status_reader(const Participant&, const TopicNames& names = {},
                                                      Reader<dualpose_msg_ServiceStatus>::Callback callback = {});
/// `<prefix>status2` (ServiceStatus2), polled or with a callback.
Reader<dualpose_msg_ServiceStatus2> make_status2_reader(const Participant&, const TopicNames& names = {},
                                                        Reader<dualpose_msg_ServiceStatus2>::Callback callback = {});
/// `<prefix>status/counters` (ServiceCounters), polled or with a callback.
Reader<dualpose_msg_ServiceCounters> make_counters_reader(const Participant&, const TopicNames& names = {},
                                                          Reader<dualpose_msg_ServiceCounters>::Callback callback = {});

}  // namespace dualpose::dds
