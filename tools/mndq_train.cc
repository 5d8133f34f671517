// mndq_train: trains MNDQ or one of its variants on a map in one process, evaluates the greedy
// policy, and writes the run folder (docs/training.md "Run files").
//   --actors=0 (default): Algorithm 2 run directly, no transport.
//   --actors=N: the learner and N actor threads of the distributed system, over the in-process
//   transport or Cyclone DDS on loopback; --lockstep with one actor reproduces --actors=0.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <deque>
#include <filesystem>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "actor/actor.h"
#include "common/cli/cli.h"
#include "common/cli/run_address_flags.h"
#include "common/cli/run_flags.h"
#include "common/run/plot.h"
#include "common/run/proto_convert.h"
#include "common/run/run_files.h"
#include "common/run/run_folder.h"
#include "common/run/trainer.h"
#include "common/transport/dds_transport.h"
#include "common/transport/inproc_transport.h"
#include "common/util/files.h"
#include "common/util/memory.h"
#include "common/util/signals.h"
#include "common/wire/table_delta.h"
#include "gflags/gflags.h"
#include "glog/logging.h"
#include "learner/checkpoint.h"
#include "learner/learner.h"
#include "learner/learner_flags.h"

DEFINE_int32(episodes, 300, "training episodes (from all actors together)");
DEFINE_string(out, "", "run folder (default runs/<timestamp>)");
DEFINE_int32(actors, 0, "0: direct, no transport; N: a learner and N actor threads");
DEFINE_string(transport, "inproc", "with --actors: inproc or dds (Cyclone DDS on loopback)");
DEFINE_bool(lockstep, false, "with --actors=1: exchange after every step (reproduces --actors=0)");
DEFINE_bool(plot, false,
            "render trajectory.png, curves.png and, with Q_e, risk.png (tools/plot.py, "
            "matplotlib)");

namespace mndq {
namespace {

// runs/<timestamp>, or runs/<timestamp>-2, -3 … when a run of the same second has it.
std::string DefaultRunFolder() {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::string folder = absl::StrCat("runs/", stamp);
  for (int n = 2; std::filesystem::exists(folder); ++n)
    folder = absl::StrCat("runs/", stamp, "-", n);
  return folder;
}

// The progress line: a moving window of the last 20 episodes.
class Progress {
 public:
  explicit Progress(int total) : total_(total), tty_(isatty(fileno(stderr))) {}

  void Add(const EpisodeSummary& s) {
    ++done_;
    items_.push_back(s);
    if (items_.size() > 20) items_.pop_front();
    const auto now = std::chrono::steady_clock::now();
    const bool last = done_ == total_;
    const bool due = tty_ ? now - last_print_ > std::chrono::milliseconds(100)
                          : done_ % std::max(1, total_ / 10) == 0;
    if (!due && !last) return;
    last_print_ = now;
    const EpisodeMeans m = Average(items_);
    std::fprintf(stderr,
                 "%sepisode %4d/%d  last %d: reward %7.2f  steps %6.1f  collisions %5.2f  "
                 "success %3.0f%%%s",
                 tty_ ? "\r" : "", done_, total_, m.episodes, m.reward, m.steps, m.collisions,
                 100 * m.success_rate, (!tty_ || last) ? "\n" : "");
  }

