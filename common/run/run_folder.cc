#include "common/run/run_folder.h"

#include <filesystem>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "common/run/proto_convert.h"
#include "common/run/run_files.h"
#include "common/util/files.h"

namespace mndq {

absl::Status CreateRunFolder(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return absl::InvalidArgumentError(absl::StrCat(dir, ": cannot create folder: ", ec.message()));
  }
  return absl::OkStatus();
}

absl::Status WriteConfigJson(const std::string& dir, const proto::RunConfig& config) {
  return WriteJson(dir + "/config.json", config);
}

absl::Status WriteEvalJson(const std::string& dir, const EvalResult& eval) {
  return WriteJson(dir + "/eval.json", ToProto(eval));
}

absl::Status WriteTrajectoryCsv(const std::string& dir, const std::vector<TrajectoryStep>& steps,
                                const GridMap& map) {
  return WriteTextFile(dir + "/trajectory.csv", TrajectoryCsv(steps, map));
}

absl::Status WriteRiskCsv(const std::string& dir, const AgentTables& tables,
                          const RiskStates& risk_states, bool* written) {
  const std::string csv = RiskCsv(&tables, risk_states);
  if (written != nullptr) *written = !csv.empty();
  return csv.empty() ? absl::OkStatus() : WriteTextFile(dir + "/risk.csv", csv);
}

absl::Status WriteRunResults(const std::string& dir, const GridMap& map,
                             const std::vector<EpisodeSummary>& episodes, const EvalResult& eval,
                             const std::vector<TrajectoryStep>& trajectory,
                             absl::string_view risk_csv) {
  EpisodesCsv csv;
  if (absl::Status s = csv.Open(dir + "/episodes.csv"); !s.ok()) return s;
  for (size_t e = 0; e < episodes.size(); ++e) csv.Append(e + 1, episodes[e]);
  if (absl::Status s = csv.Close(); !s.ok()) return s;
  if (absl::Status s = WriteEvalJson(dir, eval); !s.ok()) return s;
  if (absl::Status s = WriteTrajectoryCsv(dir, trajectory, map); !s.ok()) return s;
  if (!risk_csv.empty()) return WriteTextFile(dir + "/risk.csv", risk_csv);
  return absl::OkStatus();
}

}  // namespace mndq
