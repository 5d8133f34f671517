// A run's folder and the files a trained run leaves in it (docs/training.md "Run files"):
// config.json, episodes.csv, eval.json, trajectory.csv and risk.csv, written alike by
// mndq_train, mndq_experiment (its seed1/ runs) and mndq_learner. What each file holds is in
// run_files.h; this is where they go. Every error message starts with the folder or the file.
#ifndef MNDQ_COMMON_RUN_RUN_FOLDER_H_
#define MNDQ_COMMON_RUN_RUN_FOLDER_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "common/agent/episode.h"
#include "common/env/map.h"
#include "common/run/run_setup.h"
#include "proto/mndq.pb.h"

namespace mndq {

// Creates `dir` and its parents (nothing to do when it exists); the error is
// "<dir>: cannot create folder: <why>".
absl::Status CreateRunFolder(const std::string& dir);

// <dir>/config.json: the run's configuration.
absl::Status WriteConfigJson(const std::string& dir, const proto::RunConfig& config);
// <dir>/eval.json: the greedy evaluation.
absl::Status WriteEvalJson(const std::string& dir, const EvalResult& eval);
// <dir>/trajectory.csv: the evaluation's recorded episode on `map`.
absl::Status WriteTrajectoryCsv(const std::string& dir, const std::vector<TrajectoryStep>& steps,
                                const GridMap& map);

// <dir>/risk.csv (RiskCsv) of `tables`; nothing when their algorithm has no risk table.
// `written` (may be null) says whether it wrote one.
absl::Status WriteRiskCsv(const std::string& dir, const AgentTables& tables,
                          const RiskStates& risk_states, bool* written = nullptr);

// What training in one process leaves besides config.json: episodes.csv (episodes numbered
// from 1), eval.json, trajectory.csv and, unless `risk_csv` is empty (no risk table), risk.csv.
absl::Status WriteRunResults(const std::string& dir, const GridMap& map,
                             const std::vector<EpisodeSummary>& episodes, const EvalResult& eval,
                             const std::vector<TrajectoryStep>& trajectory,
                             absl::string_view risk_csv);

}  // namespace mndq

#endif  // MNDQ_COMMON_RUN_RUN_FOLDER_H_
