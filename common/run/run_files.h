// The files a run writes to its folder (docs/training.md "Run files"): config.json, episodes.csv,
// eval.json and trajectory.csv. JSON comes from protobuf's printer over proto/mndq.proto.
#ifndef MNDQ_COMMON_RUN_RUN_FILES_H_
#define MNDQ_COMMON_RUN_RUN_FILES_H_

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/agent/episode.h"
#include "common/env/map.h"
#include "common/env/params.h"
#include "common/run/tabular_trainer.h"
#include "proto/mndq.pb.h"

namespace mndq {

// The schema of a RunConfig (its `schema_version`, "schema_version" in config.json): the
// version of its layout in proto/mndq.proto. The config topic carries RunConfigs, so this is
// common/wire/wire.h's kWireSchema too (wire.cc checks that they agree).
inline constexpr uint32_t kRunConfigSchema = 1;

proto::RunConfig MakeRunConfig(absl::string_view algo, uint64_t seed, int episodes,
                               int eval_episodes, const std::string& map_path,
                               const std::string& map_text, const Params& resolved);

absl::Status WriteJson(const std::string& path, const google::protobuf::Message& message);

// episodes.csv: episode,reward,steps,collisions,targets,success — one row per episode; the
// learner's has an actor column after the episode number.
class EpisodesCsv {
 public:
  absl::Status Open(const std::string& path, bool with_actor = false);
  // Goes on with an existing file: keeps its header and its rows of episodes 1 … `keep` (by
  // the number in their first column), drops any after them (episodes a resumed run does
  // again). The error says when the rows stop short of `keep`. (A standby's file begins at the
  // episode after those of the state it took.)
  absl::Status Reopen(const std::string& path, bool with_actor, uint64_t keep);
  void Append(uint64_t episode, const EpisodeSummary& s, uint32_t actor = 0);
  absl::Status Flush();
  absl::Status Close();

 private:
  std::string path_;
  bool with_actor_ = false;
  std::ofstream out_;
};

// stats.csv: one row per stats message (docs/distributed.md "Stats and mndq_monitor"): the
// header line, one message's line (mndq_learner appends each as it publishes it), and both.
std::string StatsCsvHeader();
std::string StatsCsvRow(const proto::Stats& stats);
std::string StatsCsv(const std::vector<proto::Stats>& stats);
// The text of a stats.csv that a resumed run appends to, under today's header: a file written
// before columns were added at the end (unix_time) gets them, empty in its rows, and a last
// row without its '\n' (cut short as it was written: a learner killed then) goes; nullopt for
// a header that is not a start of today's (a file that is not a stats.csv of this project).
std::optional<std::string> StatsCsvUpgraded(absl::string_view text);
// The stats messages a stats.csv's rows came from (today's header, or an older one that
// StatsCsvUpgraded takes), as far as the file holds them: StatsCsv's inverse (StatsCsv of
// the result gives the text back). Refuses, naming `path`, the line and the column, a
// header that is not a stats.csv's and a row with other fields than the header's, or a field
// that is not a number of its column's kind (a count: a whole number >= 0; the evaluation's
// columns all empty or all given). A last row without its '\n' is left out (StatsCsvUpgraded);
// an empty text has no rows.
absl::StatusOr<std::vector<proto::Stats>> ParseStatsCsv(absl::string_view text,
                                                        absl::string_view path);
// One JSON object on one line: the stats a monitor prints with --json.
std::string StatsJson(const proto::Stats& stats);

// trajectory.csv: step,robot_x,robot_y,patrol_x,patrol_y,action,event,patrolman (the
// patrolman's behaviour in the step: patrol, track, or - when it did not see the robot; with
// several patrolmen, patrol_x/y is the first and the behaviour the one the transition carries,
// GridWorld::patrol_decision), then patrol2_x,patrol2_y,... for the others.
std::string TrajectoryCsv(const std::vector<TrajectoryStep>& steps, const GridMap& map);

// risk.csv: dx,dy,state,max_q — max_a Q_e(S_e, a) for every offset (Δx, Δy) of the
// patrolman from the robot within the sensing range (|Δx| + |Δy| <= d_max, not both 0): the
// paper's Fig. 8c. Empty (no file to write) without tables (DDPG) or without a risk table.
std::string RiskCsv(const AgentTables* tables, const RiskStates& risk_states);
// values.csv: layer,x,y,max_q, the per-layer value maps max_a Q_i(S, ·) of the paper's Fig. 7
// (layer i < targets: target i in alphabetical order; the last: the exit) over the free cells;
// "" for flat layouts and algorithms without tables.
std::string ValuesCsv(const AgentTables* tables, const GridMap& map);

}  // namespace mndq

#endif  // MNDQ_COMMON_RUN_RUN_FILES_H_
