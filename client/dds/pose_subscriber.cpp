#include "dds/pose_subscriber.hpp"

#include "dds/convert.hpp"

#include <utility>
#include <variant>

namespace dualpose::dds {
namespace {

template <wire::PoseKind K>
auto reader_for(const Participant& participant, const PoseSubscriberOptions& options, PoseSubscriber::Callback cb) {
  using Msg = typename PoseWire<K>::type;
  typename Reader<Msg>::Callback typed;
  if (cb) typed = [cb = std::move(cb)](const Msg& m) { cb(PoseMessage(std::in_place_type<Msg>, m)); };
  return Reader<Msg>(participant, options.names.pose(K), pose_reader_qos(options.depth), std::move(typed));
}

/// f(the message's alternative), without std::visit: that throws for a valueless variant, which a
/// PoseMessage (C structs, copied without throwing) never is, but it makes every caller able to throw.
template <class F, std::size_t... I>
auto on_alternative(const PoseMessage& m, F&& f, std::index_sequence<I...>) noexcept {
  decltype(f(*std::get_if<0>(&m))) out{};
  ((m.index() == I ? (void)(out = f(*std::get_if<I>(&m))) : void()), ...);
  return out;
}
template <class F>
auto on_alternative(const PoseMessage& m, F&& f) noexcept {
  return on_alternative(m, f, std::make_index_sequence<std::variant_size_v<PoseMessage>>{});
}

}  // namespace

wire::PoseKind kind_of(const PoseMessage& m) noexcept { return static_cast<wire::PoseKind>(m.index()); }
std::string_view body_of(const PoseMessage& m) noexcept {
  return on_alternative(m, [](const auto& msg) { return key_view(msg.body); });
}
std::int64_t stamp_of(const PoseMessage& m) noexcept {
  return on_alternative(m, [](const auto& msg) { return msg.stamp_ns; });
}
std::uint64_t seq_of(const PoseMessage& m) noexcept {
  return on_alternative(m, [](const auto& msg) { return msg.seq; });
}

Qos pose_reader_qos(std::int32_t depth) {
  Qos q;
  q.reliable().keep_last(depth).durability(Durability::TransientLocal);
  return q;
}

PoseSubscriber::AnyReader PoseSubscriber::make_reader(const Participant& p, wire::PoseKind kind,
                                                      const PoseSubscriberOptions& o, Callback cb) {
  return wire::visit_pose_kind(
      kind, [&](auto k) -> AnyReader { return reader_for<decltype(k)::value>(p, o, std::move(cb)); });
}

PoseSubscriber::PoseSubscriber(const Participant& participant, wire::PoseKind kind,
                               const PoseSubscriberOptions& options, Callback callback)
    : kind_(kind), reader_(make_reader(participant, kind, options, std::move(callback))) {}

std::vector<PoseMessage> PoseSubscriber::take() {
  return std::visit(
      [](auto& reader) {
        using Msg = typename std::decay_t<decltype(reader)>::Message;
        std::vector<Msg> typed;
        reader.take(typed);
        return std::vector<PoseMessage>(typed.begin(), typed.end());
      },
      reader_);
}

std::optional<PoseMessage> PoseSubscriber::wait(std::chrono::nanoseconds timeout) {
  return std::visit(
      [timeout](auto& reader) -> std::optional<PoseMessage> {
        if (auto m = reader.wait(timeout)) return PoseMessage(*m);
        return std::nullopt;
      },
      reader_);
}

std::int32_t PoseSubscriber::matched_writers() const {
  return std::visit([](const auto& reader) { return reader.matched_writers(); }, reader_);
}

bool PoseSubscriber::wait_for_writers(std::int32_t n, std::chrono::nanoseconds timeout) const {
  return std::visit([&](const auto& reader) { return reader.wait_for_writers(n, timeout); }, reader_);
}

Reader<dualpose_msg_ServiceStatus> make_status_reader(const Participant& participant, const TopicNames& names,
                                                      Reader<dualpose_msg_ServiceStatus>::Callback callback) {
  return Reader<dualpose_msg_ServiceStatus>(participant, names.status(), pose_reader_qos(16), std::move(callback));
}

Reader<dualpose_msg_ServiceStatus2> make_status2_reader(const Participant& participant, const TopicNames& names,
                                                        Reader<dualpose_msg_ServiceStatus2>::Callback callback) {
  return Reader<dualpose_msg_ServiceStatus2>(participant, names.status2(), pose_reader_qos(16), std::move(callback));
}

Reader<dualpose_msg_ServiceCounters> make_counters_reader(const Participant& participant, const TopicNames& names,
                                                          Reader<dualpose_msg_ServiceCounters>::Callback callback) {
  return Reader<dualpose_msg_ServiceCounters>(participant, names.counters(), pose_reader_qos(16), std::move(callback));
}

}  // namespace dualpose::dds
