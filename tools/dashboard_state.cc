#include "tools/dashboard_state.h"

#include <cmath>
#include <map>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/run/run_files.h"
#include "tools/monitor_view.h"

namespace mndq {
namespace {

// A JSON string literal of `s`.
std::string Quoted(absl::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          absl::StrAppendFormat(&out, "\\u%04x", static_cast<unsigned char>(c));
        } else {
          out.push_back(c);
        }
    }
  }
  return out + "\"";
}

// A Prometheus label value (the exposition format's escapes: \\, \", \n).
std::string Label(absl::string_view s) {
  std::string out;
  for (const char c : s) {
    if (c == '\\' || c == '"') out.push_back('\\');
    if (c == '\n') {
      out += "\\n";
    } else {
      out.push_back(c);
    }
  }
  return out;
}

constexpr const char* kHistoryColumns =
    "[\"elapsed_s\", \"epoch\", \"unix_time\", \"transitions_total\", \"transitions_per_s\", "
    "\"planning_updates_per_s\", \"episodes_total\", \"mean_reward\", \"mean_steps\", "
    "\"mean_collisions\", \"success_rate\", \"eval_success_rate\", \"eval_mean_collisions\"]";

std::string HistoryRow(const proto::Stats& s) {
  return absl::StrFormat(
      "[%.3f, %d, %.3f, %d, %.1f, %.1f, %d, %.4f, %.2f, %.4f, %.4f, %s, %s]", s.elapsed_s(),
      s.epoch(), s.unix_time(), s.transitions_total(), s.transitions_per_s(),
      s.planning_updates_per_s(), s.episodes_total(), s.mean_reward(), s.mean_steps(),
      s.mean_collisions(), s.success_rate(),
      s.has_eval() ? absl::StrFormat("%.4f", s.eval().success_rate()) : "null",
      s.has_eval() ? absl::StrFormat("%.4f", s.eval().mean_collisions()) : "null");
}

// A JSON number: null for what JSON cannot hold (NaN, infinities).
std::string Number(double v) { return std::isfinite(v) ? absl::StrFormat("%.17g", v) : "null"; }

}  // namespace

void DashboardState::SetRunId(const std::string& run_id) {
  absl::MutexLock lock(&mu_);
  run_id_ = run_id;
}

void DashboardState::AddStats(const proto::Stats& stats) {
  absl::MutexLock lock(&mu_);
  run_id_ = stats.run_id();
  if (stats_ && stats_->epoch() == stats.epoch() && stats_->elapsed_s() < stats.elapsed_s()) {
    previous_ = std::move(stats_);
  } else {
    previous_.reset();
  }
  stats_ = stats;
  history_.push_back(HistoryRow(stats));
  if (history_.size() > kMaxHistory) {
    // Thin the older half: every other row goes, so the curve keeps its whole span.
    std::deque<std::string> kept;
    const size_t half = history_.size() / 2;
    for (size_t i = 0; i < history_.size(); ++i) {
      if (i >= half || i % 2 == 0) kept.push_back(std::move(history_[i]));
    }
    history_ = std::move(kept);
  }
  ++update_;
}

void DashboardState::SetConfig(const proto::RunConfig& config) {
  absl::MutexLock lock(&mu_);
  config_ = config;
  ++update_;
}

void DashboardState::SetSilent(absl::Duration silent, bool gone) {
  absl::MutexLock lock(&mu_);
  if (silent == silent_ && gone == gone_) return;
  silent_ = silent;
  gone_ = gone;
  ++update_;
}

void DashboardState::SetPolicy(std::optional<uint64_t> table_version, std::string trajectory_csv,
                               std::string risk_csv, std::string values_csv) {
  std::string json = absl::StrCat(
      "{\"table_version\": ", table_version ? absl::StrCat(*table_version) : "null",
      ", \"trajectory_csv\": ", Quoted(trajectory_csv), ", \"risk_csv\": ", Quoted(risk_csv),
      ", \"values_csv\": ", Quoted(values_csv), "}");
  absl::MutexLock lock(&mu_);
  policy_ = std::move(json);
  ++update_;
}

std::string DashboardState::Json() const {
  absl::MutexLock lock(&mu_);
  std::string config = "null";
  if (config_) {
    const proto::RunConfig& c = *config_;
    config =
        absl::StrCat("{\"algo\": ", Quoted(c.algo()), ", \"map_path\": ", Quoted(c.map_path()),
                     ", \"map_text\": ", Quoted(c.map_text()), ", \"seed\": ", c.seed(),
                     ", \"episodes\": ", c.episodes(),
                     ", \"max_seconds\": ", Number(c.max_seconds()), ", \"patrolman\": ",
                     Quoted(c.params().patrolman().empty() ? "scripted" : c.params().patrolman()),
                     ", \"stats_interval_ms\": ", c.settings().stats_interval_ms(), "}");
  }
  std::string progress = "null";
  if (config_ && stats_) {
    const RunProgress p = ProgressOf(*stats_, previous_ ? &*previous_ : nullptr, *config_);
    progress =
        absl::StrCat("{\"episodes\": ", Quoted(p.episodes), ", \"time\": ", Quoted(p.time), "}");
  }
  return absl::StrCat(
      "{\"run_id\": ", Quoted(run_id_), ", \"update\": ", update_, ", \"config\": ", config,
      ", \"stats\": ", stats_ ? StatsJson(*stats_) : "null", ", \"progress\": ", progress,
      ", \"history\": {\"columns\": ", kHistoryColumns, ", \"rows\": [",
      absl::StrJoin(history_, ", "), "]}",
      ", \"silent_s\": ", absl::StrFormat("%.1f", absl::ToDoubleSeconds(silent_)),
      ", \"learner_gone\": ", gone_ ? "true" : "false",
      ", \"policy\": ", policy_.empty() ? "null" : policy_, "}\n");
}

