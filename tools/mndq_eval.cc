// mndq_eval: evaluates the greedy policy (ε = 0) of a learner checkpoint and writes eval.json
// and trajectory.csv (docs/fault_tolerance.md).
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "common/cli/cli.h"
#include "common/run/plot.h"
#include "common/run/proto_convert.h"
#include "common/run/run_files.h"
#include "common/run/run_folder.h"
#include "common/run/run_setup.h"
#include "common/util/files.h"
#include "common/wire/wire.h"
#include "gflags/gflags.h"
#include "glog/logging.h"
#include "learner/checkpoint.h"

DEFINE_string(checkpoint, "", "a checkpoint.pb written by mndq_learner");
DEFINE_int32(episodes, 100, "greedy evaluation episodes");
DEFINE_string(
    out, "",
    "folder for eval.json and trajectory.csv (default: checkpoint_eval/ beside the checkpoint)");
DEFINE_bool(plot, false, "render trajectory.png (tools/plot.py, matplotlib)");

namespace mndq {
namespace {

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  ParseFlagsOrExit(argc, argv,
                   "evaluates the greedy policy of a learner checkpoint.\n"
                   "  mndq_eval --checkpoint=runs/X/checkpoint.pb [--episodes=100]");
  google::InitGoogleLogging(argv[0]);
  if (FLAGS_checkpoint.empty())
    ExitBadInput(absl::InvalidArgumentError("--checkpoint is required"));
  RequireFlag(FLAGS_episodes >= 1, "episodes", FLAGS_episodes, "must be >= 1");
  absl::StatusOr<proto::Checkpoint> c = ReadCheckpointFile(FLAGS_checkpoint);
  if (!c.ok()) ExitBadInput(c.status());
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::FromConfig(c->config());
  if (!setup.ok())
    ExitBadInput(absl::InvalidArgumentError(
        absl::StrCat(FLAGS_checkpoint, ": its configuration: ", setup.status().message())));
  PrintMapLine((*setup)->map());
  AgentTables tables((*setup)->layout());
  SnapshotInfo info;
  DropReason reason = DropReason::kDecode;
  if (!DecodeSnapshot(c->tables().SerializeAsString(), &tables, &info, &reason,
                      kMaxCheckpointTablesBytes)) {
    ExitBadInput(absl::InvalidArgumentError(
        absl::StrCat(FLAGS_checkpoint, ": its tables do not fit its configuration (",
                     DropReasonName(reason), ")")));
  }
  // Beside the checkpoint, but not over the run's own eval.json and trajectory.csv.
  const std::string out =
      FLAGS_out.empty()
          ? (std::filesystem::path(FLAGS_checkpoint).parent_path() / "checkpoint_eval").string()
          : FLAGS_out;
  const std::string dir = out.empty() ? "." : out;
  ExitOnError(CreateRunFolder(dir));
  std::vector<TrajectoryStep> trajectory;
  const EvalResult eval =
      (*setup)->Evaluate(tables, c->config().seed(), FLAGS_episodes, &trajectory);
  ExitOnError(WriteEvalJson(dir, eval));
  ExitOnError(WriteTrajectoryCsv(dir, trajectory, (*setup)->map()));
  bool risk = false;
  ExitOnError(WriteRiskCsv(dir, tables, (*setup)->risk_states(), &risk));
  bool plotted = true;
  if (FLAGS_plot) {
    // The plot reads the map from config.json beside the trajectory; a failure is reported,
    // and ends it with exit 1 once the evaluation is written.
    if (absl::Status s = WriteConfigJson(dir, c->config()); !s.ok()) {
      std::fprintf(stderr, "mndq_eval: %s\n", std::string(s.message()).c_str());
      plotted = false;
    } else {
      for (const std::string what : {"trajectory", "risk"}) {
        if (what == "risk" && !risk) continue;
        if (absl::Status p = RunPlot(what, dir); !p.ok()) {
          std::fprintf(stderr, "mndq_eval: --plot: %s\n", std::string(p.message()).c_str());
          plotted = false;
        }
      }
    }
  }
  std::string wrote = absl::StrCat(dir, "/eval.json, ", dir, "/trajectory.csv");
  if (risk) absl::StrAppend(&wrote, ", ", dir, "/risk.csv");
  if (FLAGS_plot && plotted) absl::StrAppend(&wrote, " (and their plots, .png and .svg)");
  std::printf(
      "checkpoint of run %s: %s on %s, table version %llu, %llu transitions\n"
      "greedy evaluation, %d episodes: success %.1f%%, collisions %.3f, steps %.1f, reward %.2f\n"
      "wrote %s\n",
      c->run_id().c_str(), c->config().algo().c_str(), c->config().map_path().c_str(),
      static_cast<unsigned long long>(info.version),
      static_cast<unsigned long long>(c->transitions_total()), eval.episodes,
      100 * eval.success_rate, eval.mean_collisions, eval.mean_steps, eval.mean_reward,
      wrote.c_str());
  return plotted ? 0 : kExitFailure;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
