// What the flight recorder (`dualposed --record`, service/flight_recorder/) costs the pipeline per
// twist, beside recording off in the same run: the real Pipeline, 1000 bodies, twists round-robin,
// published to a sink that keeps the pose (the transports' place), with and without the
// FlightRecorder as tap and sink writing a real MCAP file (zstd) under $TMPDIR. The pipeline
// thread's CPU time is the price asked about (one struct copied into the recorder's queue for the
// twist, one for its pose); the wall time adds what the writer thread (CDR, frames, zstd, write on
// the other core) takes from it on a shared machine. The counters say how much the writer thread
// kept up with: messages written and dropped per twist (a full queue drops, the pipeline never
// waits). Saturating and paced at a service's rate: BENCHMARKS.md "MCAP recorder".
#include <benchmark/benchmark.h>

#include <spdlog/sinks/null_sink.h>

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "config/config.hpp"
#include "flight_recorder/flight_recorder.hpp"
#include "pipeline/pipeline.hpp"
#include "round_robin_twists.hpp"

namespace {

using namespace dualpose;
using namespace dualpose::service;

constexpr int kBodies = 1000;

/// The pipeline of 1000 bodies with recording off (a sink that keeps the pose, the transports'
/// place) or on (that sink and the FlightRecorder, tap and sink, writing a real file under $TMPDIR).
class Bench {
 public:
  explicit Bench(bool recording)
      : log_(std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>())),
        bodies_(bench::body_names(kBodies)) {
    const char* tmp = std::getenv("TMPDIR");
    dir_ = std::filesystem::path(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") / "dualpose_flight_recorder_bench";
    std::filesystem::create_directories(dir_);
    ServiceConfig service_config;
    service_config.record = (dir_ / "bench.mcap").string();
    std::vector<PoseSink*> sinks{&keep_};
    if (recording) sinks.push_back(&recorder_.emplace(service_config, log_));
    pipeline_.emplace(config_, history_, kBodies, sinks, log_, 1'000'000'000);
    if (recording) pipeline_->set_tap(&*recorder_);
  }
  Bench(const Bench&) = delete;
  Bench& operator=(const Bench&) = delete;
  ~Bench() { std::filesystem::remove_all(dir_); }

  /// The next twist of the round-robin, into the pipeline.
  void twist() {
    bench::push_round_robin(*pipeline_, bodies_, k_);
    ++k_;
  }
  /// Finishes the file; the recorder's messages written and dropped per twist as counters.
  void report(benchmark::State& state) {
    benchmark::DoNotOptimize(keep_.last);
    if (!recorder_) return;
    recorder_->close();
    Counters counters;
    recorder_->add_counters(counters);
    counters.for_each([&](std::string_view name, std::uint64_t value) {
      if (name == "recorder_messages" || name == "recorder_dropped")
        state.counters[std::string(name.substr(9)) + "_per_twist"] =
            static_cast<double>(value) / static_cast<double>(k_);
    });
  }

 private:
  static inline const IntegratorConfig config_{};
  static inline const HistoryConfig history_{};
  std::shared_ptr<spdlog::logger> log_;
  std::vector<std::string> bodies_;
  std::filesystem::path dir_;
  bench::KeepLast keep_;
  std::optional<FlightRecorder> recorder_;
  std::optional<Pipeline> pipeline_;
  std::uint64_t k_ = 0;
};

const char* label(bool recording) { return recording ? "recording on (--record, zstd)" : "recording off (baseline)"; }

/// Saturating: twists back to back, some 5x the service's zero-loss rate; the writer thread cannot
/// keep up for long, so the queue fills and drops (counted): the worst case for the pipeline.
void BM_twist_saturating(benchmark::State& state) {
  const bool recording = state.range(0) != 0;
  Bench bench(recording);
  for (auto _ : state) bench.twist();
  bench.report(state);
  state.SetLabel(label(recording));
}
BENCHMARK(BM_twist_saturating)->Arg(0)->Arg(1);

/// Paced at 100 000 twists/s (above the service's zero-loss 80 000 - 90 000 over DDS), in batches of
/// 100 every millisecond: the writer thread keeps up. Time is the pipeline thread's CPU time per
/// batch of 100 (CLOCK_THREAD_CPUTIME_ID), so the figure is ns per 100 twists; the sleeps between
/// batches are not counted.
void BM_twist_paced(benchmark::State& state) {
  const bool recording = state.range(0) != 0;
  constexpr int kBatch = 100;
  Bench bench(recording);
  const auto thread_cpu = [] {
    timespec ts{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const double begin = thread_cpu();
    for (int i = 0; i < kBatch; ++i) bench.twist();
    state.SetIterationTime(thread_cpu() - begin);
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  bench.report(state);
  state.SetLabel(label(recording));
}
BENCHMARK(BM_twist_paced)->Arg(0)->Arg(1)->UseManualTime()->Iterations(3000);

}  // namespace

BENCHMARK_MAIN();