std::string DashboardState::Metrics() const {
  absl::MutexLock lock(&mu_);
  std::string out;
  const std::string run = absl::StrCat("run_id=\"", Label(run_id_), "\"");
  auto metric = [&](const char* name, const char* type, const char* help,
                    const std::vector<std::pair<std::string, double>>& samples) {
    absl::StrAppend(&out, "# HELP ", name, " ", help, "\n# TYPE ", name, " ", type, "\n");
    for (const auto& [labels, value] : samples) {
      absl::StrAppendFormat(&out, "%s{%s%s} %.17g\n", name, run, labels, value);
    }
  };
  metric("mndq_learner_silent_seconds", "gauge",
         "Seconds since the learner's last stats message (0 while it sends them).",
         {{"", absl::ToDoubleSeconds(silent_)}});
  if (!stats_) return out;
  const proto::Stats& s = *stats_;
  metric("mndq_transitions_total", "counter", "Real transitions the learner applied.",
         {{"", static_cast<double>(s.transitions_total())}});
  metric("mndq_planning_updates_total", "counter",
         "Simulated (Dyna) updates since the learner started.",
         {{"", static_cast<double>(s.planning_updates_total())}});
  metric("mndq_episodes_total", "counter", "Episodes finished, all actors, verified.",
         {{"", static_cast<double>(s.episodes_total())}});
  metric("mndq_lost_batches_total", "counter", "Batches missing from actors' sequences.",
         {{"", static_cast<double>(s.lost_total())}});
  std::vector<std::pair<std::string, double>> dropped;
  for (const auto& [reason, n] : std::map(s.dropped().begin(), s.dropped().end())) {
    dropped.push_back({absl::StrCat(",reason=\"", Label(reason), "\""), static_cast<double>(n)});
  }
  metric("mndq_dropped_total", "counter", "Messages the learner refused, by reason.", dropped);
  metric("mndq_table_version", "gauge", "Versions of the tables broadcast.",
         {{"", static_cast<double>(s.table_version())}});
  metric("mndq_epoch", "gauge", "The learner's segment (+1 per resume or takeover).",
         {{"", static_cast<double>(s.epoch())}});
  metric("mndq_transitions_per_second", "gauge", "Over the last stats interval.",
         {{"", s.transitions_per_s()}});
  metric("mndq_actors_alive", "gauge", "Actors whose last batch is at most 3 s old.",
         {{"", static_cast<double>(s.actors_alive())}});
  metric("mndq_success_rate", "gauge", "Over the last 100 training episodes.",
         {{"", s.success_rate()}});
  if (s.has_eval()) {
    metric("mndq_greedy_success_rate", "gauge", "The newest background greedy evaluation.",
           {{"", s.eval().success_rate()}});
    metric("mndq_greedy_mean_collisions", "gauge", "The newest background greedy evaluation.",
           {{"", s.eval().mean_collisions()}});
  }
  std::vector<std::pair<std::string, double>> alive, transitions, lag, blocked, lost;
  for (const proto::ActorStats& a : s.actors()) {
    const std::string l = absl::StrCat(",actor=\"", a.actor_id(), "\"");
    alive.push_back({l, a.alive() ? 1.0 : 0.0});
    transitions.push_back({l, static_cast<double>(a.transitions())});
    lag.push_back({l, static_cast<double>(a.policy_lag())});
    blocked.push_back({l, a.blocked_s()});
    lost.push_back({l, static_cast<double>(a.lost())});
  }
  metric("mndq_actor_alive", "gauge", "1 while the actor's last batch is at most 3 s old.", alive);
  metric("mndq_actor_transitions", "gauge", "Transitions the actor contributed.", transitions);
  metric("mndq_actor_policy_lag", "gauge", "Table versions behind, in its last batch.", lag);
  metric("mndq_actor_blocked_seconds", "gauge", "Seconds it waited for the learner, in all.",
         blocked);
  metric("mndq_actor_lost_batches", "gauge", "Batches missing from its sequence.", lost);
  return out;
}

uint64_t DashboardState::update() const {
  absl::MutexLock lock(&mu_);
  return update_;
}

uint64_t DashboardState::WaitForUpdate(uint64_t seen, absl::Duration timeout) const {
  absl::MutexLock lock(&mu_);
  auto changed = [this, seen]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return update_ != seen; };
  mu_.AwaitWithTimeout(absl::Condition(&changed), timeout);
  return update_;
}

bool LoopbackHost(absl::string_view host) {
  if (host.empty()) return true;
  absl::string_view name = host, port;
  if (absl::StartsWith(host, "[")) {  // [v6 address]:port
    const size_t end = host.find(']');
    if (end == absl::string_view::npos) return false;
    name = host.substr(0, end + 1);
    port = host.substr(end + 1);
  } else if (const size_t colon = host.rfind(':'); colon != absl::string_view::npos) {
    name = host.substr(0, colon);
    port = host.substr(colon);
  }
  if (!port.empty()) {
    if (port.size() < 2 || port.size() > 6 || port[0] != ':') return false;
    for (char c : port.substr(1)) {
      if (c < '0' || c > '9') return false;
    }
  }
  return name == "127.0.0.1" || absl::EqualsIgnoreCase(name, "localhost") || name == "[::1]";
}

}  // namespace mndq
