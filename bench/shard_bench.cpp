// What a shard pays per twist (docs/scaling.md §Shards), in the pipeline alone (no DDS), beside a
// baseline in the same run: an unsharded pipeline's twist (validate, integrate, publish to a sink
// that keeps the pose). A shard's twist of a body it owns costs that plus the owner check; a twist of
// another shard's body is checked and kept for a take-over (ShardBacklog) instead. 1000 bodies, the
// twists round-robin, the backlog dropped to what a state record would leave (every 16 twists).
#include <benchmark/benchmark.h>

#include <spdlog/sinks/null_sink.h>

#include <string>
#include <vector>

#include "pipeline/pipeline.hpp"
#include "round_robin_twists.hpp"
#include "shard/shard_admission.hpp"

namespace {

using namespace dualpose;
using namespace dualpose::service;

constexpr int kBodies = 1000;

/// mode 0: unsharded; 1: a shard that owns every body; 2: a shard that owns none.
void BM_twist(benchmark::State& state) {
  const int mode = static_cast<int>(state.range(0));
  static const IntegratorConfig config{};
  static const HistoryConfig history{};
  bench::KeepLast sink;
  const auto log = std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>());
  ShardAdmission shard(mode == 1 ? ShardMap("me", {"me"}) : ShardMap("me", {"other"}),
                       ShardBacklog(1'000'000'000'000, 1 << 16), 0, {}, log);
  Pipeline pipeline(config, history, kBodies, {&sink}, log, 1'000'000'000, mode == 0 ? nullptr : &shard);
  const std::vector<std::string> bodies = bench::body_names(kBodies);
  std::vector<std::pair<std::string, std::uint64_t>> recorded;
  for (const std::string& b : bodies) recorded.emplace_back(b, 0);
  std::uint64_t k = 0;
  for (auto _ : state) {
    bench::push_round_robin(pipeline, bodies, k);
    const std::uint64_t seq = k / kBodies + 1;
    ++k;
    if (mode == 2 && k % (16 * kBodies) == 0) {  // a state record of every body came
      state.PauseTiming();
      for (auto& r : recorded) r.second = seq;
      shard.prune(recorded, {}, static_cast<std::int64_t>(k));
      state.ResumeTiming();
    }
  }
  benchmark::DoNotOptimize(sink.last);
  state.SetLabel(mode == 0 ? "unsharded (baseline)" : mode == 1 ? "shard, owned body" : "shard, another's body: kept");
}
BENCHMARK(BM_twist)->Arg(0)->Arg(1)->Arg(2);

}  // namespace

BENCHMARK_MAIN();
