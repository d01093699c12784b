#include "lcm_transport/lcm_bridge.hpp"

#include "dds/convert.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace dualpose::service {

namespace {

// Every pose message the bridge makes fits one datagram of the batch, whatever the channel.
static_assert(lcm::kMaxEncodedSize <= UdpmBatchSender::kMaxPayload);

/// Set poses are rare (an operator's correction): a short queue, apart from the twists'.
constexpr int kSetPoseQueue = 256;

/// The pipeline's reason (its slot()) for a message on DUALPOSE_TWIST that did not decode: a bad
/// frame, a non-finite twist and an over-long body are the verdicts a DDS sample gets for the same
/// fault; anything else (foreign fingerprint, truncated, bad string) only LCM can produce.
std::size_t reject_of(lcm::WireError e) noexcept {
  switch (e) {
    case lcm::WireError::kBadFrame: return slot(Reject::BadFrame);
    case lcm::WireError::kNonFinite: return slot(SampleStatus::NonFinite);
    case lcm::WireError::kNameTooLong: return slot(Reject::BodyTooLong);
    default: return slot(Reject::Malformed);
  }
}

}  // namespace

// ---- LcmBridge ----------------------------------------------------------------------------------

LcmBridge::LcmBridge(LcmBridgeOptions options, std::shared_ptr<spdlog::logger> log)
    : options_(std::move(options)),
      log_(std::move(log)),
      kinds_(wire::mask_of(options_.kinds)),
      lcm_(options_.url),
      ring_(options_.ring_capacity),
      twists_(
          std::string(lcm::kTwistChannel),
          [this](const twist_t& m, std::int64_t) {
            // Arrival is the handler's entry: the twist's latency covers decode, step and the LCM sends.
            pipeline_->on_twist(m.body, lcm::to_core(m), steady_ns());
            pipeline_->end_of_writes(steady_ns());
          },
          [this](lcm::WireError why, std::string_view) { pipeline_->on_undecodable({}, 0, reject_of(why)); }),
      set_poses_(
          std::string(lcm::kSetPoseChannel),
          [this](const dual_quaternion_pose_t& m, std::int64_t) {
            pipeline_->on_set_pose(m.body, m.stamp_ns, lcm::to_core(m.pose));
            pipeline_->end_of_writes(steady_ns());
          },
          [this](lcm::WireError why, std::string_view) { pipeline_->on_undecodable_set_pose(lcm::to_string(why)); }) {
  for (int n : options_.rodrigues_orders) orders_.push_back(&cayley_order(n));
  if (options_.udpm_own_output)
    if (const std::optional<UdpmEndpoint> endpoint = parse_udpm_url(lcm_.url())) poses_out_.emplace(*endpoint);
  // Names up to wire::kMaxNameBytes then never allocate on the bridge thread.
  wire::for_each_pose_kind(
      [&](auto kind) { messages_.get<decltype(kind)::value>().body.reserve(wire::kMaxNameBytes + 1); });
  status_msg_.instance.reserve(wire::kMaxNameBytes + 1);
  status2_msg_.instance.reserve(wire::kMaxNameBytes + 1);
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) throw std::runtime_error(std::string("lcm bridge: eventfd: ") + std::strerror(errno));
}

LcmBridge::~LcmBridge() {
  stop();
  ::close(wake_fd_);
}

void LcmBridge::start(Pipeline& pipeline) {
  if (thread_.joinable()) return;
  pipeline_ = &pipeline;
  const std::optional<UdpmEndpoint> endpoint =
      options_.udpm_own_socket ? parse_udpm_url(lcm_.url()) : std::optional<UdpmEndpoint>{};
  twists_.open(lcm_, endpoint, options_.twist_queue);
  set_poses_.open(lcm_, endpoint, kSetPoseQueue);
  stop_.store(false, std::memory_order_relaxed);
  thread_ = std::thread([this] { run(); });
  log_->info("lcm: bridge on {}: {} ({}) -> pose channels ({}), {}", lcm_.url(), lcm::kTwistChannel,
             twists_.udpm ? "own sockets" : "liblcm", poses_out_ ? "own socket, batched" : "liblcm",
             lcm::kStatusChannel);
}

void LcmBridge::stop() noexcept {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  wake();
  thread_.join();
  // Its thread is gone: closing the inputs here is the dispatcher's own business. Their counts stay.
  twists_.close();
  set_poses_.close();
  log_->info(
      "lcm: bridge stopped: {} twists decoded, {} refused, {} messages published, {} publish failures, "
      "{} pose updates dropped (ring full)",
      twists_decoded(), twists_refused(), counters_.messages_published.load(), counters_.publish_failed.load(),
      poses_dropped());
}