 private:
  int total_;
  bool tty_;
  int done_ = 0;
  std::deque<EpisodeSummary> items_;
  std::chrono::steady_clock::time_point last_print_;
};

struct TrainResult {
  std::vector<EpisodeSummary> episodes;
  uint64_t steps = 0;
  std::string updates;  // "1234 planning updates" (direct runs only)
  EvalResult eval;
  std::vector<TrajectoryStep> trajectory;
  std::string extra;       // one more summary line
  std::string risk_csv;    // empty for an algorithm without a risk table
  std::string values_csv;  // empty for flat layouts and DDPG
};

TrainResult TrainDirect(const proto::RunConfig& config) {
  absl::StatusOr<GridMap> map = ParseMap(config.map_text(), config.map_path());
  ExitOnError(map.status());
  absl::StatusOr<std::unique_ptr<Trainer>> trainer =
      MakeTrainer(*map, FromProto(config.params()), config.algo(), config.seed());
  ExitOnError(trainer.status());
  TrainResult r;
  Progress progress(config.episodes());
  for (int e = 1; e <= config.episodes(); ++e) {
    r.episodes.push_back((*trainer)->TrainEpisode());
    progress.Add(r.episodes.back());
  }
  r.steps = (*trainer)->env_steps();
  r.updates = (*trainer)->UpdatesSummary();
  r.eval = (*trainer)->Evaluate(config.eval_episodes(), &r.trajectory);
  r.risk_csv = RiskCsv((*trainer)->tables(), (*trainer)->setup().risk_states());
  r.values_csv = ValuesCsv((*trainer)->tables(), (*trainer)->setup().map());
  return r;
}

// The learner writes its checkpoint into `out` when the run ends (and every 30 s): what
// mndq_eval, mndq_learner --resume and Python's mndq.load_checkpoint read.
TrainResult TrainDistributed(const proto::RunConfig& config, const std::string& out,
                             const std::atomic<bool>& stop) {
  const std::string run_id = absl::StrCat("train-", getpid(), "-", absl::ToUnixMillis(absl::Now()));
  InprocBus bus;
  std::vector<std::unique_ptr<Transport>> transports;
  const ShutdownWatchdog watchdog;  // after the transports: it goes first
  auto make_transport = [&]() -> Transport* {
    if (FLAGS_transport == "inproc") {
      transports.push_back(std::make_unique<InprocTransport>(&bus, run_id));
    } else {
      auto t = DdsTransport::Create(FLAGS_dds_domain, run_id);
      ExitOnError(t.status());
      transports.push_back(std::move(*t));
    }
    return transports.back().get();
  };
  LearnerOptions lo;
  lo.run_id = run_id;
  lo.max_episodes = config.episodes();
  lo.lockstep = FLAGS_lockstep;
  lo.checkpoint_path = out + "/" + kCheckpointFile;
  ApplyLearnerFlagsOrExit(&lo);
  Progress progress(config.episodes());
  lo.on_episode = [&progress](const EpisodeLogRow& row) { progress.Add(row.summary); };
  absl::StatusOr<std::unique_ptr<Learner>> learner = Learner::Create(config, make_transport(), lo);
  if (absl::IsInvalidArgument(learner.status())) ExitBadInput(learner.status());
  ExitOnError(learner.status());

  std::atomic<bool> actors_stop{false};
  std::vector<std::thread> threads;
  std::vector<absl::Status> actor_status(FLAGS_actors);
  std::vector<uint64_t> actor_published(FLAGS_actors, 0);
  for (int i = 0; i < FLAGS_actors; ++i) {
    Transport* t = make_transport();
    threads.emplace_back([&, i, t] {
      ActorOptions ao;
      ao.run_id = run_id;
      ao.actor_id = i;
      ao.lockstep = FLAGS_lockstep;
      absl::StatusOr<std::unique_ptr<Actor>> actor = Actor::Connect(t, ao, actors_stop);
      if (!actor.ok()) {
        actor_status[i] = actor.status();
        return;
      }
      actor_status[i] = (*actor)->Run(actors_stop);
      actor_published[i] = (*actor)->counters().transitions_published;
    });
  }
  TrainResult r;
  ExitOnError((*learner)->Run(stop));
  actors_stop = true;
  for (std::thread& th : threads) th.join();
  for (const absl::Status& s : actor_status) ExitOnError(s);
  for (const EpisodeLogRow& row : (*learner)->episodes()) {
    r.episodes.push_back(row.summary);
    r.steps += row.summary.steps;
  }
  uint64_t published = 0;
  for (uint64_t p : actor_published) published += p;
  const proto::Stats last = (*learner)->stats_log().back();
  r.extra = absl::StrFormat(
      "%s: %d actor%s, %d transitions published, %d applied, table version %d, "
      "%d dropped, %d lost\n%s\n",
      FLAGS_transport == "inproc" ? "in-process" : "Cyclone DDS", FLAGS_actors,
      FLAGS_actors == 1 ? "" : "s", published, (*learner)->transitions_total(),
      (*learner)->table_version(), last.dropped_total(), last.lost_total(),
      DescribeTraffic(last.tables_sent()));
  if (last.has_eval()) {
    absl::StrAppendFormat(
        &r.extra,
        "background evaluation (%d episodes) of the tables at %.3f s: success %.1f%%, "
        "collisions %.3f%s\n",
        last.eval().episodes(), last.eval().elapsed_s(), 100 * last.eval().success_rate(),
        last.eval().mean_collisions(),
        (*learner)->quality_reached() ? ": --until_quality reached, the run ended there" : "");
  }
  r.eval = (*learner)->setup().Evaluate((*learner)->tables(), config.seed(), config.eval_episodes(),
                                        &r.trajectory);
  r.risk_csv = RiskCsv(&(*learner)->tables(), (*learner)->setup().risk_states());
  r.values_csv = ValuesCsv(&(*learner)->tables(), (*learner)->setup().map());
  return r;
}

// The flags of the run's processes, after the algorithm flags; exits 2 on bad input.
void CheckProcessFlagsOrExit() {
  RequireFlag(FLAGS_actors >= 0, "actors", FLAGS_actors, "must be >= 0");
  ValidateDdsDomainFlagOrExit();
  RequireFlag(FLAGS_transport == "inproc" || FLAGS_transport == "dds", "transport", FLAGS_transport,
              "must be inproc or dds");
  for (const char* flag :
       {"transport", "eval_interval_s", "eval_background_episodes", "until_quality",
        "keyframe_interval_s", "delta_tolerance", "learner_threads", "wire_float32"}) {
    if (FLAGS_actors == 0 && !google::GetCommandLineFlagInfoOrDie(flag).is_default) {
      ExitBadInput(absl::InvalidArgumentError(
          absl::StrCat("--", flag, " needs --actors=N (N >= 1): the learner's flag")));
    }
  }
  if (FLAGS_algo == "ddpg" && FLAGS_actors != 0) {
    ExitBadInput(absl::InvalidArgumentError(absl::StrCat(
        "--algo=ddpg trains in one process only: it needs --actors=0 (got --actors=", FLAGS_actors,
        ")")));
  }
  if (FLAGS_lockstep && FLAGS_actors != 1) {
    ExitBadInput(absl::InvalidArgumentError(
        absl::StrCat("--lockstep needs --actors=1 (got --actors=", FLAGS_actors, ")")));
  }
}

// trajectory.png, curves.png and, with a risk table, risk.png, with layers values.png; a plot
// that fails is reported, and the others are still made. Whether all were.
bool Plot(const std::string& out, const TrainResult& r) {
  bool all = true;
  std::vector<const char*> plots = {"trajectory", "curves"};
  if (!r.risk_csv.empty()) plots.push_back("risk");
  if (!r.values_csv.empty()) plots.push_back("values");
  for (const char* what : plots) {
    if (absl::Status s = RunPlot(what, out); !s.ok()) {
      std::fprintf(stderr, "mndq_train: --plot: %s\n", std::string(s.message()).c_str());
      all = false;
    }
  }
  return all;
}

void PrintSummary(const proto::RunConfig& config, const TrainResult& r, double train_s,
                  const std::string& out) {
  const GameTally& g = r.eval.game;
  const std::string game =
      g.games == 0
          ? ""
          : absl::StrFormat(
                "MNE game in the evaluation: %d decisions in view of the patrolman, %.1f%% "
                "with a mixed equilibrium, %.1f%% with one action in both rows, avoid "
                "chosen in %.1f%%\n",
                g.games, 100.0 * g.mixed / g.games, 100.0 * g.same_action / g.games,
                100.0 * g.avoid / g.games);
  std::string files = " config.json episodes.csv eval.json trajectory.csv";
  if (!r.risk_csv.empty()) files += " risk.csv";
  if (!r.values_csv.empty()) files += " values.csv";
  if (FLAGS_actors > 0) files += " checkpoint.pb";
  if (FLAGS_plot) {
    files += " trajectory.png curves.png";
    if (!r.risk_csv.empty()) files += " risk.png";
    if (!r.values_csv.empty()) files += " values.png";
    files += ", .svg";
  }
  std::printf(
      "trained %s on %s (%s patrolman): %d episodes, %llu steps%s in %.2f s\n%s"
      "greedy evaluation, %d episodes: success %.1f%%, collisions %.3f, steps %.1f, "
      "reward %.2f\n%s"
      "run folder: %s (%s)\n",
      config.algo().c_str(), config.map_path().c_str(),
      config.params().patrolman().empty() ? "scripted" : config.params().patrolman().c_str(),
      static_cast<int>(r.episodes.size()), static_cast<unsigned long long>(r.steps),
      r.updates.empty() ? "" : absl::StrCat(", ", r.updates).c_str(), train_s, r.extra.c_str(),
      r.eval.episodes, 100 * r.eval.success_rate, r.eval.mean_collisions, r.eval.mean_steps,
      r.eval.mean_reward, game.c_str(), out.c_str(), files.substr(1).c_str());
}

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 1;
  SetFlagHelp("dds_domain", "DDS domain id, 0 to 230 (--transport=dds)");
  KeepFreedBuffers();  // deltas and keyframes of megabytes, parsed and freed every broadcast
  ParseFlagsOrExit(argc, argv,
                   "trains MNDQ (or a variant) on a map in one process.\n"
                   "  mndq_train --map=deploy/maps/scene2_20x20.txt [--algo=mndq] [flags]");
  google::InitGoogleLogging(argv[0]);
  proto::RunConfig config = RunConfigFromFlagsOrExit(FLAGS_episodes);
  CheckProcessFlagsOrExit();
  config.set_actors(FLAGS_actors);
  config.set_transport(FLAGS_actors == 0 ? "none" : FLAGS_transport);
  config.set_lockstep(FLAGS_lockstep);
  const std::string out = FLAGS_out.empty() ? DefaultRunFolder() : FLAGS_out;
  CreateFolderOrExit("out", out);
  ExitOnError(WriteConfigJson(out, config));

  const auto start = std::chrono::steady_clock::now();
  const TrainResult r =
      FLAGS_actors == 0 ? TrainDirect(config) : TrainDistributed(config, out, StopFlag());
  const double train_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  absl::StatusOr<GridMap> map = ParseMap(config.map_text(), config.map_path());
  ExitOnError(WriteRunResults(out, *map, r.episodes, r.eval, r.trajectory, r.risk_csv));
  if (!r.values_csv.empty()) ExitOnError(WriteTextFile(out + "/values.csv", r.values_csv));
  const bool plotted = !FLAGS_plot || Plot(out, r);
  PrintSummary(config, r, train_s, out);
  // A plot that failed: the run's files are written, the exit code says it.
  return plotted ? 0 : kExitFailure;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
