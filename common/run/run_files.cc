#include "common/run/run_files.h"

#include <filesystem>

#include "common/run/proto_convert.h"
#include "common/run/run_setup.h"

#include <algorithm>
#include <cmath>
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "common/util/files.h"
#include "google/protobuf/util/json_util.h"

namespace mndq {

proto::RunConfig MakeRunConfig(absl::string_view algo, uint64_t seed, int episodes,
                               int eval_episodes, const std::string& map_path,
                               const std::string& map_text, const Params& p) {
  proto::RunConfig c;
  c.set_schema_version(kRunConfigSchema);
  c.set_algo(std::string(algo));
  c.set_seed(seed);
  c.set_episodes(episodes);
  c.set_eval_episodes(eval_episodes);
  c.set_map_path(map_path);
  c.set_map_text(map_text);
  c.set_map_hash(HashHex(map_text));
  *c.mutable_params() = ToProto(p);
  return c;
}

absl::Status WriteJson(const std::string& path, const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string json;
  if (auto s = google::protobuf::util::MessageToJsonString(message, &json, options); !s.ok()) {
    return absl::InternalError(absl::StrCat(path, ": ", s.ToString()));
  }
  return WriteTextFile(path, json);
}

absl::Status EpisodesCsv::Open(const std::string& path, bool with_actor) {
  path_ = path;
  with_actor_ = with_actor;
  out_.open(path, std::ios::trunc);
  if (!out_) return absl::InternalError(absl::StrCat(path, ": cannot write file"));
  out_ << (with_actor ? "episode,actor," : "episode,")
       << "reward,steps,collisions,targets,success\n";
  return absl::OkStatus();
}

absl::Status EpisodesCsv::Reopen(const std::string& path, bool with_actor, uint64_t keep) {
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  // The header, then the rows up to episode `keep`.
  size_t end = text->find('\n');
  if (end == std::string::npos) return absl::DataLossError(absl::StrCat(path, ": no header"));
  ++end;
  uint64_t last = 0, rows = 0;
  while (end < text->size()) {
    const size_t nl = text->find('\n', end);
    uint64_t number = 0;
    if (nl == std::string::npos ||
        !absl::SimpleAtoi(absl::string_view(*text).substr(end, text->find(',', end) - end),
                          &number)) {
      break;  // a row cut short (the crash of the writer): dropped
    }
    if (number > keep) break;
    last = number;
    ++rows;
    end = nl + 1;
  }
  if (last < keep) {
    return absl::DataLossError(absl::StrCat(path, ": holds ", rows, " episodes (up to episode ",
                                            last, "), the checkpoint counts ", keep));
  }
  path_ = path;
  with_actor_ = with_actor;
  if (end != text->size()) {
    std::error_code ec;
    std::filesystem::resize_file(path, end, ec);
    if (ec) return absl::InternalError(absl::StrCat(path, ": ", ec.message()));
  }
  out_.open(path, std::ios::app);
  if (!out_) return absl::InternalError(absl::StrCat(path, ": cannot write file"));
  return absl::OkStatus();
}

absl::Status EpisodesCsv::Flush() {
  out_.flush();
  if (!out_) return absl::InternalError(absl::StrCat(path_, ": write failed"));
  return absl::OkStatus();
}

void EpisodesCsv::Append(uint64_t episode, const EpisodeSummary& s, uint32_t actor) {
  out_ << episode << ',';
  if (with_actor_) out_ << actor << ',';
  out_ << absl::StrFormat("%.17g,%d,%d,%d,%d\n", s.reward, s.steps, s.collisions, s.targets,
                          s.success ? 1 : 0);
}

std::string StatsCsvHeader() {
  return "elapsed_s,table_version,transitions_total,transitions_per_s,planning_updates_per_s,"
         "episodes_total,mean_reward,mean_steps,mean_collisions,success_rate,actors_alive,"
         "dropped_total,lost_total,epoch,eval_elapsed_s,eval_table_version,eval_episodes,"
         "eval_success_rate,eval_mean_collisions,eval_mean_steps,eval_mean_reward,unix_time\n";
}

std::string StatsCsvRow(const proto::Stats& s) {
  std::string row = absl::StrFormat(
      "%.3f,%d,%d,%.1f,%.1f,%d,%.4f,%.2f,%.4f,%.4f,%d,%d,%d,%d,", s.elapsed_s(), s.table_version(),
      s.transitions_total(), s.transitions_per_s(), s.planning_updates_per_s(), s.episodes_total(),
      s.mean_reward(), s.mean_steps(), s.mean_collisions(), s.success_rate(), s.actors_alive(),
      s.dropped_total(), s.lost_total(), s.epoch());
  if (!s.has_eval()) {
    row += ",,,,,,";  // no background evaluation (yet)
  } else {
    const proto::GreedyEval& g = s.eval();
    absl::StrAppendFormat(&row, "%.3f,%d,%d,%.4f,%.4f,%.2f,%.4f", g.elapsed_s(), g.table_version(),
                          g.episodes(), g.success_rate(), g.mean_collisions(), g.mean_steps(),
                          g.mean_reward());
  }
  return row + absl::StrFormat(",%.3f\n", s.unix_time());
}

std::optional<std::string> StatsCsvUpgraded(absl::string_view text) {
  const std::string header = StatsCsvHeader();  // with its '\n'
  const absl::string_view now = absl::string_view(header).substr(0, header.size() - 1);
  const size_t eol = text.find('\n');
  // A row without its '\n' was cut short as it was written (a learner killed then).
  if (eol != absl::string_view::npos && text.back() != '\n') {
    text = text.substr(0, text.rfind('\n') + 1);
  }
  const absl::string_view old = text.substr(0, eol);
  if (old == now) return std::string(text);
  if (old.empty() || !absl::StartsWith(now, absl::StrCat(old, ","))) return std::nullopt;
  const std::string pad(
      std::count(now.begin(), now.end(), ',') - std::count(old.begin(), old.end(), ','), ',');
  std::string out = header;
  if (eol == absl::string_view::npos) return out;
  for (absl::string_view row : absl::StrSplit(text.substr(eol + 1), '\n', absl::SkipEmpty())) {
    absl::StrAppend(&out, row, pad, "\n");
  }
  return out;
}

absl::StatusOr<std::vector<proto::Stats>> ParseStatsCsv(absl::string_view text,
                                                        absl::string_view path) {
  if (text.empty()) return std::vector<proto::Stats>{};  // made, nothing written yet
  // Line ends of another system (the file copied through one) are line ends.
  const std::string unix_text = absl::StrReplaceAll(text, {{"\r\n", "\n"}});
  const std::optional<std::string> upgraded = StatsCsvUpgraded(unix_text);
  if (!upgraded) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ":1: not the header of a stats.csv (", StatsCsvHeader(), ")"));
  }
  const std::vector<absl::string_view> lines = absl::StrSplit(*upgraded, '\n');
  const std::vector<std::string> names = absl::StrSplit(lines[0], ',');
  const size_t eval_elapsed =
      std::find(names.begin(), names.end(), "eval_elapsed_s") - names.begin();
  std::vector<proto::Stats> out;
  for (size_t l = 1; l < lines.size(); ++l) {
    if (lines[l].empty()) continue;
    const std::vector<absl::string_view> v = absl::StrSplit(lines[l], ',');
    const auto where = [&](size_t c) {
      return absl::StrCat(path, ":", l + 1, ": column ", c + 1, " (", names[c], ")");
    };
    if (v.size() != names.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ":", l + 1, ": ", v.size(), " fields, the header has ", names.size()));
    }
    // Each field as a number (NaN when empty, for the columns that may be).
    std::vector<double> x(v.size());
    for (size_t c = 0; c < v.size(); ++c) {
      // A row before the first background evaluation has none of its columns; one written
      // before the unix_time column, no unix_time.
      const bool may_be_empty = (absl::StartsWith(names[c], "eval_") && v[eval_elapsed].empty()) ||
                                names[c] == "unix_time";
      if (v[c].empty() && may_be_empty) {
        x[c] = std::nan("");
        continue;
      }
      if (!absl::SimpleAtod(v[c], &x[c]) || !std::isfinite(x[c])) {
        return absl::InvalidArgumentError(
            absl::StrCat(where(c), ": \"", v[c], "\" is not a number"));
      }
    }
    const auto real = [&](const char* name) {
      return x[std::find(names.begin(), names.end(), name) - names.begin()];
    };
    absl::Status bad;
    const auto count = [&](const char* name) -> uint64_t {
      const size_t c = std::find(names.begin(), names.end(), name) - names.begin();
      if (std::isnan(x[c])) return 0;
      if (x[c] < 0 || x[c] > 1e19 || x[c] != std::floor(x[c])) {
        if (bad.ok()) {
          bad = absl::InvalidArgumentError(
              absl::StrCat(where(c), ": \"", v[c], "\" is not a count (a whole number >= 0)"));
        }
        return 0;
      }
      uint64_t n = 0;
      return absl::SimpleAtoi(v[c], &n) ? n : static_cast<uint64_t>(x[c]);
    };
    proto::Stats s;
    s.set_elapsed_s(real("elapsed_s"));
    s.set_table_version(count("table_version"));
    s.set_transitions_total(count("transitions_total"));
    s.set_transitions_per_s(real("transitions_per_s"));
    s.set_planning_updates_per_s(real("planning_updates_per_s"));
    s.set_episodes_total(count("episodes_total"));
    s.set_mean_reward(real("mean_reward"));
    s.set_mean_steps(real("mean_steps"));
    s.set_mean_collisions(real("mean_collisions"));
    s.set_success_rate(real("success_rate"));
    s.set_actors_alive(static_cast<uint32_t>(count("actors_alive")));
    s.set_dropped_total(count("dropped_total"));
    s.set_lost_total(count("lost_total"));
    s.set_epoch(count("epoch"));
    if (!std::isnan(real("eval_elapsed_s"))) {
      proto::GreedyEval* g = s.mutable_eval();
      g->set_elapsed_s(real("eval_elapsed_s"));
      g->set_table_version(count("eval_table_version"));
      g->set_episodes(static_cast<int32_t>(count("eval_episodes")));
      g->set_success_rate(real("eval_success_rate"));
      g->set_mean_collisions(real("eval_mean_collisions"));
      g->set_mean_steps(real("eval_mean_steps"));
      g->set_mean_reward(real("eval_mean_reward"));
    }
    if (!std::isnan(real("unix_time"))) s.set_unix_time(real("unix_time"));
    if (!bad.ok()) return bad;
    out.push_back(std::move(s));
  }
  return out;
}

