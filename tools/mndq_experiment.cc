// mndq_experiment: the paper's §6 experiments (docs/experiments.md "Results"), every run
// single-process and seeded, so a suite is reproduced seed for seed whatever --jobs is.
//
//   ablation  mndq exp1 exp2 exp3 on scene2 at 20×20 (Fig. 10)
//   scene1    mndq qlearning_mne dynaq qlearning ddpg on scene1 at 20×20 and 10×10 (Fig. 13)
//   scene2    the same on scene2 (Fig. 15)
//   table2    the greedy evaluation after training of every algorithm (those five and the
//             ablations) on all four maps, and the mean of the last 50 training episodes,
//             each with its spread over the seeds (Table 2)
//   sweeps    the robustness claim: mndq exp1 qlearning_mne on scene2 (the largest size) with
//             p_track 0 … 1 (the scripted patrolman, the only one p_track steers) and r_o 2 … 8
//   generated the same three on 20 generated 20×20 maps (common/env/map_generator.h)
//   all       every one of the above; a (map, algorithm) pair is trained once per seed
//
// Writes to --out: curves.csv, table2.csv, table2.md, robustness.csv, robustness.md, runs.csv
// (the evaluation of every run), experiment.json, and seed1/<map>/<algo>/ (config.json,
// episodes.csv, eval.json, trajectory.csv, risk.csv, values.csv: a run folder tools/plot.py
// reads) for the bundled maps.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/cli/cli.h"
#include "common/cli/run_flags.h"
#include "common/env/map_generator.h"
#include "common/run/plot.h"
#include "common/run/run_files.h"
#include "common/run/run_folder.h"
#include "common/run/trainer.h"
#include "common/util/data_files.h"
#include "common/util/files.h"
#include "common/util/signals.h"
#include "gflags/gflags.h"

DEFINE_string(suite, "all", "ablation, scene1, scene2, table2, sweeps, generated or all");
DEFINE_int32(seeds, 20, "seeds per (map, algorithm): 1 … N");
DEFINE_int32(episodes, 300, "training episodes of every run");
DEFINE_int32(jobs, 0, "runs trained at once; 0: the number of cores");
DEFINE_string(out, "experiment", "output folder");
DEFINE_string(sizes, "20x20,10x10", "map sizes to run (ablation: its largest)");
DEFINE_string(maps_dir, "deploy/maps", "folder with scene1_<size>.txt and scene2_<size>.txt");
DEFINE_bool(plot, false, "render the curves, trajectories and risk contours (tools/plot.py)");