PublishCount LcmBridge::Sink::publish(const PoseUpdate& update) noexcept {
  if (!bridge_.ring_.push(update)) return {};  // dropped: counted by the ring
  // Pairs with the fence in run(): either the bridge sees the entry before sleeping, or we see it
  // sleeping and wake it.
  std::atomic_thread_fence(std::memory_order_seq_cst);
  if (bridge_.sleeping_.load(std::memory_order_relaxed) && bridge_.sleeping_.exchange(false, std::memory_order_relaxed))
    bridge_.wake();
  return {};  // the bridge thread counts what it actually sends
}

void LcmBridge::wake() noexcept {
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof(one));
}

template <class Msg>
void LcmBridge::send_message(const Msg& msg) noexcept {
  lcm::WireError error = lcm::WireError::kNone;
  const std::size_t n = lcm::encode(msg, buffer_, &error);
  const std::span<const std::uint8_t> bytes(buffer_.data(), n);
  constexpr std::string_view channel = lcm::default_channel<Msg>();
  if (error != lcm::WireError::kNone) return count_sent(0, 1);
  if (!poses_out_) {
    const bool ok = lcm_.publish(channel.data(), bytes);
    return count_sent(ok ? 1 : 0, ok ? 0 : 1);
  }
  // Counted when the batch leaves (flush_poses).
  if (!poses_out_->add(channel, bytes)) count_sent(0, 1);
}

void LcmBridge::flush_poses() noexcept {
  if (!poses_out_) return;
  poses_out_->flush();
  const SendCount c = poses_out_->take();
  send_failed_ += c.failed;
  count_sent(c.sent, c.failed);
}

void LcmBridge::count_sent(std::uint64_t sent, std::uint64_t failed) noexcept {
  if (sent != 0) {
    counters_.messages_published.fetch_add(sent, std::memory_order_relaxed);
    pipeline_->stats().poses_published.fetch_add(sent, std::memory_order_relaxed);
  }
  if (failed != 0) {
    counters_.publish_failed.fetch_add(failed, std::memory_order_relaxed);
    pipeline_->stats().publish_errors.fetch_add(failed, std::memory_order_relaxed);
  }
}

void LcmBridge::send(const PoseRing::Entry& e) noexcept {
  const lcm::PoseHeader h{e.body.view(), e.stamp_ns, e.seq};
  try {  // the names' capacity is reserved: nothing below allocates, but run() must not throw
    wire::for_each_pose_kind([&](auto kind) {
      constexpr wire::PoseKind K = decltype(kind)::value;
      if (!(kinds_ & wire::bit(K))) return;
      auto& msg = messages_.get<K>();
      // Exactly the values the DDS sink publishes: one message per configured order for rodrigues.
      wire::for_each_published_value<K>(e.pose, orders_, [&](const auto& value) {
        lcm::to_wire(h, value, msg);
        send_message(msg);
      });
    });
  } catch (...) {
    counters_.publish_failed.fetch_add(1, std::memory_order_relaxed);
  }
}

void LcmBridge::drain() noexcept {
  PoseRing::Entry e;
  while (ring_.pop(e)) send(e);
  flush_poses();  // the batch leaves once the ring is empty (and, inside add(), whenever it is full)
}

template <class Msg>
void LcmBridge::ChannelInput<Msg>::open(lcm::Lcm& lcm, const std::optional<UdpmEndpoint>& endpoint, int queue) {
  if (endpoint)
    udpm.emplace(*endpoint, decoder.channel(), static_cast<std::size_t>(std::max(queue, 1)));
  else
    liblcm = lcm.subscribe(
        decoder.channel(), [this](std::span<const std::uint8_t> bytes, std::int64_t t) { decoder(bytes, t); }, queue);
}

template <class Msg>
void LcmBridge::ChannelInput<Msg>::on_datagram(const UdpmChannelInput::Message& m) {
  if (!m.partial) return decoder(m.bytes, 0);
  // Longer than a slot: what liblcm would have reassembled is refused for the first fault its
  // start shows, or for its surplus.
  const lcm::WireError e = lcm::decode(m.bytes, oversized);
  decoder.refuse(e == lcm::WireError::kNone || e == lcm::WireError::kTruncated ? lcm::WireError::kTrailingBytes : e);
}

template <class Msg>
void LcmBridge::on_datagram(ChannelInput<Msg>& input, const UdpmChannelInput::Message& m) noexcept {
  try {  // the handlers do not throw; the decoder's std::function could, in principle
    input.on_datagram(m);
  } catch (...) {
    counters_.handler_errors.fetch_add(1, std::memory_order_relaxed);
  }
  drain();  // an LCM twist's poses leave before the next twist is taken
}