std::string StatsCsv(const std::vector<proto::Stats>& stats) {
  std::string out = StatsCsvHeader();
  for (const proto::Stats& s : stats) out += StatsCsvRow(s);
  return out;
}

std::string StatsJson(const proto::Stats& s) {
  std::string out = absl::StrFormat(
      "{\"run_id\": \"%s\", \"elapsed_s\": %.3f, \"unix_time\": %.3f, \"epoch\": %d, "
      "\"table_version\": %d, "
      "\"transitions_total\": %d, \"transitions_per_s\": %.1f, "
      "\"planning_updates_per_s\": %.1f, \"episodes_total\": %d, \"actors_alive\": %d, "
      "\"dropped_total\": %d, \"lost_total\": %d, \"mean_reward\": %.4f, "
      "\"mean_steps\": %.2f, \"mean_collisions\": %.4f, \"success_rate\": %.4f, "
      "\"done\": %s, \"window_episodes\": %d, \"planning_updates_total\": %d, "
      "\"sends_refused\": %d, \"episodes_unverified\": %d, \"other_learners\": %d, "
      "\"quarantined\": [%s], \"dropped\": ",
      absl::CHexEscape(s.run_id()), s.elapsed_s(), s.unix_time(), s.epoch(), s.table_version(),
      s.transitions_total(), s.transitions_per_s(), s.planning_updates_per_s(), s.episodes_total(),
      s.actors_alive(), s.dropped_total(), s.lost_total(), s.mean_reward(), s.mean_steps(),
      s.mean_collisions(), s.success_rate(), s.done() ? "true" : "false", s.window_episodes(),
      s.planning_updates_total(), s.sends_refused(), s.episodes_unverified(), s.other_learners(),
      absl::StrJoin(s.quarantined(), ", "));
  // Drop counts by reason, sorted: {"decode": 3, …}.
  auto append_counts = [&out](const google::protobuf::Map<std::string, uint64_t>& counts) {
    std::vector<std::pair<std::string, uint64_t>> sorted(counts.begin(), counts.end());
    std::sort(sorted.begin(), sorted.end());
    out += "{";
    for (size_t i = 0; i < sorted.size(); ++i) {
      absl::StrAppendFormat(&out, "%s\"%s\": %d", i ? ", " : "", absl::CHexEscape(sorted[i].first),
                            sorted[i].second);
    }
    out += "}";
  };
  append_counts(s.dropped());
  out += ", \"actors\": [";
  for (int i = 0; i < s.actors_size(); ++i) {
    const proto::ActorStats& a = s.actors(i);
    absl::StrAppendFormat(&out,
                          "%s{\"actor_id\": %d, \"alive\": %s, \"last_seen_s\": %.2f, "
                          "\"policy_lag\": %d, \"transitions\": %d, \"lost\": %d, "
                          "\"episodes\": %d, \"processes\": %d, \"blocked_s\": %.3f, "
                          "\"batches\": %d, \"duplicates\": %d, \"foreign_readers\": %d, "
                          "\"dropped\": ",
                          i ? ", " : "", a.actor_id(), a.alive() ? "true" : "false",
                          a.last_seen_s(), a.policy_lag(), a.transitions(), a.lost(), a.episodes(),
                          a.processes(), a.blocked_s(), a.batches(), a.duplicates(),
                          a.foreign_readers());
    append_counts(a.dropped());
    out += "}";
  }
  out += "]";
  const proto::TableTraffic& t = s.tables_sent();
  absl::StrAppendFormat(&out,
                        ", \"tables_sent\": {\"keyframes\": %d, \"keyframe_bytes\": %d, "
                        "\"deltas\": %d, \"delta_bytes\": %d, \"delta_rows\": %d, "
                        "\"full_bytes\": %d}",
                        t.keyframes(), t.keyframe_bytes(), t.deltas(), t.delta_bytes(),
                        t.delta_rows(), t.full_bytes());
  if (s.has_eval()) {
    const proto::GreedyEval& g = s.eval();
    absl::StrAppendFormat(&out,
                          ", \"eval\": {\"elapsed_s\": %.3f, \"table_version\": %d, "
                          "\"episodes\": %d, \"success_rate\": %.4f, \"mean_collisions\": %.4f, "
                          "\"mean_steps\": %.2f, \"mean_reward\": %.4f, \"eval_seconds\": %.3f}",
                          g.elapsed_s(), g.table_version(), g.episodes(), g.success_rate(),
                          g.mean_collisions(), g.mean_steps(), g.mean_reward(), g.eval_seconds());
  }
  out += "}";
  return out;
}

