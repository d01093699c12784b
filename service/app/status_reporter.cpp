#include "app/status_reporter.hpp"

#include "dds/convert.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

namespace dualpose::service {

StatusReporter::StatusReporter(const dds::Participant& participant, const ServiceConfig& config, Pipeline& pipeline,
                               const Counters& counters, std::shared_ptr<spdlog::logger> log)
    : writer_(participant, dds::TopicNames{config.prefix}.status(), dds::status_qos()),
      writer2_(participant, dds::TopicNames{config.prefix}.status2(), dds::status_qos()),
      counters_writer_(participant, dds::TopicNames{config.prefix}.counters(), dds::status_qos()),
      pipeline_(pipeline),
      counters_(counters),
      log_(std::move(log)),
      period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config.status_period_s))),
      next_(Clock::now()) {
  if (!dds::set_key(msg_.instance, config.instance))
    throw std::invalid_argument("instance name longer than " + std::to_string(wire::kMaxNameBytes) + " bytes");
  std::memcpy(msg2_.instance, msg_.instance, sizeof(msg2_.instance));
  std::memcpy(counters_msg_.instance, msg_.instance, sizeof(counters_msg_.instance));
  pipeline_.stats().latency.snapshot(before_);
}

void StatusReporter::tick(Clock::time_point now) noexcept {
  if (now < next_) return;
  report();
  next_ += period_;
  if (next_ < now) next_ = now + period_;  // after a stall, do not burst
}

const dualpose_msg_ServiceStatus& StatusReporter::report() noexcept {
  Stats& s = pipeline_.stats();
  s.latency.snapshot(now_);
  msg_.stamp_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  msg_.bodies = static_cast<std::uint32_t>(pipeline_.bodies());
  msg_.twists_received = s.twists_received.load(std::memory_order_relaxed);
  msg_.twists_rejected = s.twists_rejected.load(std::memory_order_relaxed);
  msg_.poses_published = s.poses_published.load(std::memory_order_relaxed);
  // Latency over the last period only (NaN if no sample arrived in it).
  msg_.latency_p50_us = LatencyHistogram::quantile(now_, before_, 0.50) * 1e-3;
  msg_.latency_p99_us = LatencyHistogram::quantile(now_, before_, 0.99) * 1e-3;
  before_ = now_;
  fill_status2(s);
  fill_counters();
  if (writer_.write(msg_) < 0) log_->warn("writing the status failed");
  if (writer2_.write(msg2_) < 0) log_->warn("writing the status2 failed");
  if (counters_writer_.write(counters_msg_) < 0) log_->warn("writing the counters failed");
  // The writers batch when pose writes are coalesced (DdsPoseSink).
  for (const dds_entity_t w : {writer_.handle(), writer2_.handle(), counters_writer_.handle()}) dds_write_flush(w);
  if (lcm_) {
    lcm_->publish_status(msg_);  // the same numbers on DUALPOSE_STATUS, _STATUS2 and _COUNTERS
    lcm_->publish_status(msg2_);
    lcm_->publish_counters(counters_msg_);
  }
  if (foxglove_) {
    foxglove_report_.status = msg_;
    foxglove_->publish_status(foxglove_report_);
  }
  log_rare_events(s);
  return msg_;
}

void StatusReporter::fill_status2(const Stats& s) noexcept {
  const auto n = [](const std::atomic<std::uint64_t>& a) { return a.load(std::memory_order_relaxed); };
  const auto set_pose = [&](SetPoseStatus k) { return n(s.set_pose[static_cast<std::size_t>(k)]); };
  msg2_.stamp_ns = msg_.stamp_ns;
  msg2_.bodies = msg_.bodies;
  msg2_.twists_received = msg_.twists_received;
  msg2_.twists_rejected = msg_.twists_rejected;
  msg2_.poses_published = msg_.poses_published;
  msg2_.latency_p50_us = msg_.latency_p50_us;
  msg2_.latency_p99_us = msg_.latency_p99_us;
  msg2_.gap_resets = n(s.gap_resets);
  msg2_.session_restarts = n(s.session_restarts);
  msg2_.clock_resets = n(s.clock_resets);
  msg2_.reordered = n(s.reordered);
  msg2_.writer_replaced = n(s.rejected[slot(SampleStatus::WriterReplaced)]);
  msg2_.set_pose_rewound = set_pose(SetPoseStatus::Rewound);
  msg2_.set_pose_applied = set_pose(SetPoseStatus::Started) + set_pose(SetPoseStatus::Applied) + msg2_.set_pose_rewound;
  msg2_.set_pose_too_old = set_pose(SetPoseStatus::TooOld);
  msg2_.set_pose_rejected = set_pose(SetPoseStatus::NonFinite) + set_pose(SetPoseStatus::NotUnit) +
                            set_pose(SetPoseStatus::IntegrationFailed) + n(s.set_pose_bad_input);
}

