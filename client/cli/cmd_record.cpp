// dualpose record FILE.mcap [--topics T,...] [--ros2 [--ros2-namespace NS]] [--domain D] [--prefix P]
//                 [--compression zstd|lz4|none] [--chunk-size SIZE] [--chunk-interval S]
//                 [--duration S] [--max-bytes SIZE [--keep N]] [--world-frame F] [--no-frames] [--quiet]
// dualpose record --recover BROKEN.mcap OUT.mcap [--compression C] [--chunk-size SIZE]
//
// Records dualpose's DDS topics into an MCAP file (docs/mcap.md): every sample as it came off the
// wire (its CDR), one channel per topic, the derived /dualpose/frames channel for Foxglove, until
// SIGINT/SIGTERM or --duration; the file is then finished (summary, indexes). A recorder killed
// outright leaves every chunk it completed readable: --recover writes them to a complete file.
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.hpp"
#include "cli/transport.hpp"
#include "mcap/compression.hpp"
#include "mcap/recorder.hpp"
#include "mcap/recover.hpp"
#include "process/stop_signal.hpp"
#include "recording/capture.hpp"
#include "recording/topics.hpp"

namespace dualpose::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct RecordOptions {
  std::string path;
  std::vector<std::string> topics;
  bool ros2 = false;
  std::string ros2_namespace{"dualpose"};
  std::optional<std::uint32_t> domain;
  std::string prefix{wire::kDefaultTopicPrefix};
  std::string compression = "zstd";
  std::uint64_t chunk_size = 1024 * 1024;
  double chunk_interval_s = 1.0;
  double duration_s = 0.0;
  std::uint64_t max_bytes = 0;
  std::size_t keep = 0;
  std::string world_frame{"world"};
  bool no_frames = false;
  bool quiet = false;
  std::vector<std::string> recover;  // BROKEN OUT
};

mcap::WriterOptions writer_options(const RecordOptions& o) {
  mcap::WriterOptions w;
  w.compression = *mcap::compression_from_name(o.compression);
  w.chunk_size = o.chunk_size;
  return w;
}

std::string mebibytes(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return text;
}

void run_recover(const RecordOptions& o) {
  const mcap::RecoverReport r = mcap::recover(o.recover[0], o.recover[1], writer_options(o));
  std::fprintf(stderr, "dualpose record: recovered %llu messages on %llu channels from %llu chunks of %s into %s\n",
               static_cast<unsigned long long>(r.messages), static_cast<unsigned long long>(r.channels),
               static_cast<unsigned long long>(r.scan.chunks), o.recover[0].c_str(), o.recover[1].c_str());
  if (r.scan.chunks_skipped > 0)
    std::fprintf(stderr, "dualpose record: %llu corrupt chunks skipped\n",
                 static_cast<unsigned long long>(r.scan.chunks_skipped));
  if (!r.scan.problem.empty()) std::fprintf(stderr, "dualpose record: %s\n", r.scan.problem.c_str());
  if (r.scan.complete) std::fprintf(stderr, "dualpose record: (the file was complete already)\n");
}

/// The once-a-second progress line, on a terminal only (rewritten in place), as lcm-logger and
/// ros2 bag record show one.
class RecordProgress {
 public:
  explicit RecordProgress(bool quiet) : shown_(!quiet && ::isatty(STDERR_FILENO) == 1) {}
  void tick(const mcap::RecorderStats& s, std::size_t topics, std::int32_t writers, bool force = false) {
    const auto now = Clock::now();
    if (!shown_ || (!force && now < next_)) return;
    const double dt = std::chrono::duration<double>(now - last_).count();
    const double rate = dt > 0 ? static_cast<double>(s.messages - last_messages_) / dt : 0.0;
    std::fprintf(stderr, "\rdualpose record: %llu messages, %s, %.1f msg/s, %zu topics, %d matches%s   ",
                 static_cast<unsigned long long>(s.messages), mebibytes(s.bytes).c_str(), rate, topics, writers,
                 s.dropped > 0 ? (", " + std::to_string(s.dropped) + " dropped").c_str() : "");
    std::fflush(stderr);
    last_ = now, last_messages_ = s.messages, next_ = now + std::chrono::seconds(1);
  }
  void done() {
    if (shown_) std::fputc('\n', stderr);
  }

 private:
  bool shown_;
  Clock::time_point last_ = Clock::now(), next_ = last_;
  std::uint64_t last_messages_ = 0;
};

