// mndq_learner: the central learner process of a distributed run (docs/distributed.md).
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include "common/run/proto_convert.h"
#include "common/util/files.h"
#include "google/protobuf/util/json_util.h"

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/cli/cli.h"
#include "common/cli/run_address_flags.h"
#include "common/cli/run_flags.h"
#include "common/run/run_files.h"
#include "common/run/run_folder.h"
#include "common/transport/dds_transport.h"
#include "common/util/memory.h"
#include "common/util/signals.h"
#include "common/wire/table_delta.h"
#include "common/wire/wire.h"
#include "gflags/gflags.h"
#include "glog/logging.h"
#include "learner/checkpoint.h"
#include "learner/learner.h"
#include "learner/learner_flags.h"
#include "learner/learner_watch.h"

DEFINE_int32(broadcast_interval_ms, 50, "table snapshot every this many ms (when changed)");
DEFINE_int32(stats_interval_ms, 1000, "stats message every this many ms");
DEFINE_int64(max_episodes, 1000, "the run ends after this many episodes from all actors");
DEFINE_double(max_seconds, 0, "the run ends after this many seconds; 0: no limit");
DEFINE_string(out, "", "run folder (default runs/<run_id>)");
DEFINE_double(checkpoint_interval_s, 30,
              "write <run folder>/checkpoint.pb this often (and at the end)");
DEFINE_string(resume, "",
              "go on with the run whose checkpoint.pb is in this folder; no other flag is needed");
DEFINE_bool(standby, false,
            "back up the run's active learner: take its configuration and tables over DDS, apply "
            "what the actors send, publish nothing, and take over when it is gone (needs "
            "--run_id and the run's --dds_domain; run folder default runs/<run_id>/standby)");

