#pragma once
// The status a user reads, once a period on the main loop: dualpose/status (the contract's
// ServiceStatus), <prefix>status2 (with the counters of sessions, late data and set poses) and
// <prefix>status/counters (every counter of every part, by name), the same numbers on LCM and on
// the Foxglove status channel, and a log line when something rare happened.
#include "config/config.hpp"
#include "foxglove/server.hpp"
#include "lcm_transport/lcm_bridge.hpp"
#include "pipeline/counters.hpp"
#include "pipeline/periodic.hpp"
#include "pipeline/pipeline.hpp"

#include "dds/pubsub.hpp"

#include <spdlog/logger.h>

#include <array>
#include <cstdint>
#include <memory>

namespace dualpose::service {

class StatusReporter final : public Periodic {
 public:
  /// `counters` must be complete before the first report. @throws std::invalid_argument for an
  /// instance name too long for the wire.
  StatusReporter(const dds::Participant& participant, const ServiceConfig& config, Pipeline& pipeline,
                 const Counters& counters, std::shared_ptr<spdlog::logger> log);

  /// Also publish every status on LCM, on Foxglove.
  void mirror_to(LcmBridge* lcm) noexcept { lcm_ = lcm; }
  void mirror_to(foxglove::Server* foxglove) noexcept { foxglove_ = foxglove; }

  void tick(Clock::time_point now) noexcept override;
  Clock::time_point next_tick() const noexcept override { return next_; }
  /// Writes the status now (also at shutdown) and returns it.
  const dualpose_msg_ServiceStatus& report() noexcept;

 private:
  void fill_status2(const Stats& s) noexcept;
  void fill_counters() noexcept;
  void log_rare_events(const Stats& s) noexcept;

  dds::Writer<dualpose_msg_ServiceStatus> writer_;
  dds::Writer<dualpose_msg_ServiceStatus2> writer2_;
  dds::Writer<dualpose_msg_ServiceCounters> counters_writer_;
  Pipeline& pipeline_;
  const Counters& counters_;
  std::shared_ptr<spdlog::logger> log_;
  Clock::duration period_;
  Clock::time_point next_;
  dualpose_msg_ServiceStatus msg_{};
  dualpose_msg_ServiceStatus2 msg2_{};
  dualpose_msg_ServiceCounters counters_msg_{};
  foxglove::StatusReport foxglove_report_;
  std::array<std::uint64_t, 7> last_events_{};
  LatencyHistogram::Snapshot before_{}, now_{};
  std::uint64_t last_rejected_ = 0;
  bool counters_truncated_logged_ = false;
  LcmBridge* lcm_ = nullptr;
  foxglove::Server* foxglove_ = nullptr;
};

}  // namespace dualpose::service
