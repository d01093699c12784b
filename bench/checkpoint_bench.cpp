// The cost of a checkpoint (docs/state-and-recovery.md §Restart without loss): encoding 10^4
// bodies' states, and writing the file atomically (temporary file, fsync, rename, fsync of the
// directory), beside a baseline in the same run: the same bytes written with no fsync (what the
// page cache alone costs). The file's size is reported as a counter.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "state/checkpoint.hpp"

namespace {

using dualpose::service::NamedState;

std::vector<NamedState> bodies(int n) {
  static const dualpose::IntegratorConfig config{};
  static const dualpose::HistoryConfig history{};
  static dualpose::HistoryPool pool;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<NamedState> out;
  for (int b = 0; b < n; ++b) {
    dualpose::BodyTimeline t(config, history, pool);
    for (int k = 1; k <= 8; ++k)
      (void)t.push(
          {1'000'000'000 + 1'000'000LL * k, static_cast<std::uint64_t>(k), dualpose::Frame::Body,
           dualpose::DualVector{Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng))}},
          1);
    out.push_back({"body-" + std::to_string(b), t.snapshot()});
  }
  return out;
}

std::string path_in_tmp() {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir ? dir : "/tmp") + "/dualpose-checkpoint-bench.dpck";
}

void BM_EncodeCheckpoint(benchmark::State& state) {
  const auto states = bodies(static_cast<int>(state.range(0)));
  std::size_t size = 0;
  for (auto _ : state) {
    const auto bytes = dualpose::service::encode_checkpoint(states, 0);
    size = bytes.size();
    benchmark::DoNotOptimize(bytes.data());
  }
  state.counters["bytes"] = static_cast<double>(size);
}

void BM_WriteCheckpointAtomically(benchmark::State& state) {
  const auto bytes = dualpose::service::encode_checkpoint(bodies(static_cast<int>(state.range(0))), 0);
  const std::string path = path_in_tmp();
  for (auto _ : state) dualpose::service::write_file_atomically(path, bytes);
  state.counters["bytes"] = static_cast<double>(bytes.size());
  std::filesystem::remove(path);
}

/// Baseline: the same bytes, plain write and close, no fsync, no rename.
void BM_BaselinePlainWrite(benchmark::State& state) {
  const auto bytes = dualpose::service::encode_checkpoint(bodies(static_cast<int>(state.range(0))), 0);
  const std::string path = path_in_tmp();
  for (auto _ : state) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  state.counters["bytes"] = static_cast<double>(bytes.size());
  std::filesystem::remove(path);
}

BENCHMARK(BM_EncodeCheckpoint)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteCheckpointAtomically)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaselinePlainWrite)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
