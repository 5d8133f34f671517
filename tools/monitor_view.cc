#include "tools/monitor_view.h"

#include <algorithm>
#include <map>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace mndq {
namespace {

// Stats messages dropped, by reason: "3 decode 1 foreign 2".
std::string DroppedText(const DropCounts& dropped) {
  uint64_t total = 0;
  std::string out;
  for (const auto& [reason, n] : dropped) {
    if (__builtin_add_overflow(total, n, &total)) total = ~uint64_t{0};
    absl::StrAppend(&out, " ", reason, " ", Thousands(n));
  }
  return absl::StrCat(Thousands(total), out);
}

// Columns as wide as their widest cell: numbers to the right, words to the left (the first
// column of `left`), so that nothing shifts when a count gains a digit.
std::string Table(const std::vector<std::vector<std::string>>& rows,
                  const std::vector<bool>& left) {
  std::vector<size_t> width(left.size(), 0);
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (size_t c = 0; c < row.size(); ++c) {
      const std::string pad(width[c] - row[c].size(), ' ');
      absl::StrAppend(&line, c == 0 ? "" : "  ", left[c] ? row[c] + pad : pad + row[c]);
    }
    line.erase(line.find_last_not_of(' ') + 1);
    absl::StrAppend(&out, line, "\n");
  }
  return out;
}

// "123,456 of 1,000,000 (12.3%, ETA 1 min 10 s)"; the ETA from the rate of the last interval.
std::string Progress(double done, double limit, double rate, const std::string& done_text,
                     const std::string& limit_text) {
  std::string out = absl::StrCat(done_text, " of ", limit_text);
  const double share = std::min(1.0, done / limit);
  absl::StrAppendFormat(&out, " (%.1f%%", 100 * share);
  if (rate > 0 && done < limit) {
    absl::StrAppend(&out, ", ETA ", ShortDuration(absl::Seconds((limit - done) / rate)));
  }
  return out + ")";
}

}  // namespace

std::string Thousands(uint64_t n) {
  std::string digits = absl::StrCat(n), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out.push_back(',');
    out.push_back(digits[i]);
  }
  return out;
}

std::string ShortDuration(absl::Duration d) {
  const int64_t s = std::max<int64_t>(0, absl::ToInt64Seconds(d + absl::Milliseconds(500)));
  if (s >= 3600) return absl::StrFormat("%d h %02d min", s / 3600, s % 3600 / 60);
  if (s >= 60) return absl::StrFormat("%d min %02d s", s / 60, s % 60);
  return absl::StrFormat("%d s", s);
}

RunProgress ProgressOf(const proto::Stats& s, const proto::Stats* prev,
                       const proto::RunConfig& config) {
  RunProgress out;
  if (config.episodes() > 0) {
    const double dt = prev ? s.elapsed_s() - prev->elapsed_s() : 0;
    const double rate =
        dt > 0 ? (static_cast<double>(s.episodes_total()) - prev->episodes_total()) / dt
        : s.elapsed_s() > 0 ? s.episodes_total() / s.elapsed_s()
                            : 0;
    out.episodes = Progress(s.episodes_total(), config.episodes(), rate,
                            Thousands(s.episodes_total()), Thousands(config.episodes()));
  }
  if (config.max_seconds() > 0) {
    out.time =
        Progress(s.elapsed_s(), config.max_seconds(), 1, absl::StrFormat("%.0f s", s.elapsed_s()),
                 absl::StrFormat("%.0f s", config.max_seconds()));
  }
  return out;
}