absl::Status EpisodesCsv::Close() {
  out_.close();
  if (!out_) return absl::InternalError(absl::StrCat(path_, ": write failed"));
  return absl::OkStatus();
}

std::string TrajectoryCsv(const std::vector<TrajectoryStep>& steps, const GridMap& map) {
  std::string out = "step,robot_x,robot_y,patrol_x,patrol_y,action,event,patrolman";
  for (int i = 2; i <= map.NumPatrolmen(); ++i)
    absl::StrAppend(&out, ",patrol", i, "_x,patrol", i, "_y");
  out += "\n";
  for (const TrajectoryStep& s : steps) {
    const std::string action = s.action < 0 ? "-" : std::string(1, kActionNames[s.action]);
    const std::string event =
        s.action < 0 ? "start" : DescribeEvents(s.events, map.target_letters.data());
    const char* behaviour =
        s.patrol_behaviour == kNoBehaviour ? "-" : kPatrolBehaviourNames[s.patrol_behaviour];
    const Cell first = s.patrols.empty() ? Cell{-1, -1} : s.patrols[0];
    absl::StrAppend(&out, s.step, ",", s.robot.x, ",", s.robot.y, ",", first.x, ",", first.y, ",",
                    action, ",", event, ",", behaviour);
    for (size_t i = 1; i < s.patrols.size(); ++i) {
      absl::StrAppend(&out, ",", s.patrols[i].x, ",", s.patrols[i].y);
    }
    out += "\n";
  }
  return out;
}

std::string RiskCsv(const AgentTables* tables, const RiskStates& risk_states) {
  if (tables == nullptr || !tables->layout.risk) return "";
  std::string out = "dx,dy,state,max_q\n";
  const int d = risk_states.sensing_range();
  for (int dy = -d; dy <= d; ++dy) {
    for (int dx = -d; dx <= d; ++dx) {
      const int state = risk_states.Encode(dx, dy);
      if (state == 0 || (dx == 0 && dy == 0)) continue;
      absl::StrAppend(&out, dx, ",", dy, ",", state, ",", tables->risk.Max(state, 0), "\n");
    }
  }
  return out;
}

std::string ValuesCsv(const AgentTables* tables, const GridMap& map) {
  if (tables == nullptr || !tables->layout.layered) return "";
  std::string out = "layer,x,y,max_q\n";
  for (int layer = 0; layer < tables->layout.NumTables(); ++layer) {
    for (int cell = 0; cell < map.NumCells(); ++cell) {
      if (map.obstacle[cell]) continue;
      const Cell c = map.CellAt(cell);
      absl::StrAppend(&out, layer, ",", c.x, ",", c.y, ",", tables->main.Max(cell, layer), "\n");
    }
  }
  return out;
}

}  // namespace mndq
