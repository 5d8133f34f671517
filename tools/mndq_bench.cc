// mndq_bench: the speed targets of issue 2 (docs/performance.md). Google Benchmark.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "benchmark/benchmark.h"
#include "common/agent/dyna_learner.h"
#include "common/agent/episode.h"
#include "common/agent/mne.h"
#include "common/env/grid_world.h"
#include "common/env/map.h"
#include "common/run/run_files.h"
#include "common/run/tabular_trainer.h"
#include "common/transport/inproc_transport.h"
#include "common/util/data_files.h"
#include "common/util/files.h"
#include "common/util/worker_pool.h"
#include "common/wire/wire.h"
#include "glog/logging.h"
#include "learner/learner.h"

namespace mndq {
namespace {

// A bundled map, from the data folder beside the binary (common/util/data_files.h).
std::string MapPath(const char* name) {
  absl::StatusOr<std::filesystem::path> path = FindDataFile(std::string("maps/") + name);
  CHECK(path.ok()) << path.status();
  return path->string();
}

GridMap LoadOrDie(const char* name) {
  absl::StatusOr<GridMap> map = LoadMapFile(MapPath(name));
  CHECK(map.ok()) << map.status();
  return *map;
}

// The maps of the cost table (docs/performance.md "How cost grows"): 10², 20², 64², 128², 256².
// `...`: what follows each registration (->Unit(...)), or nothing.
#define MNDQ_COST_MAPS(BM, ...)                                             \
  BENCHMARK_CAPTURE(BM, scene2_10x10, "scene2_10x10.txt") __VA_ARGS__;      \
  BENCHMARK_CAPTURE(BM, scene2_20x20, "scene2_20x20.txt") __VA_ARGS__;      \
  BENCHMARK_CAPTURE(BM, gen_64x64, "gen_64x64_t8_p2.txt") __VA_ARGS__;      \
  BENCHMARK_CAPTURE(BM, gen_128x128, "gen_128x128_t10_p3.txt") __VA_ARGS__; \
  BENCHMARK_CAPTURE(BM, gen_256x256, "gen_256x256_t12_p4.txt") __VA_ARGS__

// Environment step, random actions, patrolmen on.
void BM_EnvStep(benchmark::State& state, const char* map_name) {
  const GridMap map = LoadOrDie(map_name);
  const Params params = ResolveParams(Params{}, map);
  GridWorld env(MakeTerrain(map, params), params, Rng(1, 0, Stream::kEnvironment));
  Rng rng(1, 0, Stream::kPolicy);
  for (auto _ : state) {
    if (env.Done()) env.Reset();
    benchmark::DoNotOptimize(env.Step(static_cast<int>(rng.UniformInt(kNumActions))));
  }
  state.SetItemsProcessed(state.iterations());
}
MNDQ_COST_MAPS(BM_EnvStep);

// One MNDQ real step with n_p = 5: act, env step, update k+1 tables, model insert, plan.
void BM_MndqRealStep(benchmark::State& state, const char* map_name) {
  const GridMap map = LoadOrDie(map_name);
  const Params params = ResolveParams(Params{}, map);
  const Variant variant = *VariantByName("mndq");
  const RiskStates risk(params.sensing_range, params.theta_bins);
  const TableLayout layout = *MakeLayout(variant, map, params, risk);
  DynaLearner learner(variant, params, risk, layout, Rng(1, Rng::kLearnerOwner, Stream::kPlanning));
  GridWorld env(MakeTerrain(map, params), params, Rng(1, 0, Stream::kEnvironment));
  Observer observer(true, risk);
  Policy policy(variant, params, risk);
  Rng rng(1, 0, Stream::kPolicy);
  // Warm up the tables and the model with some training first: 50 episodes, or 2 M steps on
  // the large maps (whose first episodes time out after 4·W·H steps).
  int64_t warm = 0;
  for (int e = 0; e < 50 && warm < 2'000'000; ++e) {
    RunEpisode(env, observer, policy, learner.tables(), params.epsilon, rng,
               [&](const Transition& t, const GridWorld&) {
                 learner.Learn(t);
                 return ++warm < 2'000'000;
               });
  }
  env.Reset();
  Observation obs = observer.Observe(env);
  int layer = policy.ChooseLayer(learner.tables(), obs.cell, obs.mask, rng);
  for (auto _ : state) {
    if (env.Done()) {
      env.SetPatrolValues(learner.tables().patrol.values());
      env.Reset();
      obs = observer.Observe(env);
      layer = policy.ChooseLayer(learner.tables(), obs.cell, obs.mask, rng);
    }
    const int action = policy.Act(learner.tables(), obs, layer, params.epsilon, rng);
    const StepEvents events = env.Step(action);
    const Observation next = observer.Observe(env);
    learner.Learn(MakeTransition(obs, action, layer, events, next, env));
    obs = next;
    if (Policy::LayerCompleted(layout, layer, events) && !events.Done()) {
      layer = policy.ChooseLayer(learner.tables(), obs.cell, obs.mask, rng);
    }
  }
  state.SetItemsProcessed(state.iterations());
}
MNDQ_COST_MAPS(BM_MndqRealStep);

// One hand-over of the learner's worker pool (--learner_threads=2): Run of an empty function,
// back to back, so that the workers find the next one while they spin.
void BM_WorkerPoolHandOver(benchmark::State& state) {
  WorkerPool pool(2);
  for (auto _ : state) pool.Run([](int) {});
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_WorkerPoolHandOver)->UseRealTime();

// What a map costs the learner at rest (MNDQ, zero tables, empty model): the bytes of one full
// snapshot and the time to encode it, the terrain's bytes, and a checkpoint's bytes and the
// time to write it (the model adds about 88 bytes per observed (S, S_e) as training goes on).
void BM_Snapshot(benchmark::State& state, const char* map_name) {
  const std::string path = MapPath(map_name);
  const GridMap map = LoadOrDie(map_name);
  const proto::RunConfig config =
      MakeRunConfig("mndq", 1, 0, 0, path, *ReadFile(path), ResolveParams(Params{}, map));
  auto setup = *RunSetup::FromConfig(config);
  const AgentTables tables(setup->layout());
  std::string payload;
  for (auto _ : state) {
    payload = EncodeSnapshot(tables, {.version = 1});
    benchmark::DoNotOptimize(payload.data());
  }
  state.counters["snapshot_bytes"] = static_cast<double>(payload.size());
  state.counters["terrain_bytes"] = static_cast<double>(setup->terrain()->MemoryBytes());
}
MNDQ_COST_MAPS(BM_Snapshot, ->Unit(benchmark::kMillisecond));

void BM_CheckpointWrite(benchmark::State& state, const char* map_name) {
  const std::string path = MapPath(map_name);
  const GridMap map = LoadOrDie(map_name);
  const proto::RunConfig config =
      MakeRunConfig("mndq", 1, 0, 0, path, *ReadFile(path), ResolveParams(Params{}, map));
  InprocBus bus;
  InprocTransport transport(&bus, "bench");
  LearnerOptions options;
  options.run_id = "bench";
  options.checkpoint_path =
      (std::filesystem::temp_directory_path() / absl::StrCat("mndq_bench_", getpid(), ".ckpt"))
          .string();
  auto learner = *Learner::Create(config, &transport, options);
  for (auto _ : state) {
    const absl::Status written = learner->WriteCheckpoint();
    CHECK(written.ok()) << written;
  }
  std::error_code ec;
  state.counters["checkpoint_bytes"] =
      static_cast<double>(std::filesystem::file_size(options.checkpoint_path, ec));
  std::filesystem::remove(options.checkpoint_path, ec);
}
MNDQ_COST_MAPS(BM_CheckpointWrite, ->Unit(benchmark::kMillisecond));

// The 2×2 zero-sum solve, over a ring of games with and without saddle points.
void BM_Mne2x2Solve(benchmark::State& state) {
  Rng rng(1, 0, Stream::kPolicy);
  std::vector<Payoff2x2> games(1024);
  for (Payoff2x2& g : games) {
    for (auto& row : g.r) {
      for (double& v : row) v = rng.Uniform() * 20 - 10;
    }
  }
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SolveZeroSum2x2(games[i++ & 1023]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Mne2x2Solve);

// mndq_train's work: 300 training episodes on scene2_20x20 (no file output).
void BM_Train300Episodes(benchmark::State& state) {
  const GridMap map = LoadOrDie("scene2_20x20.txt");
  for (auto _ : state) {
    auto trainer = TabularTrainer::Create(map, Params{}, "mndq", 1);
    CHECK(trainer.ok());
    for (int e = 0; e < 300; ++e) (*trainer)->TrainEpisode();
    benchmark::DoNotOptimize((*trainer)->env_steps());
  }
}
BENCHMARK(BM_Train300Episodes)->Unit(benchmark::kMillisecond);

// The learner alone: batches of 256 real transitions from memory (recorded from training
// episodes, encoded as on the wire with the records of the episodes that end in them, as an
// actor sends them), each decoded, checked and applied with n_p planning steps. The recording
// ends with an episode, so the stream stays one actor's honest stream when it wraps around.
// Arguments: n_p, and the learner's threads (--learner_threads); the 256² map records after
// fewer warm-up episodes (each is long).
void BM_LearnerIngest(benchmark::State& state, const char* map_name, int warmup_episodes) {
  const std::string path = MapPath(map_name);
  const std::string text = *ReadFile(path);
  const GridMap map = LoadOrDie(map_name);
  Params params;
  params.planning_steps = static_cast<int>(state.range(0));
  const proto::RunConfig config =
      MakeRunConfig("mndq", 1, 0, 0, path, text, ResolveParams(params, map));
  auto setup = *RunSetup::FromConfig(config);
  // Record transitions from a warm-up training run.
  auto trainer = *TabularTrainer::Create(map, params, "mndq", 1);
  for (int e = 0; e < warmup_episodes; ++e) trainer->TrainEpisode();
  std::vector<Transition> recorded;
  std::vector<std::pair<size_t, EpisodeSummary>> ends;  // index of each last transition
  GridWorld env(setup->terrain(), setup->params(), Rng(2, 0, Stream::kEnvironment));
  Observer observer(true, setup->risk_states());
  Rng rng(2, 0, Stream::kPolicy);
  while (recorded.size() < 256 * 64) {
    const EpisodeSummary summary =
        RunEpisode(env, observer, setup->policy(), trainer->learner().tables(), 0.1, rng,
                   [&](const Transition& t, const GridWorld&) {
                     recorded.push_back(t);
                     return true;
                   });
    ends.emplace_back(recorded.size() - 1, summary);
  }
  std::vector<std::string> payloads;
  size_t next_end = 0;
  for (size_t i = 0; i < recorded.size(); i += 256) {
    const size_t end = std::min(i + 256, recorded.size());
    std::vector<EpisodeSummary> episodes;
    for (; next_end < ends.size() && ends[next_end].first < end; ++next_end) {
      episodes.push_back(ends[next_end].second);
    }
    payloads.push_back(
        EncodeBatch(1, 1, 0, {recorded.begin() + i, recorded.begin() + end}, episodes));
  }
  InprocBus bus;
  InprocTransport transport(&bus, "bench");
  LearnerOptions options;
  options.run_id = "bench";
  options.keep_episode_log = false;
  options.threads = static_cast<int>(state.range(1));
  auto learner = *Learner::Create(config, &transport, options);
  uint64_t seq = 0;
  for (auto _ : state) {
    ++seq;
    learner->Ingest({"bench", 1, seq, payloads[(seq - 1) % payloads.size()]});
  }
  CHECK(learner->dropped().empty()) << "the recorded stream is honest";
  state.SetItemsProcessed(static_cast<int64_t>(learner->transitions_total()));
  state.counters["bytes_per_batch"] = payloads[0].size();
}
BENCHMARK_CAPTURE(BM_LearnerIngest, scene2_20x20, "scene2_20x20.txt", 30)
    ->ArgNames({"n_p", "threads"})
    ->Args({5, 1})
    ->Args({5, 2})
    ->Args({0, 1})
    ->Args({0, 2})
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_LearnerIngest, gen_256x256, "gen_256x256_t12_p4.txt", 2)
    ->ArgNames({"n_p", "threads"})
    ->Args({5, 1})
    ->Args({5, 2})
    ->UseRealTime();

}  // namespace
}  // namespace mndq

BENCHMARK_MAIN();