std::string MonitorScreen(const MonitorInput& in) {
  const proto::Stats& s = in.stats;
  const proto::Stats* prev = in.previous ? &*in.previous : nullptr;
  const double dt = prev ? s.elapsed_s() - prev->elapsed_s() : 0;
  std::string out =
      absl::StrFormat("run %s%s   %.1f s\n", s.run_id(), s.done() ? "  (done)" : "", s.elapsed_s());
  if (in.config) {
    const proto::RunConfig& c = *in.config;
    absl::StrAppendFormat(&out, "%s on %s, seed %d, %s patrolman\n", c.algo(), c.map_path(),
                          c.seed(),
                          c.params().patrolman().empty() ? "scripted" : c.params().patrolman());
  }
  if (in.silent > absl::ZeroDuration()) {
    absl::StrAppendFormat(
        &out,
        "LEARNER SILENT      no stats for %s (the figures below are its last); %s\n"
        "                    waiting: a resumed learner, or a standby that takes over, is "
        "followed (Ctrl-C to stop watching)\n",
        ShortDuration(in.silent),
        in.learner_gone ? "its DDS participant is gone (killed, or cut off)"
                        : "its DDS participant is still there (busy, or paused)");
  }
  absl::StrAppendFormat(&out, "table version       %s  (learner epoch %d)\n",
                        Thousands(s.table_version()), s.epoch());
  absl::StrAppendFormat(&out, "transitions         %s  (%s/s)\n", Thousands(s.transitions_total()),
                        Thousands(static_cast<uint64_t>(s.transitions_per_s())));
  absl::StrAppendFormat(&out, "planning updates    %s/s\n",
                        Thousands(static_cast<uint64_t>(s.planning_updates_per_s())));
  const RunProgress progress = in.config ? ProgressOf(s, prev, *in.config) : RunProgress{};
  absl::StrAppendFormat(
      &out, "episodes            %s\n",
      progress.episodes.empty() ? Thousands(s.episodes_total()) : progress.episodes);
  if (!progress.time.empty()) {
    absl::StrAppendFormat(&out, "this learner's time %s\n", progress.time);
  }
  absl::StrAppendFormat(&out, "%-20sreward %.2f  steps %.1f  collisions %.3f  success %.1f%%\n",
                        absl::StrCat("last ", Thousands(s.window_episodes()), " episodes"),
                        s.mean_reward(), s.mean_steps(), s.mean_collisions(),
                        100 * s.success_rate());
  absl::StrAppendFormat(&out, "actors alive        %d\n", s.actors_alive());
  absl::StrAppendFormat(
      &out, "dropped             %s  lost %s  (stats messages dropped here: %s)\n",
      Thousands(s.dropped_total()), Thousands(s.lost_total()), DroppedText(in.dropped_here));
  for (const auto& [reason, count] : std::map(s.dropped().begin(), s.dropped().end())) {
    absl::StrAppendFormat(&out, "  %-12s %s\n", reason, Thousands(count));
  }
  if (s.has_eval()) {
    const proto::GreedyEval& g = s.eval();
    absl::StrAppendFormat(&out,
                          "greedy policy       success %.1f%%  collisions %.3f  steps %.1f  (%s "
                          "episodes on version %s, taken at %.1f s)\n",
                          100 * g.success_rate(), g.mean_collisions(), g.mean_steps(),
                          Thousands(g.episodes()), Thousands(g.table_version()), g.elapsed_s());
  }
  if (s.sends_refused() > 0) {
    absl::StrAppendFormat(&out,
                          "not sent            %s  (snapshots and stats larger than their limit)\n",
                          Thousands(s.sends_refused()));
  }
  if (s.episodes_unverified() > 0) {
    absl::StrAppendFormat(&out,
                          "unverified          %s  (episode records not counted: their start was "
                          "not seen)\n",
                          Thousands(s.episodes_unverified()));
  }
  if (s.quarantined_size() > 0) {
    absl::StrAppendFormat(&out,
                          "quarantined         %d process(es): 20 of their batches refused "
                          "within 1 s; their batches are dropped unread for 30 s\n",
                          s.quarantined_size());
  }
  for (const proto::ActorStats& a : s.actors()) {
    if (a.foreign_readers() == 0) continue;
    absl::StrAppendFormat(&out,
                          "WARNING             actor %d: %d reader(s) of its transitions are not "
                          "the learner's (without DDS Security one that never reads holds its "
                          "writes: see blocked)\n",
                          a.actor_id(), a.foreign_readers());
  }
  if (s.other_learners() > 0) {
    absl::StrAppendFormat(&out,
                          "WARNING             the learner sees %d other learner(s) of this run "
                          "(a second one started by mistake, or a rogue): actors follow one\n",
                          s.other_learners());
  }
  if (const auto it = in.dropped_here.find(std::string(DropReasonName(DropReason::kForeign)));
      it != in.dropped_here.end()) {
    absl::StrAppendFormat(&out,
                          "WARNING             %s stats messages of another process (DDS "
                          "participant %d) dropped: a second learner, or forged\n",
                          Thousands(it->second), in.foreign);
  }
  // Per actor; blocked is the share of the last interval it waited for the learner.
  std::map<uint32_t, double> blocked_before;
  if (prev) {
    for (const proto::ActorStats& a : prev->actors()) blocked_before[a.actor_id()] = a.blocked_s();
  }
  std::vector<std::vector<std::string>> rows = {{"actor", "alive", "last seen", "lag",
                                                 "transitions", "episodes", "lost", "blocked",
                                                 "dropped"}};
  for (const proto::ActorStats& a : s.actors()) {
    std::string blocked = "-";
    if (const auto it = blocked_before.find(a.actor_id()); it != blocked_before.end() && dt > 0) {
      blocked =
          absl::StrFormat("%.0f%%", 100 * std::clamp((a.blocked_s() - it->second) / dt, 0.0, 1.0));
    }
    rows.push_back({absl::StrCat(a.actor_id()), a.alive() ? "yes" : "no",
                    absl::StrFormat("%.1f s", a.last_seen_s()), Thousands(a.policy_lag()),
                    Thousands(a.transitions()), Thousands(a.episodes()), Thousands(a.lost()),
                    blocked,
                    DroppedText(DropCounts(a.dropped().begin(), a.dropped().end())) +
                        (a.processes() > 1 ? "  (id used by several processes)" : "")});
  }
  out += Table(rows, {false, true, false, false, false, false, false, false, true});
  return out;
}

}  // namespace mndq
