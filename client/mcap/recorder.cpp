#include "mcap/recorder.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace dualpose::mcap {
namespace {

/// The header of an entry in the queue's ring; the payload follows, the entry padded to 8 bytes.
struct EntryHeader {
  std::uint32_t size;
  std::uint16_t channel;
  std::uint16_t kind;  // kMessage, or kWrap: the rest of the ring up to its end is unused
  std::uint32_t sequence;
  std::uint32_t reserved;
  std::uint64_t log_time;
  std::uint64_t publish_time;
};
static_assert(sizeof(EntryHeader) == 32);
constexpr std::uint16_t kMessage = 0, kWrap = 1;

constexpr std::uint64_t align8(std::uint64_t n) { return (n + 7) & ~std::uint64_t{7}; }

/// The writer thread looks at the queue at least this often when little comes in.
constexpr auto kIdleWake = std::chrono::milliseconds(10);

}  // namespace

struct Recorder::Declaration {
  Channel channel;
  ChannelHooks hooks;
};

/// A ring of bytes with monotonic read and write positions (an entry never wraps: the bytes before
/// the ring's end that cannot hold it are skipped), a lock and two condition variables. The
/// writer thread reads entries in place, without the lock, between `read` and the `write` it saw.
struct Recorder::Queue {
  explicit Queue(std::size_t bytes)
      : capacity(std::max<std::uint64_t>(align8(bytes), 4096)),
        ring(std::make_unique_for_overwrite<std::uint8_t[]>(static_cast<std::size_t>(capacity))) {}
  std::mutex mutex;
  std::condition_variable data, room;
  std::uint64_t capacity;
  std::unique_ptr<std::uint8_t[]> ring;
  std::uint64_t write = 0, read = 0;
  /// A producer wakes the waiting writer once this much is queued (a producer waiting for room
  /// always finds the writer at work: it is at most an eighth of the ring).
  std::uint64_t wake_bytes = std::min<std::uint64_t>(256 * 1024, capacity / 8);
  bool closing = false;
  bool writer_waiting = false;
  int producers_waiting = 0;
};

Recorder::Recorder(RecorderOptions options)
    : options_(std::move(options)), queue_(std::make_unique<Queue>(options_.queue_bytes)) {
  start_file();  // a path that cannot be written fails before the queue's pages are touched
  if (options_.prefault) std::memset(queue_->ring.get(), 0, static_cast<std::size_t>(queue_->capacity));
  thread_ = std::thread([this] { run(); });
}

Recorder::~Recorder() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw; close() reports it
  }
}

std::string Recorder::numbered_path(const std::string& path, std::uint64_t n) {
  char number[32];
  std::snprintf(number, sizeof number, "_%04llu", static_cast<unsigned long long>(n));
  const std::string ext = ".mcap";
  if (path.size() > ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0)
    return path.substr(0, path.size() - ext.size()) + number + ext;
  return path + number;
}

std::uint16_t Recorder::add_schema(Schema schema) {
  const std::lock_guard lock(queue_->mutex);
  for (const Schema& s : schemas_)
    if (s.name == schema.name && s.encoding == schema.encoding && s.data == schema.data) return s.id;
  if (schemas_.size() >= 0xFFFF) throw std::length_error("mcap recorder: more than 65535 schemas");
  schema.id = static_cast<std::uint16_t>(schemas_.size() + 1);
  schemas_.push_back(std::move(schema));
  return schemas_.back().id;
}

std::uint16_t Recorder::add_channel(Channel channel, ChannelHooks hooks) {
  const std::lock_guard lock(queue_->mutex);
  if (channel.schema_id > schemas_.size())
    throw std::invalid_argument("mcap recorder: channel " + channel.topic + " names an undeclared schema");
  if (declared_.size() >= 0xFFFF) throw std::length_error("mcap recorder: more than 65535 channels");
  channel.id = static_cast<std::uint16_t>(declared_.size() + 1);
  declared_.push_back({std::move(channel), std::move(hooks)});
  return declared_.back().channel.id;
}

