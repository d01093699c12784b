// The MCAP recorder (issue 21): how fast it records, what it costs, how large the files are, each
// beside a baseline measured in the same run (BENCHMARKS.md, "MCAP recorder").
//
// A "pose update" is what the service puts on the wire per twist with every topic subscribed: the
// twist, its dual_quaternion, dual_tensor, position_quaternion, two rodrigues (orders 1 and 2) and
// screw poses, as Cyclone serializes them; recording it also writes one /dualpose/frames message.
//
//   BM_Record/<compression>/<zstd level>  `dualpose record`'s path: CDR bytes pushed, frames derived,
//                                 chunks compressed and written; updates/s, CPU per update and per
//                                 message (all threads), file bytes per update.
//   BM_FlightRecorder/<c>         the service's path (item 3): the fixed-size structs pushed, the
//                                 writer thread encodes them to CDR, then as above.
//   BM_WriteBaseline              the same CDR bytes written raw (write(2), 1 MiB blocks): storage.
//   BM_Push / BM_CopyBaseline     the producer's cost of one push into the queue (the flight
//                                 recorder's price per message on the pipeline thread) beside one
//                                 memcpy of the same bytes (recording off: nothing).
//
//   build/bin/dualpose_mcap_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "dds/convert.hpp"
#include "dualpose/cayley.hpp"
#include "dualpose/screw.hpp"
#include "mcap/recorder.hpp"
#include "recording/capture.hpp"
#include "recording/sample_cdr.hpp"
#include "recording/topics.hpp"

namespace {

using namespace dualpose;

constexpr int kUpdates = 20000;
constexpr int kBodies = 100;

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

std::string scratch_file(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("dualpose-mcap-bench-" + name)).string();
}

/// One pose update as samples: a moving body's twist and poses, filled as the service fills them.
struct Update {
  dualpose_msg_Twist twist{};
  dualpose_msg_DualQuaternionPose dq{};
  dualpose_msg_DualTensorPose dt{};
  dualpose_msg_PositionQuaternionPose pq{};
  dualpose_msg_RodriguesPose r1{}, r2{};
  dualpose_msg_ScrewPose screw{};
};

Update make_update(int i) {
  Update u;
  const std::string body = "body-" + std::to_string(i % kBodies);
  const double t = i * 1e-3;
  const DualVector w{Eigen::Vector3d(0.3 * std::sin(t), 0.2, 0.5 * std::cos(t)), Eigen::Vector3d(0.1, -0.2 * t, 0.3)};
  const Pose pose = Pose::from_rotation_position(Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ())),
                                                 Eigen::Vector3d(t, 0.5 * t, -0.25 * t));
  const auto stamp = static_cast<std::int64_t>(1'700'000'000'000'000'000 + i * 1'000'000LL);
  const auto seq = static_cast<std::uint64_t>(i / kBodies + 1);
  (void)dds::set_key(u.twist.body, body);
  dds::to_wire(TwistSample{stamp, seq, Frame::Body, w}, u.twist);
  char key[dds::kKeyBytes]{};
  (void)dds::set_key(key, body);
  dds::set_header(u.dq, key, stamp, seq), dds::fill(u.dq, pose);
  dds::set_header(u.dt, key, stamp, seq), dds::fill(u.dt, pose);
  dds::set_header(u.pq, key, stamp, seq), dds::fill(u.pq, pose);
  dds::set_header(u.r1, key, stamp, seq), dds::fill(u.r1, rodrigues(pose, cayley_order(1)));
  dds::set_header(u.r2, key, stamp, seq), dds::fill(u.r2, rodrigues(pose, cayley_order(2)));
  dds::set_header(u.screw, key, stamp, seq), dds::fill(u.screw, screw(pose));
  return u;
}

/// The topics of an update, in Update's order.
std::vector<recording::TopicSpec> update_topics() {
  std::vector<recording::TopicSpec> all = recording::dualpose_topics("dualpose/"), out;
  for (const char* name : {"twist", "pose/dual_quaternion", "pose/dual_tensor", "pose/position_quaternion",
                           "pose/rodrigues", "pose/rodrigues", "pose/screw"})
    out.push_back(recording::select_topics(all, {name}).front());
  return out;
}

/// Each update's messages as the wire has them (the CDR Cyclone writes).
struct WireUpdates {
  std::vector<std::vector<mcap::Bytes>> messages;  // [update][topic]
  std::uint64_t bytes = 0;
};
const WireUpdates& wire_updates() {
  static const WireUpdates w = [] {
    WireUpdates out;
    recording::SampleEncoder encoder;
    const std::vector<recording::TopicSpec> topics = update_topics();
    for (int i = 0; i < kUpdates; ++i) {
      const Update u = make_update(i);
      const void* samples[] = {&u.twist, &u.dq, &u.dt, &u.pq, &u.r1, &u.r2, &u.screw};
      std::vector<mcap::Bytes> m(topics.size());
      for (std::size_t k = 0; k < topics.size(); ++k) {
        encoder.encode(*topics[k].descriptor, samples[k], m[k]);
        out.bytes += m[k].size();
      }
      out.messages.push_back(std::move(m));
    }
    return out;
  }();
  return w;
}

