#include "recording/player.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <thread>

namespace dualpose::recording {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kReaderSettle = std::chrono::milliseconds(500);

std::string channel_name(const mcap::Channel& c) {
  return "channel " + std::to_string(c.id) + " (\"" + c.topic + "\")";
}

}  // namespace

Player::Player(const dds::Participant& participant, const std::string& path, PlayOptions options)
    : options_(std::move(options)), reader_(path), writer_of_channel_(65536, -1) {
  reader_.complete_from_scan();
  std::vector<std::string> wanted = options_.topics;
  std::vector<bool> matched_name(wanted.size(), false);
  for (const auto& [id, channel] : reader_.channels()) {
    const mcap::Schema* schema = channel.schema_id != 0 ? &reader_.schemas().at(channel.schema_id) : nullptr;
    const std::optional<TopicSpec> spec = spec_of_channel(channel, schema);
    bool selected = false;
    for (std::size_t i = 0; i < wanted.size(); ++i)
      if (wanted[i] == channel.topic || (spec && wanted[i] == spec->name)) selected = true, matched_name[i] = true;
    if (wanted.empty()) selected = spec && spec->played_by_default;
    if (!selected) continue;
    if (!spec) {
      if (channel.message_encoding == "cdr" && schema == nullptr)
        throw std::invalid_argument(channel_name(channel) +
                                    " has no schema: its type, and so its DDS topic, is unknown");
      throw std::invalid_argument(channel_name(channel) + " (" + (schema ? schema->name : channel.message_encoding) +
                                  ") is not a DDS topic dualpose knows: it cannot be played");
    }
    writer_of_channel_[id] = static_cast<int>(channels_.size());
    channels_.push_back({*spec, id, 0});
    writers_.push_back(std::make_unique<RawWriter>(participant, *spec));
  }
  for (std::size_t i = 0; i < wanted.size(); ++i)
    if (!matched_name[i]) throw std::invalid_argument(path + " has no channel \"" + wanted[i] + "\"");
  if (const auto& st = reader_.statistics())
    for (PlayedChannel& c : channels_)
      if (const auto it = st->channel_message_counts.find(c.channel_id); it != st->channel_message_counts.end())
        c.messages = it->second;
}

std::int32_t Player::matched_readers() const {
  std::int32_t n = std::numeric_limits<std::int32_t>::max();
  for (const auto& w : writers_) n = std::min(n, w->matched());
  return writers_.empty() ? 0 : n;
}

bool Player::wait_for_readers(std::int32_t n, std::chrono::nanoseconds timeout) const {
  const auto deadline = Clock::now() + timeout;
  for (const auto& w : writers_)
    if (!w->wait_for_readers(n, std::max<std::chrono::nanoseconds>(deadline - Clock::now(), {}))) return false;
  // The writer learns of a reader before (or after) the reader learns of the writer, and a
  // volatile reader (a ROS 2 node's, a recorder's set_pose) misses what is written before its own
  // side of the match: the readers get a moment to see the player too.
  std::this_thread::sleep_for(kReaderSettle);
  return true;
}

bool Player::wait_for_acks(std::chrono::nanoseconds timeout) const {
  const auto deadline = Clock::now() + timeout;
  bool all = true;
  for (const auto& w : writers_)
    all = w->wait_for_acks(std::max<std::chrono::nanoseconds>(deadline - Clock::now(), {})) && all;
  return all;
}

std::uint64_t Player::play(const std::function<bool()>& stop, const std::function<void(std::uint64_t)>& progress) {
  if (channels_.empty()) return 0;
  const auto& st = reader_.statistics();
  const mcap::Timestamp first = st ? st->message_start_time : 0;
  mcap::ReadOptions read;
  read.start = first + static_cast<mcap::Timestamp>(options_.start_s * 1e9);
  if (options_.duration_s > 0) read.end = read.start + static_cast<mcap::Timestamp>(options_.duration_s * 1e9);
  read.channel_filter = [this](const mcap::Channel& c) { return writer_of_channel_[c.id] >= 0; };
  std::uint64_t written = 0;
  auto wall = Clock::now();
  do {
    std::optional<mcap::Timestamp> t0;
    mcap::Timestamp last = 0;
    const auto loop_start = wall;
    reader_.read_messages(read, [&](const mcap::MessageView& m) {
      if (!t0) t0 = m.header.log_time;
      last = std::max(last, m.header.log_time);
      if (options_.rate > 0 && m.header.log_time > *t0) {
        const auto due = loop_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                                          static_cast<double>(m.header.log_time - *t0) * 1e-9 / options_.rate));
        while (Clock::now() < due) {
          if (stop()) return false;
          std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(100)));
        }
      }
      if (stop()) return false;
      writers_[static_cast<std::size_t>(writer_of_channel_[m.channel.id])]->write(m.data);
      ++written;
      if (progress) progress(written);
      return true;
    });
    // The next loop starts where this one's last message was due (plus one message gap, none here).
    if (t0 && options_.rate > 0)
      wall = loop_start + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(static_cast<double>(last - *t0) * 1e-9 / options_.rate));
    else
      wall = Clock::now();
  } while (options_.loop && !stop());
  return written;
}

}  // namespace dualpose::recording