bool Recorder::push(std::uint16_t channel, std::uint32_t sequence, Timestamp log_time, Timestamp publish_time,
                    std::span<const std::uint8_t> payload) noexcept {
  Queue& q = *queue_;
  const std::uint64_t need = align8(sizeof(EntryHeader) + payload.size());
  if (need > q.capacity / 2 || failed_.load(std::memory_order_relaxed)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  std::unique_lock lock(q.mutex);
  for (;;) {
    if (q.closing) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    const std::uint64_t to_end = q.capacity - q.write % q.capacity;
    const std::uint64_t total = need + (to_end < need ? to_end : 0);
    if (q.capacity - (q.write - q.read) >= total) break;
    if (options_.overflow == Overflow::Drop) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    if (q.writer_waiting) {  // a full queue is worth a wake-up
      q.writer_waiting = false;
      q.data.notify_one();
    }
    ++q.producers_waiting;
    q.room.wait(lock);
    --q.producers_waiting;
  }
  std::uint64_t at = q.write % q.capacity;
  if (const std::uint64_t to_end = q.capacity - at; to_end < need) {
    if (to_end >= sizeof(EntryHeader)) {
      const EntryHeader wrap{0, 0, kWrap, 0, 0, 0, 0};
      std::memcpy(q.ring.get() + at, &wrap, sizeof wrap);
    }
    q.write += to_end;
    at = 0;
  }
  const EntryHeader h{
      static_cast<std::uint32_t>(payload.size()), channel, kMessage, sequence, 0, log_time, publish_time};
  std::memcpy(q.ring.get() + at, &h, sizeof h);
  if (!payload.empty()) std::memcpy(q.ring.get() + at + sizeof h, payload.data(), payload.size());
  q.write += need;
  // The writer is woken once a batch is worth it (or by its own timer): one wake-up per message
  // would cost the producer a system call each.
  const bool wake = q.writer_waiting && q.write - q.read >= q.wake_bytes;
  if (wake) q.writer_waiting = false;
  lock.unlock();
  if (wake) q.data.notify_one();
  return true;
}

void Recorder::close() {
  {
    const std::lock_guard lock(queue_->mutex);
    if (closed_) return;
    closed_ = true;
    queue_->closing = true;
  }
  queue_->data.notify_one();
  queue_->room.notify_all();
  if (thread_.joinable()) thread_.join();
  if (failed_) throw std::runtime_error(error_);
}

RecorderStats Recorder::stats() const noexcept {
  RecorderStats s;
  s.messages = messages_.load(std::memory_order_relaxed);
  s.bytes = bytes_.load(std::memory_order_relaxed);
  s.dropped = dropped_.load(std::memory_order_relaxed);
  s.files = files_begun_.load(std::memory_order_relaxed);
  return s;
}

std::vector<std::string> Recorder::files() const {
  const std::lock_guard lock(files_mutex_);
  return {files_.begin(), files_.end()};
}

void Recorder::fail(const std::string& what) noexcept {
  if (!failed_.exchange(true)) error_ = what;
}

void Recorder::start_file() {
  const std::uint64_t n = ++file_number_;
  const std::string path = options_.max_bytes == 0 ? options_.path : numbered_path(options_.path, n);
  writer_ = std::make_unique<Writer>(std::make_unique<FileSink>(path), options_.writer);
  for (const Schema& s : file_schemas_) writer_->add_schema(s);
  for (const Declaration& d : channels_) writer_->add_channel(d.channel);
  files_begun_.fetch_add(1, std::memory_order_relaxed);
  const std::lock_guard lock(files_mutex_);
  files_.push_back(path);
  while (options_.max_bytes != 0 && options_.keep_files != 0 && files_.size() > options_.keep_files) {
    ::unlink(files_.front().c_str());  // an old file already gone is no error
    files_.pop_front();
  }
}

void Recorder::rotate_if_needed(std::uint64_t data_bytes) {
  if (options_.max_bytes == 0 || writer_->statistics().message_count == 0) return;
  if (writer_->size_if_closed_after(data_bytes) <= options_.max_bytes) return;
  if (writer_->open_chunk_bytes() > 0) {
    writer_->flush_chunk();  // compressed, the open chunk may leave room for the message
    if (writer_->size_if_closed_after(data_bytes) <= options_.max_bytes) return;
  }
  writer_->close();
  closed_files_bytes_ += writer_->size();
  start_file();
}

void Recorder::write_message(const MessageHeader& header, std::span<const std::uint8_t> payload) {
  if (header.channel_id == 0 || header.channel_id > channels_.size()) return;  // never declared: nothing to write
  const Declaration& d = channels_[header.channel_id - 1u];
  std::span<const std::uint8_t> data = payload;
  if (d.hooks.transcode) {
    d.hooks.transcode(payload, transcoded_);
    data = transcoded_;
  }
  struct Output final : DerivedOutput {
    Recorder& r;
    explicit Output(Recorder& recorder) : r(recorder) {}
    void write(const MessageHeader& h, std::span<const std::uint8_t> bytes) override {
      if (h.channel_id == 0 || h.channel_id > r.channels_.size()) return;
      r.rotate_if_needed(bytes.size());
      r.writer_->write(h, bytes);
      r.messages_.fetch_add(1, std::memory_order_relaxed);
    }
  };
  rotate_if_needed(data.size());
  if (writer_->open_chunk_bytes() == 0) chunk_opened_ = std::chrono::steady_clock::now();
  writer_->write(header, data);
  messages_.fetch_add(1, std::memory_order_relaxed);
  if (d.hooks.derive) {
    Output out(*this);
    try {
      d.hooks.derive(header, data, out);
    } catch (const std::exception&) {  // a message it cannot derive from is recorded all the same
    }
  }
}

void Recorder::run() noexcept {
  Queue& q = *queue_;
  for (;;) {
    std::uint64_t end = 0;
    bool closing = false;
    std::vector<Schema> new_schemas;
    std::vector<Declaration> new_channels;
    {
      std::unique_lock lock(q.mutex);
      // Until a batch is there, the open chunk is due, or a little while has passed with less.
      auto until = std::chrono::steady_clock::now() + kIdleWake;
      if (options_.chunk_interval.count() > 0 && writer_->open_chunk_bytes() > 0)
        until = std::min(until, chunk_opened_ + options_.chunk_interval);
      while (q.write - q.read < q.wake_bytes && !q.closing) {
        q.writer_waiting = true;
        if (q.data.wait_until(lock, until) == std::cv_status::timeout) break;
      }
      q.writer_waiting = false;
      end = q.write;
      closing = q.closing;
      new_schemas.assign(schemas_.begin() + static_cast<std::ptrdiff_t>(schemas_taken_), schemas_.end());
      new_channels.assign(declared_.begin() + static_cast<std::ptrdiff_t>(channels_taken_), declared_.end());
      schemas_taken_ = schemas_.size();
      channels_taken_ = declared_.size();
    }
    if (!failed_) {
      try {
        for (Schema& s : new_schemas) {
          writer_->add_schema(s);
          file_schemas_.push_back(std::move(s));
        }
        for (Declaration& d : new_channels) {
          writer_->add_channel(d.channel);
          channels_.push_back(std::move(d));
        }
      } catch (const std::exception& e) {
        fail(e.what());
      }
    }
    for (std::uint64_t pos = q.read; pos < end;) {
      const std::uint64_t at = pos % q.capacity;
      const std::uint64_t to_end = q.capacity - at;
      EntryHeader h{};
      if (to_end >= sizeof h) std::memcpy(&h, q.ring.get() + at, sizeof h);
      if (to_end < sizeof h || h.kind == kWrap) {
        pos += to_end;
        continue;
      }
      pos += align8(sizeof h + h.size);
      if (failed_) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      try {
        write_message({h.channel, h.sequence, h.log_time, h.publish_time},
                      std::span<const std::uint8_t>(q.ring.get() + at + sizeof h, h.size));
      } catch (const std::exception& e) {
        fail(e.what());
      }
    }
    {
      const std::lock_guard lock(q.mutex);
      q.read = end;
      if (q.producers_waiting > 0) q.room.notify_all();
    }
    if (!failed_) {
      try {
        if (options_.chunk_interval.count() > 0 && writer_->open_chunk_bytes() > 0 &&
            std::chrono::steady_clock::now() - chunk_opened_ >= options_.chunk_interval)
          writer_->flush_chunk();
        bytes_.store(closed_files_bytes_ + writer_->size(), std::memory_order_relaxed);
      } catch (const std::exception& e) {
        fail(e.what());
      }
    }
    if (closing) {
      const std::lock_guard lock(q.mutex);
      if (q.read == q.write) break;
    }
  }
  if (!failed_) {
    try {
      writer_->close();
      bytes_.store(closed_files_bytes_ + writer_->size(), std::memory_order_relaxed);
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }
}

}  // namespace dualpose::mcap