namespace mndq {
namespace {

const std::vector<std::string> kAblation = {"mndq", "exp1", "exp2", "exp3"};
const std::vector<std::string> kCompared = {"mndq", "qlearning_mne", "dynaq", "qlearning", "ddpg"};
// Table 2's columns: the paper's five (in its order), then the ablations.
const std::vector<std::string> kTable = {"mndq", "dynaq", "qlearning", "qlearning_mne",
                                         "ddpg", "exp1",  "exp2",      "exp3"};

const std::vector<std::string> kRobustness = {"mndq", "exp1", "qlearning_mne"};
// The sweeps' values, and the generated maps (20×20, blocks at density 0.2, 3 targets, a
// patrolman; seeds 1 … kGeneratedMaps).
const std::vector<std::string> kPTrack = {"0", "0.25", "0.5", "0.75", "1"};
const std::vector<std::string> kObservationRadius = {"2", "3", "4", "5", "6", "7", "8"};
constexpr int kGeneratedMaps = 20;
// The last training episodes Table 2 averages (the paper's Fig. 10 metric, robustly).
constexpr int kLastEpisodes = 50;
// A seed whose greedy policy collides this often per episode is "bad" (caught at one spot
// every episode, as issue 13's audit found): Table 2 counts them.
constexpr double kBadSeedCollisions = 0.5;

// One curve set: a suite's algorithms on one map. A map key is the map's name ("scene2_20x20",
// "gen_20x20_s3"), with "@flag=value" when the part changes one parameter (the sweeps).
struct SuitePart {
  std::string suite;
  std::string map;
  std::vector<std::string> algos;
};

// "scene2_20x20@p_track=0.5" → "scene2_20x20"; the condition "p_track=0.5" (or "").
std::string MapName(const std::string& key) { return key.substr(0, key.find('@')); }
std::string Condition(const std::string& key) {
  const size_t at = key.find('@');
  return at == std::string::npos ? "" : key.substr(at + 1);
}
bool RobustnessSuite(const std::string& suite) { return suite == "sweeps" || suite == "generated"; }

struct Job {
  std::string map;
  std::string algo;
  uint64_t seed;
};

struct JobResult {
  std::vector<EpisodeSummary> episodes;
  EvalResult eval;
  double seconds = 0;
};

std::vector<SuitePart> Plan(const std::string& suite, const std::vector<std::string>& sizes) {
  std::vector<SuitePart> parts;
  const bool all = suite == "all";
  if (all || suite == "ablation")
    parts.push_back({"ablation", "scene2_" + sizes.front(), kAblation});
  for (const char* scene : {"scene1", "scene2"}) {
    if (all || suite == scene) {
      for (const std::string& size : sizes) {
        parts.push_back({scene, absl::StrCat(scene, "_", size), kCompared});
      }
    }
  }
  if (all || suite == "table2") {  // every algorithm on every map; no curves of its own
    for (const char* scene : {"scene1", "scene2"}) {
      for (const std::string& size : sizes) {
        parts.push_back({"table2", absl::StrCat(scene, "_", size), kTable});
      }
    }
  }
  if (all || suite == "sweeps") {
    const std::string map = "scene2_" + sizes.front();
    for (const std::string& v : kPTrack) {
      parts.push_back({"sweeps", absl::StrCat(map, "@p_track=", v), kRobustness});
    }
    for (const std::string& v : kObservationRadius) {
      parts.push_back({"sweeps", absl::StrCat(map, "@observation_radius=", v), kRobustness});
    }
  }
  if (all || suite == "generated") {
    for (int seed = 1; seed <= kGeneratedMaps; ++seed) {
      parts.push_back({"generated", absl::StrCat("gen_20x20_s", seed), kRobustness});
    }
  }
  return parts;
}

// The spread of per-seed values: min, quartiles (linear interpolation), max.
struct Spread {
  double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;
};
Spread SpreadOf(std::vector<double> xs) {
  std::sort(xs.begin(), xs.end());
  auto at = [&](double q) {
    const double pos = q * (xs.size() - 1);
    const size_t lo = static_cast<size_t>(pos);
    const size_t hi = std::min(lo + 1, xs.size() - 1);
    return xs[lo] + (pos - lo) * (xs[hi] - xs[lo]);
  };
  return {xs.front(), at(0.25), at(0.5), at(0.75), xs.back()};
}

// Mean and population standard deviation (0 for one value).
std::pair<double, double> MeanStd(const std::vector<double>& xs) {
  double mean = 0;
  for (double x : xs) mean += x;
  mean /= xs.size();
  double var = 0;
  for (double x : xs) var += (x - mean) * (x - mean);
  return {mean, std::sqrt(var / xs.size())};
}

// The progress bar over all runs of the suite, on stderr.
class ProgressBar {
 public:
  // `total_cost`: the sum of the runs' estimated costs, for the time left.
  ProgressBar(int total, double total_cost)
      : total_(total),
        total_cost_(total_cost),
        tty_(isatty(fileno(stderr))),
        start_(std::chrono::steady_clock::now()) {}

  void Done(const Job& job, double cost) {
    std::lock_guard<std::mutex> lock(mu_);
    ++done_;
    done_cost_ += cost;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (!tty_ && done_ % std::max(1, total_ / 20) != 0 && done_ != total_) return;
    constexpr int kWidth = 30;
    const int filled = kWidth * done_ / total_;
    const double left = elapsed / done_cost_ * (total_cost_ - done_cost_);
    std::fprintf(stderr, "%s[%s%s] %d/%d runs  %.0f s elapsed, ~%.0f s left  (%s %s seed %llu)%s",
                 tty_ ? "\r" : "", std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, ' ').c_str(), done_, total_, elapsed, left,
                 job.algo.c_str(), job.map.c_str(), static_cast<unsigned long long>(job.seed),
                 tty_ && done_ != total_ ? "\033[K" : "\n");
  }