void report(benchmark::State& state, double cpu_s, double bytes_per_update, std::uint64_t messages) {
  const double updates = static_cast<double>(state.iterations()) * kUpdates;
  state.counters["updates/s"] = benchmark::Counter(updates, benchmark::Counter::kIsRate);
  state.counters["msgs/s"] = benchmark::Counter(static_cast<double>(messages), benchmark::Counter::kIsRate);
  state.counters["cpu_us/update"] = cpu_s * 1e6 / updates;
  state.counters["cpu_ns/msg"] = cpu_s * 1e9 / static_cast<double>(messages);
  state.counters["bytes/update"] = bytes_per_update;
}

mcap::RecorderOptions options(const std::string& path, mcap::Compression c) {
  mcap::RecorderOptions o;
  o.path = path;
  o.writer.compression = c;
  return o;
}

/// Records the kUpdates updates again and again into one recorder. An iteration pushes them all
/// (`push_all`, which returns how many messages that writes, derived ones included) and ends when
/// the writer thread has written the last: the rate is the writer thread's, CPU is the whole
/// process's. Three untimed laps first, so that the queue's pages are touched, as in a recorder
/// that has run for a while (the first lap through fresh memory is page faults, not recording).
template <class PushAll>
void run_recording(benchmark::State& state, const mcap::RecorderOptions& o,
                   const std::function<PushAll(mcap::Recorder&)>& setup) {
  mcap::Recorder recorder(o);
  const PushAll push_all = setup(recorder);
  std::uint64_t expected = 0;
  const auto drain = [&] {
    while (recorder.stats().messages < expected) std::this_thread::sleep_for(std::chrono::microseconds(100));
  };
  for (int lap = 0; lap < 3; ++lap) expected += push_all(), drain();
  double cpu = 0;
  std::uint64_t messages = 0;
  for (auto _ : state) {
    const double cpu0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t n = push_all();
    expected += n;
    drain();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpu += process_cpu_s() - cpu0;
    messages += n;
  }
  recorder.close();
  if (recorder.stats().dropped != 0) state.SkipWithError("the queue overflowed");
  const double updates = static_cast<double>(state.iterations() + 3) * kUpdates;
  report(state, cpu, static_cast<double>(std::filesystem::file_size(o.path)) / updates, messages);
  std::filesystem::remove(o.path);
}

// `dualpose record`: CDR bytes in, as Capture pushes them (frames derived from position_quaternion).
void BM_Record(benchmark::State& state) {
  const auto compression = static_cast<mcap::Compression>(state.range(0));
  const WireUpdates& wire = wire_updates();
  using PushAll = std::function<std::uint64_t()>;
  mcap::RecorderOptions o = options(scratch_file("record.mcap"), compression);
  if (state.range(1) > 0) o.writer.zstd_level = static_cast<int>(state.range(1));
  run_recording<PushAll>(state, o, [&wire](mcap::Recorder& recorder) {
    const std::vector<recording::TopicSpec> topics = update_topics();
    const std::uint16_t frames = recording::declare_frames_channel(recorder);
    std::vector<std::uint16_t> channels;
    for (std::size_t k = 0; k < topics.size(); ++k)  // two rodrigues entries: one channel
      channels.push_back(k == 5 ? channels[4]
                                : recording::declare_channel(recorder, topics[k], k == 3 ? frames : 0, "world"));
    return PushAll([&recorder, &wire, channels, t = std::uint64_t{1'700'000'000'000'000'000ull}]() mutable {
      for (const auto& update : wire.messages)
        for (std::size_t k = 0; k < update.size(); ++k, t += 100) recorder.push(channels[k], 0, t, t, update[k]);
      return std::uint64_t{kUpdates} * 8;  // 7 pushed, 1 frames message derived
    });
  });
}

