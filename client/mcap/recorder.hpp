#pragma once
/// @file mcap/recorder.hpp
/// A recorder: producers (DDS listener threads, a service's pipeline) push messages into a
/// bounded queue, one copy each; one writer thread takes them out and writes the MCAP file(s),
/// so that compression, CRCs, file I/O and any per-channel work (transcoding a sample to its wire
/// form, deriving more messages from it) never run on a producer's thread.
///
///   Recorder recorder({.path = "run.mcap", .max_bytes = 64 << 20, .keep_files = 8});
///   const auto schema = recorder.add_schema({0, "dualpose::msg::Twist", "omgidl", idl});
///   const auto channel = recorder.add_channel({0, schema, "dualpose/twist", "cdr", {}});
///   recorder.push(channel, seq, receive_ns, source_ns, bytes);   // any thread, never throws
///   recorder.close();                                              // drains; throws a write error
///
/// Files: with max_bytes 0 one file, `path`; otherwise `<stem>_0001.mcap`, `<stem>_0002.mcap`, ...
/// each at most max_bytes (a single message larger than that gets a file of its own), every file
/// complete and indexed on its own, each declaring every schema and channel added so far (same
/// ids in every file); keep_files N deletes the oldest file once there are more than N.
/// A chunk is closed once it holds WriterOptions::chunk_size bytes or has been open for
/// chunk_interval, whichever comes first: a recorder killed outright loses at most that.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "mcap/bytes.hpp"
#include "mcap/format.hpp"
#include "mcap/writer.hpp"

namespace dualpose::mcap {

/// What push() does when the queue is full.
enum class Overflow : std::uint8_t {
  Block,  ///< wait for room (a recording tool: back-pressure on the transport, nothing lost)
  Drop,   ///< drop the message and count it (a service's flight recorder: the pipeline never waits)
};

struct RecorderOptions {
  std::string path;
  WriterOptions writer;
  std::uint64_t max_bytes = 0;          ///< 0: a single file
  std::size_t keep_files = 0;           ///< with max_bytes: keep the newest N files (0: all)
  std::size_t queue_bytes = 64u << 20;  ///< the queue's capacity (payloads plus 32 bytes each)
  Overflow overflow = Overflow::Block;
  /// Touch every page of the queue at construction, so that no push takes a page fault (a fresh
  /// page costs the producer a fault and the kernel's zeroing the first time round the ring: most
  /// of a push's price in the service's first 64 MiB, BENCHMARKS.md "MCAP recorder"). Costs the
  /// queue's size in resident memory from the start.
  bool prefault = false;
  std::chrono::milliseconds chunk_interval{1000};  ///< 0: chunks close by size only
};

struct RecorderStats {
  std::uint64_t messages = 0;  ///< written to files (derived messages included)
  std::uint64_t bytes = 0;     ///< of every file written, the open one as far as it goes
  std::uint64_t dropped = 0;   ///< pushes refused (queue full with Overflow::Drop, or after a write error)
  std::uint64_t files = 0;     ///< files begun
};

/// The writer thread's handle on the open file, for a channel's Derive function.
class DerivedOutput {
 public:
  virtual ~DerivedOutput() = default;
  /// Writes a message on a declared channel (its log time as given).
  virtual void write(const MessageHeader& header, std::span<const std::uint8_t> data) = 0;
};

/// Per-channel work on the writer thread.
struct ChannelHooks {
  /// Turns a pushed payload into the message's data (e.g. a fixed-size sample into its CDR);
  /// empty: the payload is the data.
  std::function<void(std::span<const std::uint8_t> payload, Bytes& data)> transcode;
  /// Called after each message of the channel is written, with its data: may write derived
  /// messages (on other channels) through the output. Exceptions are counted, not propagated.
  std::function<void(const MessageHeader& header, std::span<const std::uint8_t> data, DerivedOutput& out)> derive;
};

class Recorder {
 public:
  /// Creates the first file and starts the writer thread; throws if the file cannot be created.
  explicit Recorder(RecorderOptions options);
  /// close(), errors swallowed.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Declares a schema (its id is assigned: the argument's is ignored); thread-safe. Declaring
  /// the same name, encoding and data again returns the first id.
  std::uint16_t add_schema(Schema schema);
  /// Declares a channel (id assigned; schema_id one add_schema returned, or 0); thread-safe. A
  /// channel declared before a push of its messages reaches the file before them.
  std::uint16_t add_channel(Channel channel, ChannelHooks hooks = {});

  /// Queues a message: copies `payload` once. Thread-safe, never throws; false when it was dropped.
  bool push(std::uint16_t channel, std::uint32_t sequence, Timestamp log_time, Timestamp publish_time,
            std::span<const std::uint8_t> payload) noexcept;

  /// Writes everything queued, finishes the file and stops the thread. Throws std::runtime_error
  /// with the first write error, if there was one. Idempotent.
  void close();

  RecorderStats stats() const noexcept;
  /// The files begun so far that are still on disk (oldest first).
  std::vector<std::string> files() const;
  /// The path of file number n (1-based) of a rotating recorder: run.mcap -> run_0001.mcap.
  static std::string numbered_path(const std::string& path, std::uint64_t n);

 private:
  struct Declaration;
  struct Queue;
  void run() noexcept;
  void write_message(const MessageHeader& header, std::span<const std::uint8_t> payload);
  void start_file();
  void rotate_if_needed(std::uint64_t data_bytes);
  void fail(const std::string& what) noexcept;

  RecorderOptions options_;
  std::unique_ptr<Queue> queue_;

  // Declarations: added by any thread (under the queue's lock), taken by the writer thread.
  std::vector<Schema> schemas_;  // every schema declared, by id - 1
  std::vector<Declaration> declared_;
  std::size_t schemas_taken_ = 0, channels_taken_ = 0;

  // The writer thread's state.
  std::unique_ptr<Writer> writer_;
  std::vector<Declaration> channels_;  // by id - 1, as taken
  std::vector<Schema> file_schemas_;
  std::uint64_t file_number_ = 0;
  std::uint64_t closed_files_bytes_ = 0;
  std::deque<std::string> files_;
  mutable std::mutex files_mutex_;
  Bytes transcoded_;
  std::chrono::steady_clock::time_point chunk_opened_;
  std::string error_;
  std::atomic<bool> failed_{false};
  std::atomic<std::uint64_t> messages_{0}, bytes_{0}, dropped_{0}, files_begun_{0};
  std::thread thread_;
  bool closed_ = false;
};

}  // namespace dualpose::mcap