void LcmBridge::handle_pending(int budget) noexcept {
  if (twists_.udpm) {
    twists_.udpm->receive(budget, [this](const UdpmChannelInput::Message& m) { on_datagram(twists_, m); });
    set_poses_.udpm->receive(budget, [this](const UdpmChannelInput::Message& m) { on_datagram(set_poses_, m); });
    return;
  }
  for (int i = 0; i < budget; ++i) {
    const int r = lcm_.handle(std::chrono::milliseconds(0));
    if (r < 0) counters_.handler_errors.fetch_add(1, std::memory_order_relaxed);
    if (r <= 0) return;
    drain();  // an LCM twist's poses leave before the next twist is taken
  }
}

void LcmBridge::run() noexcept {
  // liblcm has one descriptor for both channels; on udpm each input has its own (poll skips a -1).
  pollfd fds[3] = {{twists_.udpm ? twists_.udpm->fd() : lcm_.fileno(), POLLIN, 0},
                   {wake_fd_, POLLIN, 0},
                   {set_poses_.udpm ? set_poses_.udpm->fd() : -1, POLLIN, 0}};
  while (!stop_.load(std::memory_order_acquire)) {
    drain();
    // Twists waiting too, every round: under a DDS load that keeps the ring from ever emptying the
    // loop below never polls, and LCM twists would pile up in liblcm's queue until it drops them.
    handle_pending(256);
    report_refused(false);
    sleeping_.store(true, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_seq_cst);
    if (!ring_.empty() || stop_.load(std::memory_order_acquire)) {
      sleeping_.store(false, std::memory_order_relaxed);
      continue;
    }
    const int n = ::poll(fds, 3, 100);  // the timeout only bounds the refused-summary's delay
    sleeping_.store(false, std::memory_order_relaxed);
    if (n <= 0) continue;
    if (fds[1].revents & POLLIN) {
      std::uint64_t count;
      [[maybe_unused]] const ssize_t r = ::read(wake_fd_, &count, sizeof(count));
    }
    if ((fds[0].revents | fds[2].revents) & POLLIN) handle_pending(256);
  }
  // Stopping: the twists already received, then every pose still in the ring.
  handle_pending(1 << 16);
  drain();
  report_refused(true);
}

void LcmBridge::report_refused(bool force) noexcept {
  const std::int64_t now = steady_ns();
  if (!force && now < next_refused_log_ns_) return;
  next_refused_log_ns_ = now + options_.reject_log_interval_ns;
  try {
    if (const std::uint64_t dropped = poses_dropped(); dropped != dropped_logged_) {
      log_->warn("lcm: {} pose updates dropped so far (the bridge fell {} updates behind)", dropped, ring_.capacity());
      dropped_logged_ = dropped;
    }
  } catch (...) {
  }
  try {
    if (send_failed_ != send_failed_logged_) {
      log_->warn("lcm: {} pose datagrams refused by the kernel so far (the last: {})", send_failed_,
                 std::error_code(poses_out_->last_error(), std::generic_category()).message());
      send_failed_logged_ = send_failed_;
    }
  } catch (...) {
  }
  const std::uint64_t total = twists_refused();
  if (total == refused_logged_) return;
  refused_logged_ = total;
  try {
    std::string by_reason;
    for (std::size_t i = 1; i < lcm::kWireErrorCount; ++i)
      if (const std::uint64_t k = twists_.decoder.counters().rejected[i].load(std::memory_order_relaxed))
        by_reason += fmt::format(" {}={}", lcm::to_string(static_cast<lcm::WireError>(i)), k);
    log_->warn("lcm: refused on {} so far:{}", lcm::kTwistChannel, by_reason);
  } catch (...) {
  }
}

std::uint64_t LcmBridge::twists_refused(lcm::WireError why) const noexcept {
  return twists_.decoder.counters().rejected_for(why);
}
std::uint64_t LcmBridge::twists_refused() const noexcept { return twists_.decoder.counters().rejected_total(); }
std::uint64_t LcmBridge::twists_decoded() const noexcept {
  return twists_.decoder.counters().accepted.load(std::memory_order_relaxed);
}

void LcmBridge::publish_status(const lcm::StatusSample& s) noexcept {
  std::lock_guard lock(status_mutex_);
  lcm::WireError error = lcm::WireError::kNone;
  std::size_t n = 0;
  try {
    lcm::to_wire(s, status_msg_);
    n = lcm::encode(status_msg_, status_buffer_, &error);
  } catch (...) {
    error = lcm::WireError::kEncodeFailed;
  }
  const bool ok = error == lcm::WireError::kNone &&
                  lcm_.publish(lcm::kStatusChannel.data(), std::span<const std::uint8_t>(status_buffer_.data(), n));
  (ok ? counters_.messages_published : counters_.publish_failed).fetch_add(1, std::memory_order_relaxed);
}