void run_record(const RecordOptions& o) {
  if (!o.recover.empty()) return run_recover(o);
  if (o.path.empty()) throw CLI::ValidationError("FILE", "the recording's path is required (or --recover BROKEN OUT)");
  if (o.keep > 0 && o.max_bytes == 0) throw CLI::ValidationError("--keep", "needs --max-bytes (files to rotate)");
  process::install_stop_handlers();

  std::vector<recording::TopicSpec> all =
      o.ros2 ? recording::ros2_topics(o.ros2_namespace) : recording::dualpose_topics(o.prefix);
  // The ROS 2 profile's odometry topics are found at run time, one per body: "odom" names them all.
  std::vector<std::string> names = o.topics;
  const bool odometry = o.ros2 && (names.empty() || std::erase(names, std::string("odom")) > 0);
  std::vector<recording::TopicSpec> topics;
  if (o.topics.empty()) {
    for (const recording::TopicSpec& s : all)
      if (s.recorded_by_default) topics.push_back(s);
  } else {
    try {
      topics = recording::select_topics(all, names);
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError("--topics", e.what());
    }
  }

  mcap::RecorderOptions ro;
  ro.path = o.path;
  ro.writer = writer_options(o);
  ro.writer.profile = o.ros2 ? "ros2" : "";
  ro.max_bytes = o.max_bytes;
  ro.keep_files = o.keep;
  ro.overflow = mcap::Overflow::Block;  // a recording tool loses nothing: DDS's flow control waits
  ro.chunk_interval = std::chrono::milliseconds(static_cast<std::int64_t>(o.chunk_interval_s * 1000.0));
  mcap::Recorder recorder(ro);

  const dds::Participant participant(o.domain ? static_cast<dds_domainid_t>(*o.domain) : DDS_DOMAIN_DEFAULT);
  recording::CaptureOptions co;
  co.topics = topics;
  co.frames = !o.no_frames && !o.ros2;  // ROS 2 tools read /tf; a json channel would not be a ROS 2 bag's
  co.world_frame = o.world_frame;
  co.ros2_odometry = odometry;
  co.ros2_namespace = o.ros2_namespace;
  {
    recording::Capture capture(participant, recorder, co);
    if (!o.quiet)
      std::fprintf(stderr, "dualpose record: recording %zu topics into %s (Ctrl-C to finish)\n", capture.topics(),
                   o.max_bytes > 0 ? mcap::Recorder::numbered_path(o.path, 1).c_str() : o.path.c_str());
    RecordProgress progress(o.quiet);
    const auto end =
        o.duration_s > 0
            ? Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.duration_s))
            : Clock::time_point::max();
    while (!process::stop_requested() && Clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      capture.discover();
      progress.tick(recorder.stats(), capture.topics(), capture.matched_writers());
    }
    progress.tick(recorder.stats(), capture.topics(), capture.matched_writers(), true);
    progress.done();
  }  // the readers go first: nothing is pushed after this
  recorder.close();
  const mcap::RecorderStats s = recorder.stats();
  if (!o.quiet) {
    const std::vector<std::string> files = recorder.files();
    std::fprintf(stderr, "dualpose record: wrote %llu messages, %s, in %zu file(s): %s%s\n",
                 static_cast<unsigned long long>(s.messages), mebibytes(s.bytes).c_str(), files.size(),
                 files.empty() ? "" : files.front().c_str(), files.size() > 1 ? (" .. " + files.back()).c_str() : "");
  }
}

}  // namespace

void register_record(CLI::App& app) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* sub = app.add_subcommand(
      "record",
      "Record dualpose's DDS topics into an MCAP file (docs/mcap.md), e.g. for Foxglove, `play`, `integrate`");
  sub->add_option("FILE", o->path, "The recording (with --max-bytes: FILE_0001.mcap, FILE_0002.mcap, ...)");
  sub->add_option("--topics", o->topics,
                  "Topics to record, comma-separated (default all but state): twist, set_pose, pose/dual_quaternion, "
                  "pose/dual_tensor, pose/position_quaternion, pose/rodrigues, pose/screw, status, status2, state; "
                  "with --ros2: twist, tf, odom")
      ->delimiter(',');
  sub->add_flag("--ros2", o->ros2,
                "Record the ROS 2 profile's topics (rt/<ns>/twist, rt/tf, each rt/<ns>/<body>/odom) as rosbag2 does "
                "(profile ros2)");
  sub->add_option("--ros2-namespace", o->ros2_namespace, "The ROS 2 profile's namespace")->capture_default_str();
  add_domain_option(*sub, o->domain);
  sub->add_option("--prefix", o->prefix, "Topic prefix of dualpose's topics")->capture_default_str();
  sub->add_option("--compression", o->compression, "Chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  sub->add_option("--chunk-size", o->chunk_size, "A chunk is closed once its records reach this size (e.g. 1MiB)")
      ->transform(CLI::AsSizeValue(true))
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 30))
      ->capture_default_str();
  sub->add_option("--chunk-interval", o->chunk_interval_s,
                  "... or once it is this many seconds old (0: by size only): what a kill -9 can lose at most")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  sub->add_option("--duration", o->duration_s, "Seconds to record (0: until Ctrl-C)")->check(CLI::NonNegativeNumber);
  sub->add_option("--max-bytes", o->max_bytes, "Rotate: each file at most this size (e.g. 512MiB; 0: one file)")
      ->transform(CLI::AsSizeValue(true));
  sub->add_option("--keep", o->keep, "With --max-bytes: keep the newest N files (0: all)");
  sub->add_option("--world-frame", o->world_frame, "Parent frame of /dualpose/frames")->capture_default_str();
  sub->add_flag("--no-frames", o->no_frames, "No derived /dualpose/frames channel");
  sub->add_flag("--quiet,-q", o->quiet, "No messages on stderr");
  sub->add_option("--recover", o->recover,
                  "BROKEN OUT: write every complete chunk of a recording that was never finished (killed) to a "
                  "complete file")
      ->expected(2);
  sub->callback([o] { run_record(*o); });
}

}  // namespace dualpose::cli