void StatusReporter::fill_counters() noexcept {
  counters_msg_.stamp_ns = msg_.stamp_ns;
  std::uint32_t i = 0;
  try {
    foxglove_report_.counters.clear();
    counters_.for_each([&](std::string_view name, std::uint64_t value) {
      if (foxglove_ != nullptr) foxglove_report_.counters.emplace_back(name, value);
      if (i == std::size(counters_msg_.counters)) return;
      dualpose_msg_Counter& c = counters_msg_.counters[i++];
      std::memset(c.name, 0, sizeof c.name);
      std::memcpy(c.name, name.data(), std::min(name.size(), sizeof c.name - 1));
      c.value = value;
    });
  } catch (...) {  // out of memory for the Foxglove copy: the DDS and LCM messages are whole
  }
  counters_msg_.count = i;
  if (counters_.size() > i && !counters_truncated_logged_) {
    counters_truncated_logged_ = true;
    log_->error("status: {} counters, the counters message holds {}", counters_.size(), i);
  }
}

void StatusReporter::log_rare_events(const Stats& s) noexcept {
  try {
    log_->debug(
        "status: bodies={} received={} rejected={} published={} publish_errors={} gap_resets={} session_restarts={} "
        "clock_resets={} reordered={} writer_replaced={} set_pose_applied={} set_pose_rewound={} set_pose_too_old={} "
        "set_pose_rejected={} p50={} p99={}",
        msg_.bodies, msg_.twists_received, msg_.twists_rejected, msg_.poses_published,
        s.publish_errors.load(std::memory_order_relaxed), msg2_.gap_resets, msg2_.session_restarts, msg2_.clock_resets,
        msg2_.reordered, msg2_.writer_replaced, msg2_.set_pose_applied, msg2_.set_pose_rewound, msg2_.set_pose_too_old,
        msg2_.set_pose_rejected, latency_text(msg_.latency_p50_us), latency_text(msg_.latency_p99_us));
    // Sessions, resets, reorders and set poses are rare: each change is worth an info line.
    const std::array<std::uint64_t, 7> events{msg2_.session_restarts, msg2_.clock_resets,     msg2_.reordered,
                                              msg2_.writer_replaced,  msg2_.set_pose_applied, msg2_.set_pose_too_old,
                                              msg2_.set_pose_rejected};
    if (events != last_events_) {
      last_events_ = events;
      log_->info(
          "state so far: session_restarts={} clock_resets={} reordered={} writer_replaced={} set_pose_applied={} "
          "(rewound {}) set_pose_too_old={} set_pose_rejected={}",
          msg2_.session_restarts, msg2_.clock_resets, msg2_.reordered, msg2_.writer_replaced, msg2_.set_pose_applied,
          msg2_.set_pose_rewound, msg2_.set_pose_too_old, msg2_.set_pose_rejected);
    }
    if (msg_.twists_rejected != last_rejected_) {
      last_rejected_ = msg_.twists_rejected;
      std::string by_reason;
      for (std::size_t i = 0; i < kRejectSlots; ++i)
        if (const auto k = s.rejected[i].load(std::memory_order_relaxed))
          by_reason += fmt::format(" {}={}", slot_name(i), k);
      log_->info("rejected so far:{}", by_reason);
    }
  } catch (...) {  // formatting ran out of memory: the numbers are on the wire all the same
  }
}

}  // namespace dualpose::service