namespace mndq {
namespace {

// How long a learner found at start-up may take to go: the DDS lease of deploy/cyclonedds.xml
// (3 s) and some margin, so that a learner killed a moment ago does not block its resume.
constexpr absl::Duration kLearnerLeaseGrace = absl::Seconds(5);

// Whether `flag` was given on the command line.
bool Given(const char* flag) { return !google::GetCommandLineFlagInfoOrDie(flag).is_default; }

// The checkpoint says what the run is; flags that say otherwise are a mistake, and so is a
// checkpoint of another map than the run folder's config.json. Exits 2.
void RefuseForeignCheckpointOrExit(const proto::Checkpoint& c) {
  if (Given("run_id") && FLAGS_run_id != c.run_id()) {
    ExitBadInput(absl::InvalidArgumentError(absl::StrCat(
        "--run_id=", FLAGS_run_id, ": the checkpoint in ", FLAGS_resume, " is run ", c.run_id())));
  }
  for (const char* flag : {"map", "algo"}) {
    const std::string given = google::GetCommandLineFlagInfoOrDie(flag).current_value;
    const std::string held = std::string(flag) == "map" ? c.config().map_path() : c.config().algo();
    if (Given(flag) && given != held) {
      ExitBadInput(absl::InvalidArgumentError(
          absl::StrCat("--", flag, "=", given, ": foreign checkpoint, ", FLAGS_resume,
                       " holds a run of ", held, " (resume needs no other flag)")));
    }
  }
  if (absl::StatusOr<std::string> json = ReadFile(FLAGS_resume + "/config.json"); json.ok()) {
    proto::RunConfig written;
    google::protobuf::util::JsonParseOptions o;
    o.ignore_unknown_fields = true;
    if (google::protobuf::util::JsonStringToMessage(*json, &written, o).ok() &&
        written.map_hash() != c.config().map_hash()) {
      ExitBadInput(absl::InvalidArgumentError(
          absl::StrCat(FLAGS_resume, "/", kCheckpointFile, ": foreign checkpoint: its map hash ",
                       c.config().map_hash(),
                       " is not the run folder's (config.json: ", written.map_hash(), ")")));
    }
  }
}

// The checkpoint --resume names, or none without --resume; with one, --run_id (and --out,
// unless given) come from it. Exits 2 on a missing, damaged or foreign checkpoint.
// A run has one learner: while another process publishes the run's configuration (and is
// alive by DDS liveliness), exits 2 naming it. One killed a moment ago (its DDS lease, 3 s,
// has not run out) is waited for.
void RefuseASecondLearnerOrExit(Transport* transport, const std::atomic<bool>& stop) {
  absl::StatusOr<std::unique_ptr<LearnerWatch>> watch =
      LearnerWatch::Create(transport, FLAGS_run_id);
  ExitOnError(watch.status(), "DDS");
  const uint64_t other = (*watch)->WaitForOther(absl::Seconds(1), kLearnerLeaseGrace, stop);
  if (other == 0) return;
  if (!FLAGS_resume.empty()) {
    // Resuming a run another learner carries on (a standby that took over): not bad input, and
    // deploy/supervise.sh starts this one again as its standby.
    std::fprintf(stderr,
                 "mndq_learner: run %s is carried on by another active learner (DDS participant "
                 "%llu) on %s: not resumed; back it up with mndq_learner --standby --run_id=%s "
                 "--dds_domain=%d (exit 3)\n",
                 FLAGS_run_id.c_str(), static_cast<unsigned long long>(other),
                 transport->Describe().c_str(), FLAGS_run_id.c_str(), FLAGS_dds_domain);
    std::exit(3);
  }
  ExitBadInput(absl::FailedPreconditionError(
      absl::StrCat("run ", FLAGS_run_id, " already has a live learner (DDS participant ", other,
                   ", still alive after ", absl::FormatDuration(kLearnerLeaseGrace), ") on ",
                   transport->Describe(), "; stop it first (deploy/stop.sh ", FLAGS_run_id,
                   "), or give this one another --run_id")));
}

std::optional<proto::Checkpoint> ReadResumeCheckpointOrExit() {
  if (FLAGS_resume.empty()) return std::nullopt;
  if (!std::filesystem::exists(FLAGS_resume + "/" + kCheckpointFile)) {
    ExitBadInput(absl::InvalidArgumentError(
        absl::StrCat("--resume=", FLAGS_resume, ": no ", kCheckpointFile, " in that folder")));
  }
  absl::StatusOr<proto::Checkpoint> c = ReadCheckpointFile(FLAGS_resume + "/" + kCheckpointFile);
  if (!c.ok()) ExitBadInput(c.status());
  RefuseForeignCheckpointOrExit(*c);
  FLAGS_run_id = c->run_id();
  if (FLAGS_out.empty()) FLAGS_out = FLAGS_resume;
  return *c;
}

// On resume, the run's own settings (RunSettings: its DDS domain and intervals) are the
// checkpoint's, unless given again; a checkpoint older than them leaves the flags as they are.
void TakeStoredSettings(const proto::Checkpoint& c) {
  if (!c.config().has_settings()) {
    LOG(WARNING) << FLAGS_resume << ": the checkpoint holds no run settings (it predates them): "
                 << "DDS domain " << FLAGS_dds_domain << " and the intervals are the flags'";
    return;
  }
  const proto::RunSettings& s = c.config().settings();
  if (!Given("dds_domain")) FLAGS_dds_domain = static_cast<int32_t>(s.dds_domain());
  if (!Given("broadcast_interval_ms")) {
    FLAGS_broadcast_interval_ms = static_cast<int32_t>(s.broadcast_interval_ms());
  }
  if (!Given("stats_interval_ms")) {
    FLAGS_stats_interval_ms = static_cast<int32_t>(s.stats_interval_ms());
  }
  if (!Given("checkpoint_interval_s")) FLAGS_checkpoint_interval_s = s.checkpoint_interval_s();
}

// A standby's configuration: the active learner's, as it publishes it (and its settings, unless
// given). Exits 1 when no active learner of the run answers within `wait`.
proto::RunConfig ActiveLearnersConfigOrExit(Transport* transport, absl::Duration wait,
                                            const std::atomic<bool>& stop) {
  absl::StatusOr<std::unique_ptr<Reader>> reader = transport->CreateReader(Topic::kConfig);
  ExitOnError(reader.status(), "DDS");
  std::vector<Envelope> got;
  for (const absl::Time end = absl::Now() + wait; absl::Now() < end && !stop.load();) {
    (*reader)->Wait(absl::Milliseconds(50));
    got.clear();
    if (!(*reader)->Take(&got, 64).ok()) continue;
    for (const Envelope& e : got) {
      proto::RunConfig config;
      DropReason reason = DropReason::kDecode;
      if (CheckLearnerEnvelope(e, FLAGS_run_id) || e.origin == transport->origin() ||
          !DecodeConfig(e.payload, &config, &reason)) {
        continue;
      }
      return config;
    }
  }
  if (stop.load()) std::exit(0);
  ExitOnError(absl::UnavailableError(absl::StrCat(
                  "--standby: no active learner of run ", FLAGS_run_id, " answered within ",
                  absl::FormatDuration(wait), " on ", transport->Describe())),
              "standby");
  return {};
}

// The run's address, intervals and limits; exits 2 on bad input.
void CheckRunFlagsOrExit() {
  ValidateRunAddressFlagsOrExit();
  RequireFlag(FLAGS_broadcast_interval_ms > 0, "broadcast_interval_ms", FLAGS_broadcast_interval_ms,
              "must be > 0");
  RequireFlag(FLAGS_stats_interval_ms > 0, "stats_interval_ms", FLAGS_stats_interval_ms,
              "must be > 0");
  RequireFlag(FLAGS_max_episodes > 0, "max_episodes", FLAGS_max_episodes, "must be > 0");
  RequireFlag(FLAGS_max_seconds >= 0, "max_seconds", FLAGS_max_seconds, "must be >= 0");
  RequireFlag(FLAGS_checkpoint_interval_s > 0, "checkpoint_interval_s", FLAGS_checkpoint_interval_s,
              "must be > 0");
}

// The checkpoint's configuration, or one made from the algorithm flags; exits 2 on bad flags
// and on DDPG, which has no tables to share.
proto::RunConfig RunConfigOrExit(const std::optional<proto::Checkpoint>& checkpoint) {
  proto::RunConfig config;
  if (checkpoint) {
    config = checkpoint->config();
  } else {
    config = RunConfigFromFlagsOrExit(
        static_cast<int>(std::min<int64_t>(FLAGS_max_episodes, INT32_MAX)));
    config.set_transport("dds");
    config.set_max_seconds(FLAGS_max_seconds);
  }
  if (config.algo() == "ddpg") {
    ExitBadInput(absl::InvalidArgumentError(
        "--algo=ddpg: the distributed learner holds tables; DDPG trains in one process only "
        "(mndq_train --algo=ddpg)"));
  }
  return config;
}

// The episodes a resumed run ends at: its checkpoint's, unless --max_episodes is given again.
int64_t ResumedMaxEpisodes(const proto::RunConfig& config) {
  return Given("max_episodes") ? FLAGS_max_episodes : config.episodes();
}

// A resumed run that holds its episodes already has nothing to do: says so and exits 0 before
// it joins DDS (deploy/launch.sh then starts no actors for it).
void ExitIfFinished(const proto::Checkpoint& c) {
  const int64_t episodes =
      static_cast<int64_t>(c.has_episodes_total() ? c.episodes_total() : c.episodes_size());
  const int64_t limit = ResumedMaxEpisodes(c.config());
  if (limit <= 0 || episodes < limit) return;
  std::printf(
      "mndq_learner: run %s is finished: %s holds %lld episodes, its --max_episodes=%lld: nothing "
      "to resume (give --max_episodes=N, N > %lld, to train on)\n",
      FLAGS_run_id.c_str(), FLAGS_resume.c_str(), static_cast<long long>(episodes),
      static_cast<long long>(limit), static_cast<long long>(episodes));
  std::exit(0);
}

// The options from the flags, the episode log and callbacks aside. On resume the checkpoint's
// limits hold, unless given again; `config` records the limits that hold.
LearnerOptions MakeLearnerOptions(bool resumed, const std::string& out, proto::RunConfig* config) {
  LearnerOptions options;
  options.run_id = FLAGS_run_id;
  options.broadcast_interval = absl::Milliseconds(FLAGS_broadcast_interval_ms);
  options.stats_interval = absl::Milliseconds(FLAGS_stats_interval_ms);
  options.max_episodes = resumed ? ResumedMaxEpisodes(*config) : FLAGS_max_episodes;
  const double max_seconds =
      resumed && !Given("max_seconds") ? config->max_seconds() : FLAGS_max_seconds;
  config->set_episodes(static_cast<int>(std::min<int64_t>(options.max_episodes, INT32_MAX)));
  config->set_max_seconds(max_seconds);
  if (max_seconds > 0) options.max_time = absl::Seconds(max_seconds);
  options.checkpoint_path = out + "/" + kCheckpointFile;
  options.checkpoint_interval = absl::Seconds(FLAGS_checkpoint_interval_s);
  ApplyLearnerFlagsOrExit(&options);
  proto::RunSettings& settings = *config->mutable_settings();
  settings.set_run_id(FLAGS_run_id);
  settings.set_dds_domain(static_cast<uint32_t>(FLAGS_dds_domain));
  settings.set_broadcast_interval_ms(FLAGS_broadcast_interval_ms);
  settings.set_stats_interval_ms(FLAGS_stats_interval_ms);
  settings.set_checkpoint_interval_s(FLAGS_checkpoint_interval_s);
  return options;
}

// Opens episodes.csv at `path` for the learner to append to, and returns how many episodes it
// holds. A resumed run goes on after the checkpoint's episodes and drops the rows written
// after it (they are done again); an older checkpoint holds the whole log, written out here.
uint64_t OpenEpisodesCsvOrExit(const std::optional<proto::Checkpoint>& checkpoint,
                               const std::string& path, EpisodesCsv* csv) {
  if (!checkpoint) {
    ExitOnError(csv->Open(path, /*with_actor=*/true), "episodes.csv");
    return 0;
  }
  const uint64_t episodes =
      checkpoint->has_episodes_total() ? checkpoint->episodes_total() : checkpoint->episodes_size();
  if (absl::Status s = csv->Reopen(path, /*with_actor=*/true, episodes); !s.ok()) {
    if (checkpoint->episodes_size() != static_cast<int>(episodes)) {
      ExitBadInput(absl::InvalidArgumentError(absl::StrCat("--resume: ", s.message())));
    }
    ExitOnError(csv->Open(path, /*with_actor=*/true), "episodes.csv");
    for (int i = 0; i < checkpoint->episodes_size(); ++i) {
      csv->Append(i + 1, FromProto(checkpoint->episodes(i)), checkpoint->episode_actors(i));
    }
  }
  return episodes;
}

// Every thread of this process (DDS's too) at CPU priority `nice`; false (errno set) when one
// could not be (raising it again needs privileges: CAP_SYS_NICE or RLIMIT_NICE).
bool SetProcessNice(int nice) {
  std::error_code ec;
  bool ok = true;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    id_t tid = 0;
    if (!absl::SimpleAtoi(task.path().filename().string(), &tid)) continue;
    ok &= setpriority(PRIO_PROCESS, tid, nice) == 0;
  }
  return ok && !ec;
}

// A standby runs at a lower CPU priority (nice +10) until it takes over, so that on a host it
// shares with the active learner it takes only what the active one leaves: the active learner
// lost 2-10% of its throughput to a standby at the same priority, about 2% to one at +10
// (docs/fault_tolerance.md). At the takeover it goes back to the priority it had, where it
// may (as root, or with CAP_SYS_NICE or RLIMIT_NICE); else it says so and runs on at +10.
absl::Status RunLearner(Learner& learner, const std::atomic<bool>& stop) {
  if (learner.active()) return learner.Run(stop);
  errno = 0;
  const int nice = getpriority(PRIO_PROCESS, 0);
  const bool known = errno == 0;
  if (known && !SetProcessNice(std::min(nice + 10, 19))) {
    LOG(WARNING) << "standby: could not lower its CPU priority: " << std::strerror(errno);
  }
  absl::Status s = learner.Run(stop);  // returns at the takeover (return_at_takeover)
  if (!s.ok() || !learner.active() || stop.load()) return s;
  if (known && !SetProcessNice(nice)) {
    LOG(WARNING) << "the learner that took over runs at the standby's lower CPU priority (nice "
                 << std::min(nice + 10, 19) << "): raising it needs privileges ("
                 << std::strerror(errno) << "); as root: renice -n " << nice << " -p " << getpid();
  }
  return learner.Run(stop);
}

void LogStats(const proto::Stats& s) {
  LOG(INFO) << absl::StrFormat(
      "v%d  %d transitions (%.0f/s)  %.0f planning/s  %d episodes  reward %.2f  success "
      "%.0f%%  actors %d  dropped %d  lost %d",
      s.table_version(), s.transitions_total(), s.transitions_per_s(), s.planning_updates_per_s(),
      s.episodes_total(), s.mean_reward(), 100 * s.success_rate(), s.actors_alive(),
      s.dropped_total(), s.lost_total());
}

// Opens stats.csv at `path` for the stats rows, appended and flushed one by one as the learner
// publishes them (a learner killed loses none, and none is held in memory): a resumed run adds
// its rows to the earlier ones, a new one starts the file. Exits 1 when it cannot be written.
void OpenStatsCsvOrExit(bool resumed, const std::string& path, std::ofstream* csv) {
  std::error_code error;
  bool append = resumed && std::filesystem::file_size(path, error) > 0 && !error;
  if (append) {
    // Written by an older learner: under today's header, or kept aside when it is not a start
    // of it.
    absl::StatusOr<std::string> text = ReadFile(path);
    ExitOnError(text.status(), "stats.csv");
    if (std::optional<std::string> upgraded = StatsCsvUpgraded(*text); !upgraded) {
      const std::string aside = path + ".before-resume";
      std::filesystem::rename(path, aside, error);
      if (error)
        ExitOnError(
            absl::UnavailableError(absl::StrCat("cannot move ", path, " aside: ", error.message())),
            "stats.csv");
      LOG(WARNING) << path << ": its header is not this learner's; kept as " << aside;
      append = false;
    } else if (*upgraded != *text) {
      ExitOnError(WriteFileAtomically(path, *upgraded), "stats.csv");
    }
  }
  csv->open(path, append ? std::ios::app : std::ios::trunc);
  if (!append) *csv << StatsCsvHeader() << std::flush;
  if (!*csv) ExitOnError(absl::UnavailableError(absl::StrCat("cannot write ", path)), "stats.csv");
}

// What the run leaves at its end: the greedy evaluation, eval.json, trajectory.csv and risk.csv.
// Exits 1 on a file not written.
EvalResult WriteRunEndOrExit(const Learner& learner, const std::string& out,
                             const proto::RunConfig& config) {
  std::vector<TrajectoryStep> trajectory;
  const EvalResult eval =
      learner.setup().Evaluate(learner.tables(), config.seed(), FLAGS_eval_episodes, &trajectory);
  ExitOnError(WriteEvalJson(out, eval), "eval.json");
  ExitOnError(WriteTrajectoryCsv(out, trajectory, learner.setup().map()), "trajectory.csv");
  ExitOnError(WriteRiskCsv(out, learner.tables(), learner.setup().risk_states()), "risk.csv");
  return eval;
}

// " (quality reached: greedy success 95.0%, collisions 0.050 on the tables of 12.3 s)".
std::string QualityReached(const Learner& learner) {
  const proto::Stats& s = learner.stats_log().back();
  return absl::StrFormat(
      " (--until_quality reached: greedy success %.1f%%, collisions %.3f on the tables of %.1f s)",
      100 * s.eval().success_rate(), s.eval().mean_collisions(), s.eval().elapsed_s());
}

// " (ended at --max_episodes=1000, the default: ...)" when the run ended by its episodes; the
// default suits a first try, not a distributed run that others attach to.
std::string EndedByEpisodes(const Learner& learner, bool stopped) {
  const int64_t limit = learner.config().episodes();
  if (stopped || learner.quality_reached() || limit <= 0 ||
      learner.episodes_total() < static_cast<uint64_t>(limit)) {
    return "";
  }
  return absl::StrCat(" (ended at --max_episodes=", limit,
                      Given("max_episodes") || !FLAGS_resume.empty()
                          ? ""
                          : ", the default: give --max_episodes=N or --max_seconds=S for a "
                            "longer run",
                      ")");
}

void PrintSummary(const Learner& learner, const EvalResult& eval, bool stopped,
                  const std::string& out) {
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  std::printf(
      "run %s: %llu episodes, %llu transitions, table version %llu%s%s%s\n"
      "snapshot %llu bytes; learner peak RSS %.1f MB\n%s\n"
      "greedy evaluation, %d episodes: success %.1f%%, collisions %.3f, steps %.1f, reward %.2f\n"
      "run folder: %s\n",
      FLAGS_run_id.c_str(), static_cast<unsigned long long>(learner.episodes_total()),
      static_cast<unsigned long long>(learner.transitions_total()),
      static_cast<unsigned long long>(learner.table_version()),
      stopped ? " (stopped by a signal)" : "",
      learner.quality_reached() ? QualityReached(learner).c_str() : "",
      EndedByEpisodes(learner, stopped).c_str(),
      static_cast<unsigned long long>(learner.snapshot_bytes()), usage.ru_maxrss / 1024.0,
      DescribeTraffic(learner.stats_log().empty() ? proto::TableTraffic()
                                                  : learner.stats_log().back().tables_sent())
          .c_str(),
      eval.episodes, 100 * eval.success_rate, eval.mean_collisions, eval.mean_steps,
      eval.mean_reward, out.c_str());
}

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  SetFlagHelp("run_id", "the run: DDS partition and the default run folder runs/<run_id>");
  KeepFreedBuffers();  // deltas and keyframes of megabytes, parsed and freed every broadcast
  ParseFlagsOrExit(argc, argv,
                   "the learner of a distributed MNDQ run.\n"
                   "  mndq_learner --run_id=X --map=deploy/maps/scene2_20x20.txt [flags]");
  google::InitGoogleLogging(argv[0]);
  if (FLAGS_standby && !FLAGS_resume.empty()) {
    ExitBadInput(absl::InvalidArgumentError(
        "--standby takes its state from the active learner over DDS; --resume is for a learner "
        "that goes on from a checkpoint alone: give one of them"));
  }
  std::optional<proto::Checkpoint> checkpoint = ReadResumeCheckpointOrExit();
  if (checkpoint) TakeStoredSettings(*checkpoint);
  CheckRunFlagsOrExit();
  if (checkpoint) ExitIfFinished(*checkpoint);
  const std::atomic<bool>& stop = StopFlag();
  absl::StatusOr<std::unique_ptr<DdsTransport>> transport =
      DdsTransport::Create(FLAGS_dds_domain, FLAGS_run_id);
  ExitOnError(transport.status(), "DDS");
  const ShutdownWatchdog watchdog;  // after the transport: it goes first
  proto::RunConfig config;
  if (FLAGS_standby) {
    config = ActiveLearnersConfigOrExit(transport->get(), absl::Seconds(30), stop);
    proto::Checkpoint settings;  // the active learner's intervals, unless given
    *settings.mutable_config() = config;
    TakeStoredSettings(settings);
    CheckRunFlagsOrExit();
  } else {
    config = RunConfigOrExit(checkpoint);
  }
  const std::string out = !FLAGS_out.empty() ? FLAGS_out
                          : FLAGS_standby    ? "runs/" + FLAGS_run_id + "/standby"
                                             : "runs/" + FLAGS_run_id;
  CreateFolderOrExit("out", out);
  // Before any file of the run is touched (a standby wants the live learner there).
  if (!FLAGS_standby) RefuseASecondLearnerOrExit(transport->get(), stop);
  LearnerOptions options =
      MakeLearnerOptions(checkpoint.has_value() || FLAGS_standby, out, &config);
  options.standby = FLAGS_standby;
  options.return_at_takeover = FLAGS_standby;  // RunLearner
  // Episodes go to episodes.csv as they come (flushed before every checkpoint), not into
  // memory: the learner's memory does not grow with the run.
  EpisodesCsv episodes_csv;
  OpenEpisodesCsvOrExit(checkpoint, out + "/episodes.csv", &episodes_csv);
  options.keep_episode_log = false;
  options.on_episode = [&](const EpisodeLogRow& row) {
    episodes_csv.Append(row.number, row.summary, row.actor);
  };
  options.before_checkpoint = [&] {
    if (absl::Status s = episodes_csv.Flush(); !s.ok()) LOG(ERROR) << s.message();
  };
  std::ofstream stats_csv;  // opened once the learner exists (a refused one writes no stats)
  int actors_alive_most = config.actors();  // config.json's "actors", written at the end
  options.on_stats = [&](const proto::Stats& s) {
    LogStats(s);
    actors_alive_most = std::max(actors_alive_most, static_cast<int>(s.actors_alive()));
    if (!(stats_csv << StatsCsvRow(s) << std::flush)) {
      LOG_EVERY_T(ERROR, 10) << out << "/stats.csv: a row not written";
    }
  };
  // The limits and settings given with --resume hold from now on, and go into its checkpoints.
  if (checkpoint) *checkpoint->mutable_config() = config;
  absl::StatusOr<std::unique_ptr<Learner>> learner =
      checkpoint ? Learner::Resume(*checkpoint, transport->get(), options)
                 : Learner::Create(config, transport->get(), options);
  // Delete the participant before exiting: std::exit with it alive lets Cyclone's own teardown
  // race its threads (a crash, seen when DDS Security denied a writer while peers handshook).
  if (!learner.ok()) transport->reset();
  if (!learner.ok() && (checkpoint || absl::IsInvalidArgument(learner.status()))) {
    ExitBadInput(learner.status());
  }
  ExitOnError(learner.status(), "learner");
  LOG(INFO) << "learner of run " << FLAGS_run_id << " on " << (*transport)->Describe()
            << "; run folder " << out;
  ExitOnError(WriteConfigJson(out, config), "config.json");
  OpenStatsCsvOrExit(checkpoint.has_value(), out + "/stats.csv", &stats_csv);
  if (absl::Status s = RunLearner(**learner, stop); absl::IsAborted(s)) {
    // Superseded by a learner that took over (learner/standby.cc): exit 3, publishing nothing.
    (void)episodes_csv.Close();
    std::fprintf(stderr, "mndq_learner: %s\n", std::string(s.message()).c_str());
    transport->reset();
    return 3;
  } else {
    ExitOnError(s, "run");
  }
  ExitOnError(episodes_csv.Close(), "episodes.csv");
  stats_csv.close();
  if (!stats_csv) ExitOnError(absl::DataLossError("rows not written"), "stats.csv");
  config.set_actors(actors_alive_most);
  ExitOnError(WriteConfigJson(out, config), "config.json");
  const EvalResult eval = WriteRunEndOrExit(**learner, out, config);
  PrintSummary(**learner, eval, stop.load(), out);
  return 0;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
