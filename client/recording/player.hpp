#pragma once
/// @file recording/player.hpp
/// Play: a recording's messages back onto DDS (`dualpose play`), each as its recorded bytes, at
/// the recorded pace: message i goes out (log_time_i - log_time_first) / rate after the first.
/// Every channel a DDS topic stands behind can be played (recording/topics.hpp,
/// spec_of_channel); by default the twists and set poses, which is what makes a fresh dualposed
/// publish the recorded poses again.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dds/entity.hpp"
#include "mcap/reader.hpp"
#include "recording/raw_dds.hpp"
#include "recording/topics.hpp"

namespace dualpose::recording {

struct PlayOptions {
  /// Channels to play, by --topics name ("twist", "set_pose", "pose/rodrigues", "tf", ...) or
  /// channel topic; empty: those played by default.
  std::vector<std::string> topics;
  double rate = 1.0;        ///< speed factor; 0: as fast as the writers take them
  bool loop = false;        ///< start over at the end, until stopped
  double start_s = 0.0;     ///< skip this much of the recording (from its first message)
  double duration_s = 0.0;  ///< play this much of it (0: to the end)
};

struct PlayedChannel {
  TopicSpec spec;
  std::uint16_t channel_id = 0;
  std::uint64_t messages = 0;  ///< in the file
};

class Player {
 public:
  /// Opens the file (Reader: every length and CRC checked) and makes a writer per selected
  /// channel. Throws mcap::FormatError for a bad file, std::invalid_argument for a --topics name
  /// the file does not have or a channel that cannot be played (no schema, unknown type).
  Player(const dds::Participant& participant, const std::string& path, PlayOptions options);
  const std::vector<PlayedChannel>& channels() const noexcept { return channels_; }
  /// Readers matched on the writer of the channel with the fewest (e.g. a dualposed on twist).
  std::int32_t matched_readers() const;
  /// True once every writer has `n` matched readers, and 0.5 s later (the readers' side of the
  /// match: a volatile reader misses what is written before it).
  bool wait_for_readers(std::int32_t n, std::chrono::nanoseconds timeout) const;
  /// Plays; returns the messages written. `stop` is polled between messages and while waiting.
  /// Throws std::runtime_error if Cyclone refuses a message (bytes that are not a valid sample).
  std::uint64_t play(const std::function<bool()>& stop, const std::function<void(std::uint64_t)>& progress = {});
  /// Waits until every reader acknowledged every message played.
  bool wait_for_acks(std::chrono::nanoseconds timeout) const;

 private:
  PlayOptions options_;
  mcap::Reader reader_;
  std::vector<PlayedChannel> channels_;
  std::vector<std::unique_ptr<RawWriter>> writers_;  // by index in channels_
  std::vector<int> writer_of_channel_;               // channel id -> index, -1: not played
};

}  // namespace dualpose::recording