 private:
  std::mutex mu_;
  int total_;
  double total_cost_;
  bool tty_;
  int done_ = 0;
  double done_cost_ = 0;
  std::chrono::steady_clock::time_point start_;
};

struct LoadedMap {
  std::string path;
  std::string text;
  GridMap map;
  Params params;  // the experiment's, with the key's condition applied
};
using Maps = std::map<std::string, LoadedMap>;  // by name: "scene2_20x20"
using MapAlgo = std::pair<std::string, std::string>;
// (map, algorithm) → the results of its seeds, in seed order.
using ResultsBySeed = std::map<MapAlgo, std::vector<const JobResult*>>;

// A seed-1 run's folder, readable by tools/plot.py.
void WriteRunFolder(const std::string& dir, const LoadedMap& m, const Job& job,
                    const Trainer& trainer, const JobResult& r,
                    const std::vector<TrajectoryStep>& trajectory) {
  ExitOnError(CreateRunFolder(dir));
  ExitOnError(
      WriteConfigJson(dir, MakeRunConfig(job.algo, job.seed, FLAGS_episodes, FLAGS_eval_episodes,
                                         m.path, m.text, trainer.setup().params())));
  ExitOnError(WriteRunResults(dir, m.map, r.episodes, r.eval, trajectory,
                              RiskCsv(trainer.tables(), trainer.setup().risk_states())));
  if (const std::string values = ValuesCsv(trainer.tables(), m.map); !values.empty()) {
    ExitOnError(WriteTextFile(dir + "/values.csv", values));
  }
}

std::string PaperName(const std::string& algo) {
  static const std::map<std::string, std::string> names = {
      {"mndq", "MNDQ"},
      {"dynaq", "Dyna-Q"},
      {"qlearning", "Q-learning"},
      {"qlearning_mne", "Q-learning with MNE policy"},
      {"ddpg", "DDPG"}};
  auto it = names.find(algo);
  return it == names.end() ? algo : it->second;
}

std::string SceneName(const std::string& map) {  // "scene2_20x20" → "Scene 2 (20×20)"
  const std::vector<std::string> parts = absl::StrSplit(map, '_');
  const std::vector<std::string> wh = absl::StrSplit(parts.back(), 'x');
  return absl::StrCat("Scene ", parts.front().substr(5), " (", wh.front(), "×", wh.back(), ")");
}

struct Settings {
  std::vector<std::string> sizes;  // "20x20", "10x10"
  Params params;
};

// Parses and checks the flags; exits 2 on bad input.
Settings SettingsFromFlagsOrExit(int argc, char** argv) {
  ParseFlagsOrExit(argc, argv,
                   "the paper's experiments: learning curves, Table 2, trajectories.\n"
                   "  mndq_experiment --suite=all --seeds=10 --episodes=300 --plot\n"
                   "Every algorithm flag of mndq_train applies to all runs, but --map, --algo and "
                   "--seed (listed below with them) are refused: the suite picks them.");
  RequireFlag(FLAGS_suite == "ablation" || FLAGS_suite == "scene1" || FLAGS_suite == "scene2" ||
                  FLAGS_suite == "table2" || FLAGS_suite == "sweeps" ||
                  FLAGS_suite == "generated" || FLAGS_suite == "all",
              "suite", FLAGS_suite,
              "must be ablation, scene1, scene2, table2, sweeps, generated or all");
  RequireFlag(FLAGS_seeds >= 1 && FLAGS_seeds <= 1000, "seeds", FLAGS_seeds,
              "must be in [1, 1000]");
  RequireFlag(FLAGS_episodes >= 1, "episodes", FLAGS_episodes, "must be >= 1");
  RequireFlag(FLAGS_eval_episodes >= 1, "eval_episodes", FLAGS_eval_episodes, "must be >= 1");
  RequireFlag(FLAGS_jobs >= 0, "jobs", FLAGS_jobs, "must be >= 0 (0: the number of cores)");
  for (const char* flag : {"map", "algo", "seed"}) {
    if (!google::GetCommandLineFlagInfoOrDie(flag).is_default) {
      ExitBadInput(absl::InvalidArgumentError(
          absl::StrCat("--", flag,
                       ": mndq_experiment picks maps, algorithms and seeds by --suite and "
                       "--seeds; for one run use mndq_train")));
    }
  }
  Settings settings;
  settings.sizes = absl::StrSplit(FLAGS_sizes, ',', absl::SkipEmpty());
  for (const std::string& size : settings.sizes) {
    RequireFlag(size == "20x20" || size == "10x10", "sizes", FLAGS_sizes,
                "must list 20x20 and/or 10x10");
  }
  RequireFlag(!settings.sizes.empty(), "sizes", FLAGS_sizes, "must list 20x20 and/or 10x10");
  settings.params = ParamsFromFlags();
  if (absl::Status s = ValidateParams(settings.params); !s.ok()) ExitBadInput(s);
  return settings;
}

// Every map the plan names, read from --maps_dir; exits 2 on one that cannot be read.
// --maps_dir; its default, deploy/maps, when it is not there (an installed binary run from
// another folder), is the bundled maps beside the binary (common/util/data_files.h). A folder
// the user names is never replaced.
std::string MapsDir() {
  std::error_code ec;
  gflags::CommandLineFlagInfo info;
  if (gflags::GetCommandLineFlagInfo("maps_dir", &info) && info.is_default &&
      !std::filesystem::exists(FLAGS_maps_dir, ec)) {
    if (absl::StatusOr<std::filesystem::path> bundled = FindDataFile("maps"); bundled.ok()) {
      return bundled->string();
    }
  }
  return FLAGS_maps_dir;
}

// The generated map "gen_20x20_s<seed>" (the generator's defaults but the seed).
LoadedMap GeneratedMap(const std::string& name) {
  MapSpec spec;
  spec.seed = std::stoull(name.substr(name.rfind("_s") + 2));
  absl::StatusOr<GridMap> map = GenerateMap(spec);
  ExitOnError(map.status());
  LoadedMap m;
  m.path = GeneratedMapFileName(spec);
  m.text = MapText(*map, DescribeSpec(spec));
  m.map = *map;
  return m;
}

// The parameters of a map key: `base` with its condition ("p_track=0.5") applied. The sweeps
// of p_track run the scripted patrolman, the only one p_track steers.
Params ConditionParams(const std::string& condition, Params p) {
  if (condition.empty()) return p;
  const std::vector<std::string> kv = absl::StrSplit(condition, '=');
  const double v = std::stod(kv[1]);
  if (kv[0] == "p_track") {
    p.p_track = v;
    p.patrolman = PatrolMode::kScripted;
  } else if (kv[0] == "observation_radius") {
    p.observation_radius = v;
  }
  return p;
}

Maps LoadMapsOrExit(const std::vector<SuitePart>& parts, const Params& params) {
  const std::string dir = MapsDir();
  Maps maps;
  for (const SuitePart& part : parts) {
    if (maps.count(part.map)) continue;
    const std::string name = MapName(part.map);
    LoadedMap m;
    if (name.starts_with("gen_")) {
      m = GeneratedMap(name);
    } else {
      m.path = absl::StrCat(dir, "/", name, ".txt");
      absl::StatusOr<std::string> text = ReadFile(m.path);
      if (!text.ok()) {
        ExitBadInput(
            absl::InvalidArgumentError(absl::StrCat("--maps_dir: ", text.status().message())));
      }
      absl::StatusOr<GridMap> map = ParseMap(*text, m.path);
      if (!map.ok()) ExitBadInput(map.status());
      m.text = *text;
      m.map = *map;
    }
    PrintMapLine(m.map);
    m.params = ConditionParams(Condition(part.map), params);
    maps[part.map] = std::move(m);
  }
  return maps;
}

// Every (map, algorithm) pair of the plan, once.
std::set<MapAlgo> TrainedPairs(const std::vector<SuitePart>& parts) {
  std::set<MapAlgo> pairs;
  for (const SuitePart& part : parts) {
    for (const std::string& algo : part.algos) pairs.insert({part.map, algo});
  }
  return pairs;
}

// Seconds, roughly, as measured here: DDPG runs take about 100 times a tabular one.
double JobCost(const Job& job, const Maps& maps) {
  const GridMap& map = maps.at(job.map).map;
  return (job.algo == "ddpg" ? 100.0 : 1.0) * map.width * map.height;
}

// Every (map, algorithm, seed) once; DDPG and the big maps first, for an even load.
std::vector<Job> PlanJobs(const std::set<MapAlgo>& pairs, const Maps& maps) {
  std::vector<Job> jobs;
  for (const auto& [map, algo] : pairs) {
    for (int seed = 1; seed <= FLAGS_seeds; ++seed) jobs.push_back({map, algo, uint64_t(seed)});
  }
  std::stable_sort(jobs.begin(), jobs.end(),
                   [&](const Job& a, const Job& b) { return JobCost(a, maps) > JobCost(b, maps); });
  return jobs;
}

// Creates --out; exits 2 when it cannot, or when it holds files already.
void CreateOutFolderOrExit() {
  std::error_code ec;
  // A folder that holds files already (an earlier experiment's, most likely) is refused: its
  // seed1/ folders and plots would mix with this run's, and nothing here deletes results.
  if (std::filesystem::is_directory(FLAGS_out, ec) && !std::filesystem::is_empty(FLAGS_out, ec)) {
    ExitBadInput(absl::InvalidArgumentError(
        absl::StrCat("--out=", FLAGS_out,
                     ": the folder holds files already (an earlier experiment?); give "
                     "a new or empty folder, or remove it")));
  }
  CreateFolderOrExit("out", FLAGS_out);
}

// Trains and evaluates one run, and writes its folder when it is seed 1. False when stopped
// by a signal before it ended.
bool RunJob(const Job& job, const LoadedMap& m, JobResult* r) {
  const std::atomic<bool>& stop = StopFlag();
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<std::unique_ptr<Trainer>> trainer =
      MakeTrainer(m.map, m.params, job.algo, job.seed);
  ExitOnError(trainer.status());
  for (int e = 0; e < FLAGS_episodes && !stop; ++e)
    r->episodes.push_back((*trainer)->TrainEpisode());
  if (stop) return false;
  std::vector<TrajectoryStep> trajectory;
  r->eval = (*trainer)->Evaluate(FLAGS_eval_episodes, job.seed == 1 ? &trajectory : nullptr);
  r->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (job.seed == 1 && Condition(job.map).empty() && !job.map.starts_with("gen_")) {
    WriteRunFolder(absl::StrCat(FLAGS_out, "/seed1/", job.map, "/", job.algo), m, job, **trainer,
                   *r, trajectory);
  }
  return true;
}

// Every job on `threads` threads, each taking the next job not taken; stops early on a signal.
std::vector<JobResult> RunJobs(const std::vector<Job>& jobs, const Maps& maps, int threads) {
  std::vector<JobResult> results(jobs.size());
  std::atomic<size_t> next{0};
  const std::atomic<bool>& stop = StopFlag();
  double total_cost = 0;
  for (const Job& j : jobs) total_cost += JobCost(j, maps);
  ProgressBar bar(static_cast<int>(jobs.size()), total_cost);
  auto worker = [&] {
    for (size_t i; !stop && (i = next++) < jobs.size();) {
      if (!RunJob(jobs[i], maps.at(jobs[i].map), &results[i])) return;
      bar.Done(jobs[i], JobCost(jobs[i], maps));
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  return results;
}

ResultsBySeed GroupBySeed(const std::vector<Job>& jobs, const std::vector<JobResult>& results) {
  ResultsBySeed by_pair;
  for (size_t i = 0; i < jobs.size(); ++i) {
    std::vector<const JobResult*>& rs = by_pair[{jobs[i].map, jobs[i].algo}];
    rs.resize(FLAGS_seeds);
    rs[jobs[i].seed - 1] = &results[i];
  }
  return by_pair;
}

// curves.csv: per suite part, algorithm and episode, the mean and spread over the seeds.
std::string CurvesCsv(const std::vector<SuitePart>& parts, const ResultsBySeed& by_pair) {
  std::string curves =
      "suite,map,algo,episode,reward_mean,reward_std,steps_mean,steps_std,collisions_mean\n";
  for (const SuitePart& part : parts) {
    if (part.suite == "table2" || RobustnessSuite(part.suite)) continue;
    for (const std::string& algo : part.algos) {
      const std::vector<const JobResult*>& rs = by_pair.at({part.map, algo});
      for (int e = 0; e < FLAGS_episodes; ++e) {
        std::vector<double> reward, steps, collisions;
        for (const JobResult* r : rs) {
          reward.push_back(r->episodes[e].reward);
          steps.push_back(r->episodes[e].steps);
          collisions.push_back(r->episodes[e].collisions);
        }
        const auto [rm, rsd] = MeanStd(reward);
        const auto [sm, ssd] = MeanStd(steps);
        absl::StrAppendFormat(&curves, "%s,%s,%s,%d,%.6g,%.6g,%.6g,%.6g,%.6g\n", part.suite,
                              part.map, algo, e + 1, rm, rsd, sm, ssd, MeanStd(collisions).first);
      }
    }
  }
  return curves;
}

// runs.csv: the evaluation of every run.
std::string RunsCsv(const std::vector<Job>& jobs, const std::vector<JobResult>& results) {
  std::string runs = "map,algo,seed,success_rate,collisions,steps,reward,train_seconds\n";
  for (size_t i = 0; i < jobs.size(); ++i) {
    const EvalResult& e = results[i].eval;
    absl::StrAppendFormat(&runs, "%s,%s,%d,%.4f,%.4f,%.2f,%.4f,%.3f\n", jobs[i].map, jobs[i].algo,
                          jobs[i].seed, e.success_rate, e.mean_collisions, e.mean_steps,
                          e.mean_reward, results[i].seconds);
  }
  return runs;
}

// Table 2's rows: the plan's maps in the paper's order, scene 1 before scene 2, the larger
// map first.
std::vector<std::string> TableMaps(const std::vector<SuitePart>& parts, const Maps& maps) {
  std::vector<std::string> table_maps;
  for (const SuitePart& part : parts) {
    if (RobustnessSuite(part.suite)) continue;
    if (std::find(table_maps.begin(), table_maps.end(), part.map) == table_maps.end()) {
      table_maps.push_back(part.map);
    }
  }
  auto order = [&](const std::string& m) {
    return std::make_pair(m.substr(0, m.find('_')), -maps.at(m).map.width);
  };
  std::sort(table_maps.begin(), table_maps.end(),
            [&](const std::string& a, const std::string& b) { return order(a) < order(b); });
  return table_maps;
}

// Table 2's columns: the trained algorithms, in kTable's order.
std::vector<std::string> TableAlgos(const std::set<MapAlgo>& pairs) {
  std::vector<std::string> table_algos;
  for (const std::string& algo : kTable) {
    for (const auto& pair : pairs) {
      if (pair.second == algo) {
        table_algos.push_back(algo);
        break;
      }
    }
  }
  return table_algos;
}

// What Table 2 and the robustness tables say of one (map, algorithm) pair over its seeds.
struct PairStats {
  int seeds = 0;
  double collisions = 0, collisions_std = 0, success = 0, reward = 0, steps = 0;
  Spread collisions_spread;
  int bad_seeds = 0;
  double train_reward = 0, train_reward_std = 0, train_collisions = 0;
  Spread train_reward_spread;
  GameTally game;  // over every seed's evaluation
};

PairStats Summarize(const std::vector<const JobResult*>& rs) {
  PairStats p;
  std::vector<double> collisions, success, reward, steps, train_reward, train_collisions;
  for (const JobResult* r : rs) {
    collisions.push_back(r->eval.mean_collisions);
    success.push_back(r->eval.success_rate);
    reward.push_back(r->eval.mean_reward);
    steps.push_back(r->eval.mean_steps);
    p.bad_seeds += r->eval.mean_collisions >= kBadSeedCollisions;
    const size_t n = r->episodes.size(), last = std::min<size_t>(n, kLastEpisodes);
    const EpisodeMeans m =
        Average(std::vector<EpisodeSummary>(r->episodes.end() - last, r->episodes.end()));
    train_reward.push_back(m.reward);
    train_collisions.push_back(m.collisions);
    p.game += r->eval.game;
  }
  p.seeds = static_cast<int>(rs.size());
  std::tie(p.collisions, p.collisions_std) = MeanStd(collisions);
  p.success = MeanStd(success).first;
  p.reward = MeanStd(reward).first;
  p.steps = MeanStd(steps).first;
  p.collisions_spread = SpreadOf(collisions);
  std::tie(p.train_reward, p.train_reward_std) = MeanStd(train_reward);
  p.train_collisions = MeanStd(train_collisions).first;
  p.train_reward_spread = SpreadOf(train_reward);
  return p;
}

double Share(int64_t part, int64_t whole) { return whole > 0 ? double(part) / whole : 0; }

std::string SpreadText(const Spread& s, const char* format) {
  return absl::StrCat(absl::StrFormat(format, s.min), " / ", absl::StrFormat(format, s.q1), " / ",
                      absl::StrFormat(format, s.median), " / ", absl::StrFormat(format, s.q3),
                      " / ", absl::StrFormat(format, s.max));
}

// The CSV columns of a PairStats (after the key columns), and its row.
constexpr char kStatsColumns[] =
    "seeds,collisions_mean,collisions_std,success_rate,reward_mean,steps_mean,collisions_min,"
    "collisions_q1,collisions_median,collisions_q3,collisions_max,bad_seeds,train_reward_last50,"
    "train_reward_last50_std,train_collisions_last50,train_reward_min,train_reward_q1,"
    "train_reward_median,train_reward_q3,train_reward_max,games,games_mixed_share,"
    "games_avoid_share,games_same_action_share";
std::string StatsCsv(const PairStats& p) {
  const Spread& c = p.collisions_spread;
  const Spread& t = p.train_reward_spread;
  return absl::StrFormat(
      "%d,%.4f,%.4f,%.4f,%.4f,%.2f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,"
      "%.4f,%.4f,%d,%.4f,%.4f,%.4f",
      p.seeds, p.collisions, p.collisions_std, p.success, p.reward, p.steps, c.min, c.q1, c.median,
      c.q3, c.max, p.bad_seeds, p.train_reward, p.train_reward_std, p.train_collisions, t.min, t.q1,
      t.median, t.q3, t.max, p.game.games, Share(p.game.mixed, p.game.games),
      Share(p.game.avoid, p.game.games), Share(p.game.same_action, p.game.games));
}

struct Table2 {
  std::string csv;  // table2.csv
  std::string md;   // table2.md
};

// A markdown table: one row per map of `table_maps`, one column per algorithm, `cell` the text
// of a pair's stats ("–" for a pair not trained).
std::string MarkdownTable(const std::vector<std::string>& table_maps,
                          const std::vector<std::string>& table_algos,
                          const std::map<MapAlgo, PairStats>& stats,
                          const std::function<std::string(const PairStats&)>& cell) {
  std::string md = "| Scene |";
  for (const std::string& algo : table_algos) absl::StrAppend(&md, " ", PaperName(algo), " |");
  absl::StrAppend(&md, "\n|---|");
  for (size_t i = 0; i < table_algos.size(); ++i) absl::StrAppend(&md, "---|");
  absl::StrAppend(&md, "\n");
  for (const std::string& map : table_maps) {
    absl::StrAppend(&md, "| ", SceneName(map), " |");
    for (const std::string& algo : table_algos) {
      auto it = stats.find({map, algo});
      absl::StrAppend(&md, " ", it == stats.end() ? "–" : cell(it->second), " |");
    }
    absl::StrAppend(&md, "\n");
  }
  return md;
}

// Table 2: every (map, algorithm) pair that was trained; a pair not trained is "–". As the
// greedy evaluation and as the mean of the last 50 training episodes, each with its spread
// over the seeds, and the MNE policy's decisions.
Table2 MakeTable2(const std::vector<SuitePart>& parts, const std::set<MapAlgo>& pairs,
                  const Maps& maps, const ResultsBySeed& by_pair) {
  const std::vector<std::string> table_algos = TableAlgos(pairs);
  const std::vector<std::string> table_maps = TableMaps(parts, maps);
  std::map<MapAlgo, PairStats> stats;
  Table2 t;
  t.csv = absl::StrCat("map,algo,", kStatsColumns, "\n");
  for (const std::string& map : table_maps) {
    for (const std::string& algo : table_algos) {
      auto it = by_pair.find({map, algo});
      if (it == by_pair.end()) continue;
      const PairStats& p = stats[{map, algo}] = Summarize(it->second);
      absl::StrAppend(&t.csv, map, ",", algo, ",", StatsCsv(p), "\n");
    }
  }
  const std::string seeds = absl::StrCat(FLAGS_seeds, " seed", FLAGS_seeds == 1 ? "" : "s");
  t.md = absl::StrCat(
      "Mean collisions per greedy episode after training (success rate), mean over ", seeds, ", ",
      FLAGS_eval_episodes, " evaluation episodes each, ", FLAGS_episodes, " training episodes.\n\n",
      MarkdownTable(table_maps, table_algos, stats,
                    [](const PairStats& p) {
                      return absl::StrFormat("%.2f (%.0f%%)", p.collisions, 100 * p.success);
                    }),
      "\nMean reward of the last ", kLastEpisodes,
      " training episodes (mean collisions per episode), mean over ", seeds,
      " (Fig. 10's "
      "metric).\n\n",
      MarkdownTable(table_maps, table_algos, stats,
                    [](const PairStats& p) {
                      return absl::StrFormat("%.2f (%.2f)", p.train_reward, p.train_collisions);
                    }),
      "\nSpread over the seeds of the greedy collisions per episode: min / q1 / median / q3 / "
      "max, and the bad seeds (greedy collisions >= ",
      kBadSeedCollisions, " per episode).\n\n",
      MarkdownTable(table_maps, table_algos, stats,
                    [](const PairStats& p) {
                      return absl::StrCat(SpreadText(p.collisions_spread, "%.2f"), ", bad ",
                                          p.bad_seeds);
                    }),
      "\nSpread over the seeds of the last-", kLastEpisodes,
      " training reward: min / q1 / median / q3 / max.\n\n",
      MarkdownTable(table_maps, table_algos, stats,
                    [](const PairStats& p) { return SpreadText(p.train_reward_spread, "%.1f"); }));
  // The MNE policy's decisions in the greedy evaluation (the algorithms that play the game).
  std::vector<std::string> game_algos;
  for (const std::string& algo : table_algos) {
    if (algo == "mndq" || algo == "qlearning_mne") game_algos.push_back(algo);
  }
  if (!game_algos.empty()) {
    absl::StrAppend(
        &t.md,
        "\nThe MNE game in the greedy evaluation: games per episode; share with a mixed "
        "equilibrium; share whose avoid and explore actions were one action; share in which the "
        "avoid row was chosen.\n\n",
        MarkdownTable(table_maps, game_algos, stats, [&](const PairStats& p) {
          const int64_t episodes = int64_t{p.seeds} * FLAGS_eval_episodes;
          return absl::StrFormat("%.1f; mixed %.1f%%; same %.0f%%; avoid %.0f%%",
                                 Share(p.game.games, episodes),
                                 100 * Share(p.game.mixed, p.game.games),
                                 100 * Share(p.game.same_action, p.game.games),
                                 100 * Share(p.game.avoid, p.game.games));
        }));
  }
  return t;
}

// robustness.csv and robustness.md: the sweeps (one row per value) and the generated maps
// (one row per map, and their mean).
Table2 MakeRobustness(const std::vector<SuitePart>& parts, const ResultsBySeed& by_pair) {
  Table2 t;
  t.csv = absl::StrCat("suite,map,condition,algo,", kStatsColumns, "\n");
  std::map<std::string, std::vector<const SuitePart*>> by_suite;
  for (const SuitePart& part : parts) {
    if (RobustnessSuite(part.suite)) by_suite[part.suite].push_back(&part);
  }
  for (const auto& [suite, suite_parts] : by_suite) {
    absl::StrAppend(
        &t.md, suite == "sweeps" ? "Sweeps on " : "Generated maps (",
        suite == "sweeps"
            ? MapName(suite_parts.front()->map)
            : absl::StrCat(suite_parts.size(), " of them, 20×20, blocks, density 0.2, 3 targets)"),
        ": greedy collisions per episode (success rate) | last-", kLastEpisodes,
        " training reward; mean over ", FLAGS_seeds, " seeds.\n\n| ",
        suite == "sweeps" ? "Condition" : "Map", " |");
    const std::vector<std::string>& algos = suite_parts.front()->algos;
    for (const std::string& algo : algos) absl::StrAppend(&t.md, " ", PaperName(algo), " |");
    absl::StrAppend(&t.md, "\n|---|");
    for (size_t i = 0; i < algos.size(); ++i) absl::StrAppend(&t.md, "---|");
    absl::StrAppend(&t.md, "\n");
    std::map<std::string, std::vector<double>> mean_collisions, mean_reward;
    for (const SuitePart* part : suite_parts) {
      const std::string label = suite == "sweeps" ? Condition(part->map) : part->map;
      absl::StrAppend(&t.md, "| ", label, " |");
      for (const std::string& algo : algos) {
        const PairStats p = Summarize(by_pair.at({part->map, algo}));
        absl::StrAppend(&t.csv, suite, ",", MapName(part->map), ",", Condition(part->map), ",",
                        algo, ",", StatsCsv(p), "\n");
        absl::StrAppendFormat(&t.md, " %.2f (%.0f%%) &#124; %.1f |", p.collisions, 100 * p.success,
                              p.train_reward);
        mean_collisions[algo].push_back(p.collisions);
        mean_reward[algo].push_back(p.train_reward);
      }
      absl::StrAppend(&t.md, "\n");
    }
    if (suite == "generated") {
      absl::StrAppend(&t.md, "| mean |");
      for (const std::string& algo : algos) {
        absl::StrAppendFormat(&t.md, " %.2f &#124; %.1f |", MeanStd(mean_collisions[algo]).first,
                              MeanStd(mean_reward[algo]).first);
      }
      absl::StrAppend(&t.md, "\n");
    }
    absl::StrAppend(&t.md, "\n");
  }
  return t;
}

// experiment.json: the settings and the time, one line. Written by hand, not with protobuf's
// printer (whose output would need a message of its own and differ in layout); no value
// needs escaping: --suite and --sizes hold only the words checked above.
std::string ExperimentJson(int threads, size_t runs, double seconds) {
  return absl::StrFormat(
      "{\"suite\": \"%s\", \"seeds\": %d, \"episodes\": %d, \"eval_episodes\": %d, "
      "\"sizes\": \"%s\", \"jobs\": %d, \"runs\": %zu, \"cores\": %u, "
      "\"seconds\": %.1f}\n",
      FLAGS_suite, FLAGS_seeds, FLAGS_episodes, FLAGS_eval_episodes, FLAGS_sizes, threads, runs,
      std::thread::hardware_concurrency(), seconds);
}

int Main(int argc, char** argv) {
  const Settings settings = SettingsFromFlagsOrExit(argc, argv);
  const std::vector<SuitePart> parts = Plan(FLAGS_suite, settings.sizes);
  const Maps maps = LoadMapsOrExit(parts, settings.params);
  const std::set<MapAlgo> pairs = TrainedPairs(parts);
  const std::vector<Job> jobs = PlanJobs(pairs, maps);
  CreateOutFolderOrExit();
  const int threads =
      std::max(1, std::min<int>(FLAGS_jobs > 0 ? FLAGS_jobs : std::thread::hardware_concurrency(),
                                static_cast<int>(jobs.size())));
  std::fprintf(stderr,
               "mndq_experiment: suite %s, %zu runs (%d seed%s × %zu map/algorithm pairs), "
               "%d episodes each, %d job%s\n",
               FLAGS_suite.c_str(), jobs.size(), FLAGS_seeds, FLAGS_seeds == 1 ? "" : "s",
               pairs.size(), FLAGS_episodes, threads, threads == 1 ? "" : "s");

  const auto start = std::chrono::steady_clock::now();
  const std::vector<JobResult> results = RunJobs(jobs, maps, threads);
  if (StopFlag().load()) {
    std::fprintf(stderr, "mndq_experiment: stopped by a signal; nothing written but seed1/\n");
    return 1;
  }
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const ResultsBySeed by_pair = GroupBySeed(jobs, results);
  ExitOnError(WriteTextFile(FLAGS_out + "/curves.csv", CurvesCsv(parts, by_pair)));
  ExitOnError(WriteTextFile(FLAGS_out + "/runs.csv", RunsCsv(jobs, results)));
  const Table2 table = MakeTable2(parts, pairs, maps, by_pair);
  ExitOnError(WriteTextFile(FLAGS_out + "/table2.csv", table.csv));
  ExitOnError(WriteTextFile(FLAGS_out + "/table2.md", table.md));
  const Table2 robustness = MakeRobustness(parts, by_pair);
  ExitOnError(WriteTextFile(FLAGS_out + "/robustness.csv", robustness.csv));
  ExitOnError(WriteTextFile(FLAGS_out + "/robustness.md", robustness.md));
  ExitOnError(
      WriteTextFile(FLAGS_out + "/experiment.json", ExperimentJson(threads, jobs.size(), total_s)));
  // A plot that fails is said, and ends the run with exit 1 (after every file is written).
  const absl::Status plotted = FLAGS_plot ? RunPlot("experiment", FLAGS_out) : absl::OkStatus();
  std::printf(
      "%s\n%s%zu runs in %.1f s with %d job%s; files in %s/ (curves.csv table2.csv "
      "table2.md robustness.csv robustness.md runs.csv seed1/%s)\n",
      table.md.c_str(), robustness.md.c_str(), jobs.size(), total_s, threads,
      threads == 1 ? "" : "s", FLAGS_out.c_str(),
      FLAGS_plot && plotted.ok() ? ", plots in plots/" : "");
  if (!plotted.ok()) {
    std::fprintf(stderr, "mndq_experiment: --plot: %s\n", std::string(plotted.message()).c_str());
    return kExitFailure;
  }
  return 0;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
