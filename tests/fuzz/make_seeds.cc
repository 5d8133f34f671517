// Writes the seed corpora of wire_fuzzer and checkpoint_fuzzer from a real run: a learner and
// one in-process actor train the fuzz run (fuzz_run.h) for 20 episodes; the seeds are its
// configuration, a transition batch of a real episode, its table snapshot, its stats, and its
// checkpoints before and after training.
//   build-fuzz/bin/fuzz_make_seeds tests/fuzz/corpus
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "actor/actor.h"
#include "common/agent/episode.h"
#include "common/env/grid_world.h"
#include "common/run/run_setup.h"
#include "common/transport/inproc_transport.h"
#include "common/util/files.h"
#include "common/util/random.h"
#include "common/wire/table_delta.h"
#include "common/wire/wire.h"
#include "learner/checkpoint.h"
#include "learner/learner.h"
#include "tests/fuzz/fuzz_run.h"

namespace mndq {
namespace {

void Write(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::create_directories(path.parent_path());
  CHECK(WriteTextFile(path.string(), bytes).ok()) << path;
  std::printf("%s: %zu bytes\n", path.c_str(), bytes.size());
}

std::string WireSeed(FuzzTopic topic, const std::string& payload) {
  return std::string(1, static_cast<char>(topic)) + payload;
}

// The transitions of one real ε-greedy episode on zero tables, and its summary.
std::string RealBatch(const RunSetup& setup, int max_transitions) {
  GridWorld env(setup.terrain(), setup.params(), Rng(1, 0, Stream::kEnvironment));
  Observer observer(setup.variant().risk, setup.risk_states());
  Rng rng(1, 0, Stream::kPolicy);
  const AgentTables tables(setup.layout());
  std::vector<Transition> transitions;
  const EpisodeSummary summary = RunEpisode(
      env, observer, setup.policy(), tables, 0.1, rng, [&](const Transition& t, const GridWorld&) {
        if (static_cast<int>(transitions.size()) < max_transitions) {
          transitions.push_back(t);
        }
        return true;
      });
  return EncodeBatch(0, 42, 1, transitions, {summary});
}

int Main(int argc, char** argv) {
  CHECK_EQ(argc, 2) << "usage: fuzz_make_seeds CORPUS_DIR";
  const std::filesystem::path out = argv[1];
  const proto::RunConfig config = FuzzRunConfig();
  InprocBus bus;
  InprocTransport transport(&bus, kFuzzRunId);
  LearnerOptions options;
  options.run_id = kFuzzRunId;
  options.max_episodes = 20;
  absl::StatusOr<std::unique_ptr<Learner>> learner = Learner::Create(config, &transport, options);
  CHECK(learner.ok()) << learner.status();
  Write(out / "checkpoint_fuzzer/untrained.ckpt",
        EncodeCheckpointFile((*learner)->MakeCheckpoint()));

  std::atomic<bool> stop{false};
  std::thread actor([&] {
    InprocTransport side(&bus, kFuzzRunId);
    ActorOptions o;
    o.run_id = kFuzzRunId;
    absl::StatusOr<std::unique_ptr<Actor>> a = Actor::Connect(&side, o, stop);
    CHECK(a.ok()) << a.status();
    CHECK((*a)->Run(stop).ok());
  });
  CHECK((*learner)->Run(stop).ok());
  stop = true;
  actor.join();

  const proto::Checkpoint c = (*learner)->MakeCheckpoint();
  Write(out / "checkpoint_fuzzer/trained_20_episodes.ckpt", EncodeCheckpointFile(c));
  Write(out / "wire_fuzzer/config", WireSeed(FuzzTopic::kConfig, config.SerializeAsString()));
  Write(out / "wire_fuzzer/transitions",
        WireSeed(FuzzTopic::kTransitions, RealBatch((*learner)->setup(), 64)));
  Write(out / "wire_fuzzer/tables", WireSeed(FuzzTopic::kTables, c.tables().SerializeAsString()));
  // A delta from zero tables to the trained ones: every row the run changed.
  DeltaEncoder encoder((*learner)->setup().layout());
  encoder.Keyframe(AgentTables((*learner)->setup().layout()));
  size_t rows = 0;
  Write(out / "wire_fuzzer/table_delta",
        WireSeed(FuzzTopic::kTables,
                 encoder.Encode((*learner)->tables(), {.version = 2, .acks = {{}}}, &rows)));
  // The same two as float32 (--wire_float32).
  Write(out / "wire_fuzzer/tables_f32",
        WireSeed(FuzzTopic::kTables,
                 EncodeSnapshot((*learner)->tables(), {.version = 3}, ValuePrecision::kFloat32)));
  DeltaEncoder encoder_f32((*learner)->setup().layout(), 0, ValuePrecision::kFloat32);
  encoder_f32.Keyframe(AgentTables((*learner)->setup().layout()));
  Write(out / "wire_fuzzer/table_delta_f32",
        WireSeed(FuzzTopic::kTables,
                 encoder_f32.Encode((*learner)->tables(), {.version = 2, .acks = {{}}}, &rows)));
  Write(out / "wire_fuzzer/stats",
        WireSeed(FuzzTopic::kStats, (*learner)->stats_log().back().SerializeAsString()));
  return 0;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
