// mndq_train: trains MNDQ or one of its variants on a map in one process (Algorithm 2 run
// directly), evaluates the greedy policy, and writes the run folder (README "Run files").
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <deque>
#include <filesystem>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/cli.h"
#include "common/map.h"
#include "common/params.h"
#include "common/run_files.h"
#include "common/trainer.h"
#include "common/variant.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_string(map, "deploy/maps/scene2_20x20.txt", "map file (format: README, 'Maps')");
DEFINE_string(algo, "mndq", "mndq, exp1, exp2, exp3, qlearning, dynaq or qlearning_mne");
DEFINE_int32(episodes, 300, "training episodes");
DEFINE_uint64(seed, 1, "seed of every random stream of the run");
DEFINE_string(out, "", "run folder (default runs/<timestamp>)");
DEFINE_int32(eval_episodes, 100, "greedy (ε = 0) evaluation episodes after training");
DEFINE_double(alpha, 0.1, "step size α, in (0, 1]");
DEFINE_double(gamma, 0.95, "discount γ, in [0, 1]");
DEFINE_double(epsilon, 0.1, "exploration rate ε, in [0, 1]");
DEFINE_int32(planning_steps, 5, "Dyna planning steps n_p per real step (qlearning*: 0)");
DEFINE_double(observation_radius, 5, "r_o: the patrolman's view and the robot's MNE switch");
DEFINE_int32(sensing_range, -1, "d_max, Manhattan; -1: floor(observation_radius)");
DEFINE_int32(theta_bins, 8, "sectors of the orientation θ in the risk state");
DEFINE_double(p_track, 0.8, "probability the patrolman tracks a robot it sees");
DEFINE_double(bump_reward, -10, "reward of a move into an obstacle or off the map");
DEFINE_double(collision_reward, -10, "reward of being caught by the patrolman");
DEFINE_double(target_reward, 1, "reward of collecting a target");
DEFINE_double(exit_reward, 1, "reward of reaching the exit with every target");
DEFINE_double(step_reward, 0, "reward of every other step");
DEFINE_int32(max_steps, 0, "steps before an episode times out; 0: 4·W·H");
DEFINE_bool(stay_action, true, "allow the action O (stay); false: N S E W only");

namespace mndq {
namespace {

Params ParamsFromFlags() {
  Params p;
  p.alpha = FLAGS_alpha;
  p.gamma = FLAGS_gamma;
  p.epsilon = FLAGS_epsilon;
  p.planning_steps = FLAGS_planning_steps;
  p.observation_radius = FLAGS_observation_radius;
  p.sensing_range = FLAGS_sensing_range;
  p.theta_bins = FLAGS_theta_bins;
  p.p_track = FLAGS_p_track;
  p.bump_reward = FLAGS_bump_reward;
  p.collision_reward = FLAGS_collision_reward;
  p.target_reward = FLAGS_target_reward;
  p.exit_reward = FLAGS_exit_reward;
  p.step_reward = FLAGS_step_reward;
  p.max_steps = FLAGS_max_steps;
  p.stay_action = FLAGS_stay_action;
  return p;
}

std::string DefaultRunFolder() {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return absl::StrCat("runs/", stamp);
}

void Check(const absl::Status& status) {
  if (status.ok()) return;
  std::fprintf(stderr, "mndq_train: %s\n", std::string(status.message()).c_str());
  std::exit(1);
}

// Moving window of the last episodes, for the progress line.
class Window {
 public:
  void Add(const EpisodeSummary& s) {
    items_.push_back(s);
    if (items_.size() > 20) items_.pop_front();
  }
  std::string Describe() const {
    double reward = 0, steps = 0, collisions = 0, success = 0;
    for (const auto& s : items_) {
      reward += s.reward;
      steps += s.steps;
      collisions += s.collisions;
      success += s.success;
    }
    const double n = items_.empty() ? 1 : items_.size();
    return absl::StrFormat("last %d: reward %7.2f  steps %6.1f  collisions %5.2f  success %3.0f%%",
                           items_.size(), reward / n, steps / n, collisions / n,
                           100 * success / n);
  }