// The service's flight recorder: one struct copy per message, encoded on the writer thread.
void BM_FlightRecorder(benchmark::State& state) {
  const auto compression = static_cast<mcap::Compression>(state.range(0));
  static const std::vector<Update> updates = [] {
    std::vector<Update> u;
    for (int i = 0; i < kUpdates; ++i) u.push_back(make_update(i));
    return u;
  }();
  mcap::RecorderOptions o = options(scratch_file("flight.mcap"), compression);
  o.overflow = mcap::Overflow::Drop;
  using PushAll = std::function<std::uint64_t()>;
  run_recording<PushAll>(state, o, [](mcap::Recorder& recorder) {
    const std::vector<recording::TopicSpec> topics = update_topics();
    std::vector<std::uint16_t> channels;
    for (std::size_t k = 0; k < topics.size(); ++k)  // two rodrigues entries: one channel
      channels.push_back(k == 5
                             ? channels[4]
                             : recording::declare_channel(recorder, topics[k], 0, "world", recording::Payload::Sample));
    return PushAll([&recorder, channels, t = std::uint64_t{1'700'000'000'000'000'000ull}]() mutable {
      const auto as_bytes = [](const auto& m) {
        return std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(&m), sizeof m);
      };
      for (const Update& u : updates) {
        recorder.push(channels[0], 0, t, t, as_bytes(u.twist));
        recorder.push(channels[1], 0, t, t, as_bytes(u.dq));
        recorder.push(channels[2], 0, t, t, as_bytes(u.dt));
        recorder.push(channels[3], 0, t, t, as_bytes(u.pq));
        recorder.push(channels[4], 0, t, t, as_bytes(u.r1));
        recorder.push(channels[5], 0, t, t, as_bytes(u.r2));
        recorder.push(channels[6], 0, t, t, as_bytes(u.screw));
        t += 1000;
      }
      return std::uint64_t{kUpdates} * 7;
    });
  });
}

// Baseline: the same CDR bytes straight to a file, no framing, no compression, no thread.
void BM_WriteBaseline(benchmark::State& state) {
  const WireUpdates& wire = wire_updates();
  const std::string path = scratch_file("raw.bin");
  double cpu = 0;
  std::uint64_t bytes = 0, messages = 0;
  for (auto _ : state) {
    const double cpu0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    mcap::Bytes block;
    block.reserve(1 << 20);
    auto flush = [&] {
      if (::write(fd, block.data(), block.size()) != static_cast<ssize_t>(block.size())) state.SkipWithError("write");
      block.clear();
    };
    for (const auto& update : wire.messages)
      for (const mcap::Bytes& m : update) {
        if (block.size() + m.size() > block.capacity()) flush();
        block.insert(block.end(), m.begin(), m.end());
        ++messages;
      }
    flush();
    ::fdatasync(fd);
    ::close(fd);
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    cpu += process_cpu_s() - cpu0;
    bytes += std::filesystem::file_size(path);
  }
  report(state, cpu, static_cast<double>(bytes) / (static_cast<double>(state.iterations()) * kUpdates), messages);
  std::filesystem::remove(path);
}

// The producer's cost of one push (Drop: it never waits), a position_quaternion pose struct.
void BM_Push(benchmark::State& state) {
  const Update u = make_update(7);
  mcap::RecorderOptions o = options(scratch_file("push.mcap"), mcap::Compression::None);
  o.overflow = mcap::Overflow::Drop;
  o.queue_bytes = 64u << 20;
  mcap::Recorder recorder(o);
  const std::uint16_t channel = recorder.add_channel({0, 0, "pose", "cdr", {}});
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(&u.pq);
  std::uint64_t t = 0, dropped = 0;
  // Once around the ring first (paced by the writer), so that its pages are touched: steady state.
  for (std::uint64_t i = 0; i < 2 * o.queue_bytes / 152; ++i) {
    ++t;
    while (!recorder.push(channel, 0, t, t, {bytes, sizeof u.pq})) std::this_thread::yield();
  }
  while (recorder.stats().messages < t) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  for (auto _ : state) {
    ++t;
    dropped += recorder.push(channel, 0, t, t, {bytes, sizeof u.pq}) ? 0 : 1;
  }
  state.counters["dropped"] = static_cast<double>(dropped);
  recorder.close();
  std::filesystem::remove(o.path);
}

// Baseline: one memcpy of the same bytes into a ring (recording off costs nothing at all).
void BM_CopyBaseline(benchmark::State& state) {
  const Update u = make_update(7);
  std::vector<std::uint8_t> ring(64u << 20);
  std::size_t at = 0;
  for (auto _ : state) {
    if (at + sizeof u.pq > ring.size()) at = 0;
    std::memcpy(ring.data() + at, &u.pq, sizeof u.pq);
    benchmark::DoNotOptimize(ring.data() + at);
    at += (sizeof u.pq + 39) & ~std::size_t{7};
  }
}

BENCHMARK(BM_Record)
    ->ArgNames({"compression", "zstd_level"})
    ->Args({static_cast<int>(mcap::Compression::Zstd), 1})  // the default
    ->Args({static_cast<int>(mcap::Compression::Zstd), 3})  // zstd's own default level
    ->Args({static_cast<int>(mcap::Compression::Lz4), 0})
    ->Args({static_cast<int>(mcap::Compression::None), 0})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlightRecorder)
    ->ArgName("compression")
    ->Arg(static_cast<int>(mcap::Compression::Zstd))
    ->Arg(static_cast<int>(mcap::Compression::None))
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteBaseline)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Push)->Iterations(300000);  // 45 MB of entries: the queue never overflows, the writer drains it meanwhile
BENCHMARK(BM_CopyBaseline);

}  // namespace

BENCHMARK_MAIN();