void LcmBridge::publish_status(const dualpose_msg_ServiceStatus& m) noexcept {
  lcm::StatusSample s;
  s.instance = dds::key_view(m.instance);
  s.stamp_ns = m.stamp_ns;
  s.bodies = m.bodies;
  s.twists_received = m.twists_received;
  s.twists_rejected = m.twists_rejected;
  s.poses_published = m.poses_published;
  s.latency_p50_us = m.latency_p50_us;
  s.latency_p99_us = m.latency_p99_us;
  publish_status(s);
}

void LcmBridge::publish_status(const dualpose_msg_ServiceStatus2& m) noexcept {
  // LCM has no unsigned integers: each counter's bits as an int64_t (docs/protocol.md §LCM).
  const auto wire = [](std::uint64_t n) { return static_cast<std::int64_t>(n); };
  std::lock_guard lock(status_mutex_);
  service_status2_t& out = status2_msg_;
  lcm::WireError error = lcm::WireError::kNone;
  std::size_t n = 0;
  try {
    out.instance.assign(dds::key_view(m.instance));
    out.stamp_ns = m.stamp_ns;
    out.bodies = static_cast<std::int32_t>(m.bodies);
    out.twists_received = wire(m.twists_received);
    out.twists_rejected = wire(m.twists_rejected);
    out.poses_published = wire(m.poses_published);
    out.latency_p50_us = m.latency_p50_us;
    out.latency_p99_us = m.latency_p99_us;
    out.gap_resets = wire(m.gap_resets);
    out.session_restarts = wire(m.session_restarts);
    out.clock_resets = wire(m.clock_resets);
    out.reordered = wire(m.reordered);
    out.writer_replaced = wire(m.writer_replaced);
    out.set_pose_applied = wire(m.set_pose_applied);
    out.set_pose_rewound = wire(m.set_pose_rewound);
    out.set_pose_too_old = wire(m.set_pose_too_old);
    out.set_pose_rejected = wire(m.set_pose_rejected);
    n = lcm::encode(out, status_buffer_, &error);
  } catch (...) {
    error = lcm::WireError::kEncodeFailed;
  }
  const bool ok = error == lcm::WireError::kNone &&
                  lcm_.publish(lcm::kStatus2Channel.data(), std::span<const std::uint8_t>(status_buffer_.data(), n));
  (ok ? counters_.messages_published : counters_.publish_failed).fetch_add(1, std::memory_order_relaxed);
}

void LcmBridge::publish_counters(const dualpose_msg_ServiceCounters& m) noexcept {
  // LCM has no unsigned integers: each counter's bits as an int64_t, as in service_status2_t.
  std::lock_guard lock(status_mutex_);
  bool ok = false;
  try {
    service_counters_t& out = counters_msg_;
    out.instance.assign(dds::key_view(m.instance));
    out.stamp_ns = m.stamp_ns;
    out.count = static_cast<std::int32_t>(std::min<std::uint32_t>(m.count, std::size(m.counters)));
    out.names.resize(static_cast<std::size_t>(out.count));
    out.values.resize(static_cast<std::size_t>(out.count));
    for (std::int32_t i = 0; i < out.count; ++i) {
      const auto& name = m.counters[i].name;
      out.names[static_cast<std::size_t>(i)].assign(name, ::strnlen(name, sizeof name));
      out.values[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(m.counters[i].value);
    }
    counters_buffer_.resize(static_cast<std::size_t>(out.getEncodedSize()));
    const int n = out.encode(counters_buffer_.data(), 0, static_cast<int>(counters_buffer_.size()));
    ok = n >= 0 && lcm_.publish(lcm::kCountersChannel.data(),
                                std::span<const std::uint8_t>(counters_buffer_.data(), static_cast<std::size_t>(n)));
  } catch (...) {
  }
  (ok ? counters_.messages_published : counters_.publish_failed).fetch_add(1, std::memory_order_relaxed);
}

void LcmBridge::add_counters(Counters& counters) const {
  counters.add("lcm_messages_published", counters_.messages_published);
  counters.add("lcm_publish_failed", counters_.publish_failed);
  counters.add("lcm_handler_errors", counters_.handler_errors);
  counters.add("lcm_poses_dropped", [this] { return poses_dropped(); });
  counters.add("lcm_twists_decoded", [this] { return twists_decoded(); });
  for (std::size_t i = 1; i < lcm::kWireErrorCount; ++i) {
    const auto why = static_cast<lcm::WireError>(i);
    counters.add("lcm_twists_refused_" + std::string(lcm::to_string(why)), [this, why] { return twists_refused(why); });
  }
}

}  // namespace dualpose::service
