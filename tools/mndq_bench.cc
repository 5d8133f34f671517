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
#include "common/util/memory.h"
#include "common/util/worker_pool.h"
#include "common/wire/table_delta.h"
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

// A broadcast's delta on the 256x256 map, as in a run (docs/performance.md "Table traffic"):
// every layer of 12,000 states all over the map (planning changes a state's every layer), one or
// two values of each row moved by up to 10%, between tables of learned-looking values: about
// 156,000 rows. Encode: the learner's side, the dirty
// states' rows compared and the changed values written; apply: an actor's, decode and apply.
// `f32_values` sends the values as floats (DeltaRows.values_f32) instead of steps from the
// held values (steps_f32, what the learner sends), to compare the two.
struct DeltaBench {
  explicit DeltaBench(const char* map_name) {
    const std::string path = MapPath(map_name);
    const GridMap map = LoadOrDie(map_name);
    setup = *RunSetup::FromConfig(
        MakeRunConfig("mndq", 1, 0, 0, path, *ReadFile(path), ResolveParams(Params{}, map)));
    Rng rng(7, 0, Stream::kPlanning);
    base = std::make_unique<AgentTables>(setup->layout());
    for (double& v : base->main.values()) v = std::ldexp(rng.Uniform() - 0.3, -rng.UniformInt(12));
    changed = std::make_unique<AgentTables>(*base);
    const int per_state = base->main.tables(), actions = base->main.actions();
    const int states = base->layout.NumStates();
    for (int i = 0; i < 12000; ++i) {
      const int state = static_cast<int>(rng.UniformInt(states));
      for (int layer = 0; layer < per_state; ++layer) {
        double* row = changed->main.Row(state, layer);
        for (int k = static_cast<int>(rng.UniformInt(2)); k >= 0; --k) {
          row[rng.UniformInt(actions)] *= 1 + 0.1 * rng.Uniform();
        }
      }
      dirty_states.push_back(state);
    }
  }
  std::unique_ptr<RunSetup> setup;
  std::unique_ptr<AgentTables> base, changed;
  std::vector<int> dirty_states;
};

void BM_TableDeltaEncode(benchmark::State& state, const char* map_name) {
  DeltaBench b(map_name);
  DeltaEncoder encoder(b.setup->layout(), 0, ValuePrecision::kFloat32);
  encoder.Keyframe(*b.base);
  DirtyStates dirty(b.base->layout.NumStates());
  uint64_t version = 1;
  size_t rows = 0, bytes = 0;
  for (auto _ : state) {
    // There and back: every delta holds the same rows.
    for (int s : b.dirty_states) dirty.Mark(s);
    bytes =
        encoder.Encode(++version % 2 ? *b.base : *b.changed, {.version = version}, &rows, &dirty)
            .size();
  }
  state.counters["rows"] = static_cast<double>(rows);
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK_CAPTURE(BM_TableDeltaEncode, gen_256x256, "gen_256x256_t12_p4.txt")
    ->Unit(benchmark::kMillisecond);

void BM_TableDeltaApply(benchmark::State& state, const char* map_name, bool f32_values) {
  DeltaBench b(map_name);
  DeltaEncoder encoder(b.setup->layout(), 0, ValuePrecision::kFloat32);
  encoder.Keyframe(*b.base);
  AgentTables held(b.setup->layout());
  held.main.values() = b.base->main.values();
  for (double& v : held.main.values()) v = static_cast<float>(v);
  // The delta there and the one back, as sent or with floats in place of the steps.
  std::string payload[2];
  for (int i = 0; i < 2; ++i) {
    size_t rows = 0;
    const AgentTables& to = i == 0 ? *b.changed : *b.base;
    proto::TableDelta d;
    CHECK(d.ParseFromString(encoder.Encode(to, {.version = 2 + uint64_t(i)}, &rows)));
    if (f32_values) {
      // The values the delta brings: those of the tables it goes to, as floats.
      proto::DeltaRows* t = d.mutable_tables(0);
      uint32_t next = 0;
      t->clear_steps_f32();
      for (uint32_t entry : t->sparse_rows()) {
        next += entry >> to.main.actions();
        for (int a = 0; a < to.main.actions(); ++a) {
          if ((entry >> a & 1) != 0) {
            t->add_values_f32(static_cast<float>(to.main.values()[next * to.main.actions() + a]));
          }
        }
        ++next;
      }
    }
    payload[i] = d.SerializeAsString();
  }
  size_t i = 0;
  for (auto _ : state) {
    proto::TableDelta d;
    SnapshotInfo info;
    uint64_t base_version = 0;
    DropReason reason = DropReason::kDecode;
    CHECK(DecodeDelta(payload[i++ % 2], held, &d, &info, &base_version, &reason));
    CHECK(ApplyDelta(d, &held));
  }
  state.counters["bytes"] = static_cast<double>(payload[0].size());
}
BENCHMARK_CAPTURE(BM_TableDeltaApply, gen_256x256, "gen_256x256_t12_p4.txt", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TableDeltaApply, gen_256x256 / f32_values, "gen_256x256_t12_p4.txt", true)
    ->Unit(benchmark::kMillisecond);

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

int main(int argc, char** argv) {
  // As the learner, the actors and mndq_train do (common/util/memory.h).
  mndq::KeepFreedBuffers();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