 private:
  std::deque<EpisodeSummary> items_;
};

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  ParseFlagsOrExit(argc, argv,
                   "trains MNDQ (or a variant) on a map in one process.\n"
                   "  mndq_train --map=deploy/maps/scene2_20x20.txt [--algo=mndq] [flags]",
                   "mndq_train");
  google::InitGoogleLogging(argv[0]);

  if (FLAGS_episodes < 0) ExitBadInput(absl::InvalidArgumentError(
      absl::StrCat("--episodes=", FLAGS_episodes, ": must be >= 0")));
  if (FLAGS_eval_episodes < 0) ExitBadInput(absl::InvalidArgumentError(
      absl::StrCat("--eval_episodes=", FLAGS_eval_episodes, ": must be >= 0")));
  absl::StatusOr<std::string> map_text = ReadFile(FLAGS_map);
  if (!map_text.ok()) ExitBadInput(absl::InvalidArgumentError(
      absl::StrCat("--map: ", map_text.status().message())));
  absl::StatusOr<GridMap> map = ParseMap(*map_text, FLAGS_map);
  if (!map.ok()) ExitBadInput(map.status());
  absl::StatusOr<std::unique_ptr<Trainer>> made =
      Trainer::Create(*map, ParamsFromFlags(), FLAGS_algo, FLAGS_seed);
  if (!made.ok()) ExitBadInput(made.status());
  Trainer& trainer = **made;

  const std::string out = FLAGS_out.empty() ? DefaultRunFolder() : FLAGS_out;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) ExitBadInput(absl::InvalidArgumentError(
      absl::StrCat("--out=", out, ": cannot create folder: ", ec.message())));

  Check(WriteJson(out + "/config.json",
                  MakeRunConfig(FLAGS_algo, FLAGS_seed, FLAGS_episodes, FLAGS_eval_episodes,
                                FLAGS_map, *map_text, trainer.params())));
  EpisodesCsv episodes_csv;
  Check(episodes_csv.Open(out + "/episodes.csv"));

  const bool tty = isatty(fileno(stderr));
  const auto start = std::chrono::steady_clock::now();
  auto last_print = start;
  Window window;
  for (int e = 1; e <= FLAGS_episodes; ++e) {
    const EpisodeSummary s = trainer.TrainEpisode();
    episodes_csv.Append(e, s);
    window.Add(s);
    const auto now = std::chrono::steady_clock::now();
    const bool last = e == FLAGS_episodes;
    const bool due = tty ? now - last_print > std::chrono::milliseconds(100)
                         : e % std::max(1, FLAGS_episodes / 10) == 0;
    if (due || last) {
      last_print = now;
      std::fprintf(stderr, "%sepisode %4d/%d  %s", tty ? "\r" : "", e, FLAGS_episodes,
                   window.Describe().c_str());
      if (!tty || last) std::fputc('\n', stderr);
    }
  }
  Check(episodes_csv.Close());
  const double train_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::vector<TrajectoryStep> trajectory;
  const EvalResult eval = trainer.Evaluate(FLAGS_eval_episodes, &trajectory);
  Check(WriteJson(out + "/eval.json", ToProto(eval)));
  Check(WriteTextFile(out + "/trajectory.csv", TrajectoryCsv(trajectory, trainer.map())));

  std::printf(
      "trained %s on %s: %d episodes, %llu steps, %llu planning updates in %.2f s\n"
      "greedy evaluation, %d episodes: success %.1f%%, collisions %.3f, steps %.1f, "
      "reward %.2f\n"
      "run folder: %s (config.json episodes.csv eval.json trajectory.csv)\n",
      FLAGS_algo.c_str(), FLAGS_map.c_str(), FLAGS_episodes,
      static_cast<unsigned long long>(trainer.env_steps()),
      static_cast<unsigned long long>(trainer.learner().planning_updates()), train_s,
      eval.episodes, 100 * eval.success_rate, eval.mean_collisions, eval.mean_steps,
      eval.mean_reward, out.c_str());
  return 0;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
