#pragma once
// The service's flight recorder (`dualposed --record FILE`, service.record; docs/mcap.md §Flight
// recorder): an MCAP file, in the layout `dualpose record` writes, of what the pipeline integrated
// and what it published. The pipeline pays one copy per message: a fixed-size wire struct built on
// the stack and pushed into the recorder's queue (mcap::Overflow::Drop: a full queue drops and
// counts, the pipeline never waits); CDR encoding, the derived frames, compression and file I/O run
// on the recorder's writer thread.
//   - <prefix>twist: every twist handed to a body's timeline (pipeline/sample_tap.hpp), accepted or
//     rejected there; <prefix>set_pose: every set pose applied to one. `dualpose integrate --input`
//     over the file gives the poses the service published (for bodies that started in this run:
//     a state restored from a checkpoint, a standby's active instance or another shard is not in
//     the file).
//   - <prefix>pose/dual_quaternion: every pose the pipeline published for a sample (not the
//     catch-ups' repeats), whatever dds.topics says; and /dualpose/frames derived from it.
// The log time of every message is the wall clock when the pipeline handed it over, made strictly
// increasing, so that a reader's log-time order is the pipeline's order.
#include "config/config.hpp"
#include "pipeline/counters.hpp"
#include "pipeline/pose_sink.hpp"
#include "pipeline/sample_tap.hpp"

#include "mcap/recorder.hpp"

#include <spdlog/logger.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace dualpose::service {

class FlightRecorder final : public PoseSink, public SampleTap {
 public:
  /// Creates the first file of `config.record` (service.record_max_bytes, .record_keep_files) and
  /// starts the writer thread. @throws std::runtime_error naming the key's source and the path when
  /// the file cannot be created (a directory that does not exist or cannot be written).
  FlightRecorder(const ServiceConfig& config, std::shared_ptr<spdlog::logger> log);
  /// close(), errors logged.
  ~FlightRecorder() override;
  FlightRecorder(const FlightRecorder&) = delete;
  FlightRecorder& operator=(const FlightRecorder&) = delete;

  // SampleTap: what the pipeline integrates.
  void twist(const BodyName& body, const TwistArrival& twist) noexcept override;
  void set_pose(const BodyName& body, std::int64_t stamp_ns, const Pose& pose) noexcept override;
  // PoseSink: what it publishes. Counted in the recorder's counters, not in poses_published (no
  // transport wrote it).
  PublishCount publish(const PoseUpdate& update) noexcept override;
  /// A catch-up repeats poses already recorded: nothing to record.
  PublishCount catch_up(const PoseUpdate& update) noexcept override {
    (void)update;
    return {};
  }

  /// Writes what is queued and finishes the file (complete, indexed); logs a write error. Idempotent.
  void close() noexcept;
  /// recorder_messages, recorder_bytes, recorder_dropped, recorder_files.
  void add_counters(Counters& counters) const;
  /// The files on disk, oldest first.
  std::vector<std::string> files() const { return recorder_->files(); }

 private:
  /// Queues one struct of a channel's wire type.
  void push(std::uint16_t channel, std::uint64_t seq, std::span<const std::uint8_t> sample) noexcept;
  /// The wall clock in ns, strictly above the last value it returned (called under the pipeline's
  /// lock, like every caller above).
  std::uint64_t next_log_time() noexcept;

  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<mcap::Recorder> recorder_;
  std::uint16_t twist_channel_ = 0, set_pose_channel_ = 0, pose_channel_ = 0;
  std::uint64_t last_log_time_ = 0;
};

}  // namespace dualpose::service
