#include "state/state_topic.hpp"

#include <dualpose/state_codec.hpp>

#include "dds/convert.hpp"

#include <algorithm>
#include <array>
#include <map>

namespace dualpose::service {

bool to_wire(const NamedState& state, dualpose_msg_BodyStateRecord& msg) noexcept {
  if (state.state.has_history || !dds::set_key(msg.body, state.body)) return false;
  msg.stamp_ns = state.state.core.history > 0 ? state.state.core.stamp_ns[state.state.core.history - 1] : 0;
  msg.seq = state.state.core.seq;
  const std::size_t n = encode(state.state, msg.record, sizeof msg.record);
  std::fill(msg.record + n, msg.record + sizeof msg.record, 0);
  msg.length = static_cast<std::uint32_t>(n);
  return n != 0;
}

const char* from_wire(const dualpose_msg_BodyStateRecord& msg, NamedState& out) {
  if (msg.length > sizeof msg.record) return "length beyond the record array";
  const DecodeResult d = decode(msg.record, msg.length, out.state);
  if (d.status != DecodeStatus::Ok) return d.detail;
  if (d.consumed != msg.length) return "bytes after the record";
  out.body = std::string(dds::key_view(msg.body));
  return out.body.empty() ? "empty body name" : nullptr;
}

namespace {
dds::Qos state_writer_qos(double lease_s, std::string_view user_data) {
  dds::Qos q = dds::state_qos(lease_s);
  if (!user_data.empty()) q.user_data(user_data);
  return q;
}
}  // namespace

StatePublisher::StatePublisher(const dds::Participant& participant, const dds::TopicNames& names, double lease_s,
                               std::string_view user_data)
    : writer_(participant, names.state(), state_writer_qos(lease_s, user_data)) {
  // Four assertions per lease: a reader sees the writer alive until at most one lease after the
  // last one, whatever the scheduling of this thread within a quarter lease.
  const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(lease_s / 4));
  dds::check(dds_assert_liveliness(writer_.handle()), "dds_assert_liveliness");
  thread_ = std::thread([this, period] { heartbeat(period); });
}

StatePublisher::~StatePublisher() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  stop_cv_.notify_all();
  thread_.join();
}

void StatePublisher::heartbeat(std::chrono::nanoseconds period) {
  std::unique_lock lock(mutex_);
  auto next = std::chrono::steady_clock::now();
  while (!stop_) {
    (void)dds_assert_liveliness(writer_.handle());
    next += period;
    stop_cv_.wait_until(lock, next, [this] { return stop_; });
  }
}

std::size_t StatePublisher::write(const std::vector<NamedState>& bodies) noexcept {
  std::size_t failed = 0;
  dualpose_msg_BodyStateRecord msg{};
  for (const NamedState& b : bodies)
    if (!to_wire(b, msg) || writer_.write(msg) < 0) ++failed;
  return failed;
}

std::size_t StatePublisher::release(const std::vector<std::pair<std::string, Leave>>& left) noexcept {
  std::size_t failed = 0;
  for (const auto& [body, how] : left) {
    dualpose_msg_BodyStateRecord key{};
    const dds::Release release = how == Leave::Gone ? dds::Release::Dispose : dds::Release::Unregister;
    if (!dds::set_key(key.body, body) || dds::release_instance(writer_.handle(), &key, release) < 0) ++failed;
  }
  return failed;
}

std::size_t StatePublisher::publish_all(const std::vector<NamedState>& bodies) noexcept {
  std::size_t failed = write(bodies);
  try {
    std::unordered_set<std::string> now;
    now.reserve(bodies.size());
    for (const NamedState& b : bodies) now.insert(b.body);
    std::vector<std::pair<std::string, Leave>> gone;
    for (const std::string& name : written_)
      if (now.count(name) == 0) gone.emplace_back(name, Leave::Gone);
    failed += release(gone);
    written_.swap(now);
  } catch (...) {  // out of memory for the names: the states went out, the disposes wait for the next write
    ++failed;
  }
  return failed;
}

StateFollower::StateFollower(const dds::Participant& participant, const dds::TopicNames& names, double lease_s,
                             std::function<void()> on_active_lost)
    : on_active_lost_(std::move(on_active_lost)),
      topic_(dds::detail::create_topic(participant, dds::Wire<dualpose_msg_BodyStateRecord>::descriptor(),
                                       names.state())) {
  const dds::Listener listener(this);
  dds_lset_liveliness_changed(listener.get(), &StateFollower::on_liveliness);
  reader_ =
      dds::Entity(dds_create_reader(participant.get(), topic_.get(), dds::state_qos(lease_s).get(), listener.get()),
                  "dds_create_reader (state)");
}

void StateFollower::on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg) {
  auto& self = *static_cast<StateFollower*>(arg);
  const std::int32_t before = self.alive_.exchange(static_cast<std::int32_t>(status.alive_count));
  if (before > 0 && status.alive_count == 0 && self.on_active_lost_) self.on_active_lost_();
}

std::optional<std::vector<NamedState>> StateFollower::sync(std::chrono::nanoseconds timeout,
                                                           std::chrono::nanoseconds collect, std::size_t& bad) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto matched = [this] {
    dds_subscription_matched_status_t s{};
    return dds_get_subscription_matched_status(reader_.get(), &s) == DDS_RETCODE_OK ? s.current_count : 0u;
  };
  while (matched() == 0) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // Cyclone's wait_for_historical_data returns before a transient-local writer's history is in:
  // read for `collect` instead, keeping the latest state of each body.
  const auto until = std::chrono::steady_clock::now() + collect;
  std::map<std::string, NamedState> latest;
  constexpr std::size_t kBatch = 16;
  std::vector<dualpose_msg_BodyStateRecord> samples(kBatch);
  std::array<dds_sample_info_t, kBatch> infos{};
  std::array<void*, kBatch> ptrs{};
  for (std::size_t i = 0; i < kBatch; ++i) ptrs[i] = &samples[i];
  while (std::chrono::steady_clock::now() < until) {
    const dds_return_t n = dds_take(reader_.get(), ptrs.data(), infos.data(), kBatch, kBatch);
    if (n <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[static_cast<std::size_t>(i)].valid_data) continue;
      NamedState s;
      if (from_wire(samples[static_cast<std::size_t>(i)], s) != nullptr) {
        ++bad;
        continue;
      }
      NamedState& slot = latest[s.body];
      if (slot.body.empty() || s.state.core.seq >= slot.state.core.seq) slot = std::move(s);
    }
  }
  std::vector<NamedState> bodies;
  bodies.reserve(latest.size());
  for (auto& [name, s] : latest) bodies.push_back(std::move(s));
  return bodies;
}

}  // namespace dualpose::service
