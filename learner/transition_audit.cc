#include "learner/transition_audit.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>

#include "common/agent/policy.h"
#include "common/agent/rewards.h"

namespace mndq {
namespace {

int AbsDiff(int a, int b) { return a > b ? a - b : b - a; }

// The events the task reward depends on (RewardsFor), as an index into a table of them.
int TaskRewardIndex(const StepEvents& e) {
  return int{e.bump} | int{e.caught} << 1 | int{e.collected} << 2 | int{e.success} << 3;
}

}  // namespace

TransitionAudit::TransitionAudit(const RunSetup& setup)
    : setup_(setup),
      map_(setup.map()),
      layout_(setup.layout()),
      terrain_(*setup.terrain()),
      patrol_states_(setup.params().observation_radius),
      risk_observed_(setup.variant().risk && setup.map().HasPatrolman()),
      num_actions_(setup.params().NumActions()),
      max_steps_(setup.params().max_steps),
      start_cell_(map_.Index(map_.robot_start)),
      exit_cell_(map_.Index(map_.exit)),
      several_(map_.NumPatrolmen() > 1),
      all_targets_((uint32_t{1} << map_.NumTargets()) - 1) {
  const int cells = map_.NumCells();
  move_.assign(static_cast<size_t>(cells) * kNumActions, -1);
  for (int c = 0; c < cells; ++c) {
    const Cell at = map_.CellAt(c);
    for (int a = 0; a < kNumActions; ++a) {
      const Cell to{at.x + kActionDx[a], at.y + kActionDy[a]};
      if (map_.IsFree(to)) move_[static_cast<size_t>(c) * kNumActions + a] = map_.Index(to);
    }
  }
  // RewardsFor's task reward of every combination of those events: the same doubles the
  // actor's AddStep adds, looked up instead of computed per step.
  for (int i = 0; i < kTaskRewards; ++i) {
    const StepEvents e{.bump = (i & 1) != 0,
                       .caught = (i & 2) != 0,
                       .collected = (i & 4) != 0,
                       .success = (i & 8) != 0};
    task_reward_[i] = RewardsFor(e, setup.params(), layout_.num_targets).task;
  }
  target_at_.assign(cells, -1);
  for (int t = 0; t < map_.NumTargets(); ++t) target_at_[map_.Index(map_.targets[t])] = t;
  // The observation at an episode's start, as the actor's Observer makes it.
  GridWorld env(setup.terrain(), setup.params(), Rng(0, 0, Stream::kEnvironment));
  Observer observer(setup.variant().risk, setup.risk_states());
  start_risk_ = observer.Observe(env).risk;
  // For each cell and risk state: how near the patrolman's start the nearest patrolman cell
  // that state stands for is (the patrolman is there no sooner than after that many steps).
  const int states = layout_.num_risk_states;
  risk_distance_.resize(states);
  for (int s = 0; s < states; ++s) risk_distance_[s] = setup.risk_states().Distance(s);
  risk_reach_.assign(static_cast<size_t>(cells) * states, Terrain::kUnreachable);
  for (int c = 0; c < cells; ++c) {
    risk_reach_[static_cast<size_t>(c) * states] = 0;  // not seen: anywhere
    if (!risk_observed_ || map_.obstacle[c]) continue;
    const int d_max = setup.params().sensing_range;
    const Cell at = map_.CellAt(c);
    for (int dy = -d_max; dy <= d_max; ++dy) {
      for (int dx = std::abs(dy) - d_max; dx <= d_max - std::abs(dy); ++dx) {
        const Cell pc{at.x + dx, at.y + dy};
        if (!map_.IsFree(pc)) continue;
        const int p = map_.Index(pc);
        const int s = SeenRisk(c, p);
        const int reach = terrain_.StartDistance(p);
        if (s == 0 || reach == Terrain::kUnreachable) continue;
        uint16_t& r = risk_reach_[static_cast<size_t>(c) * states + s];
        r = std::min(r, static_cast<uint16_t>(reach));
      }
    }
  }
}

int TransitionAudit::SeenRisk(int robot, int patrol) const {
  if (!risk_observed_) return 0;
  const int w = map_.width;
  const int dx = patrol % w - robot % w, dy = patrol / w - robot / w;
  if (std::abs(dx) + std::abs(dy) > setup_.params().sensing_range) return 0;
  if (!terrain_.LineOfSight(robot, patrol)) return 0;
  return setup_.risk_states().Encode(dx, dy);
}

bool TransitionAudit::NoFarther(int seen, int of) const {
  return of == 0 || (seen != 0 && risk_distance_[seen] <= risk_distance_[of]);
}

bool TransitionAudit::PlainStep(const Transition& t, int step) const {
  // A move onto a free cell that is no target and not the exit, or a stay; nothing caught.
  const StepEvents& e = t.events;
  const int to = move_[static_cast<size_t>(t.cell) * kNumActions + t.action];
  if (to < 0 || t.next_cell != to || t.action >= num_actions_ || target_at_[to] >= 0 ||
      to == exit_cell_ || t.next_mask != t.mask) {
    return false;
  }
  if (e.bump | e.caught | e.collected | e.entered_exit | e.success | (e.entered_target != -1)) {
    return false;
  }
  if (e.approached && (t.risk == 0 || t.next_risk == 0)) return false;
  if (step > 0 ? step > max_steps_ || e.timeout != (step == max_steps_) : e.timeout) return false;
  if (!layout_.layered) {
    if (t.layer != 0) return false;
  } else if (t.mask == all_targets_ ? t.layer != layout_.ExitLayer()
                                    : t.layer >= layout_.num_targets || (t.mask >> t.layer & 1u)) {
    return false;
  }
  if (!risk_observed_) return (t.risk | t.next_risk) == 0;
  const size_t states = layout_.num_risk_states;
  const int reach = risk_reach_[t.cell * states + t.risk];
  const int next_reach = risk_reach_[t.next_cell * states + t.next_risk];
  if (step > 0 ? reach > step - 1 || next_reach > step
               : reach == Terrain::kUnreachable || next_reach == Terrain::kUnreachable) {
    return false;
  }
  if (risk_distance_[t.next_risk] == 0) return false;  // together: caught
  return t.risk == 0 || t.next_risk == 0 || several_ ||
         AbsDiff(risk_distance_[t.risk], risk_distance_[t.next_risk]) <= (to != t.cell ? 2 : 1);
}

absl::string_view TransitionAudit::ImpossiblePatrol(const Transition& t) const {
  const int w = map_.width;
  // The patrolman's cell from its state (the robot's offset from it), or -1 off the map.
  auto patrol_cell = [&](int robot, int state) {
    int dx = 0, dy = 0;
    patrol_states_.Decode(state, &dx, &dy);
    const Cell c{robot % w - dx, robot / w - dy};
    const double r_o = setup_.params().observation_radius;
    if (!map_.IsFree(c) || dx * dx + dy * dy > r_o * r_o) return -1;
    return map_.Index(c);
  };
  if (!map_.HasPatrolman()) return "a patrolman's decision on a map without one";
  const int before = patrol_cell(t.cell, t.patrol.state);
  if (before < 0) return "a patrolman's decision off the map or beyond its view";
  if (risk_observed_ && (several_ ? !NoFarther(t.risk, SeenRisk(t.cell, before))
                                  : SeenRisk(t.cell, before) != t.risk)) {
    return "a patrolman's decision where the robot did not see it";
  }
  if (t.patrol.next_state == 0) return {};
  const int after = patrol_cell(t.next_cell, t.patrol.next_state);
  if (after < 0) return "a patrolman's next state off the map or beyond its view";
  if (std::abs(after % w - before % w) + std::abs(after / w - before / w) > 1) {
    return "a patrolman that moved more than one cell";
  }
  if (risk_observed_ && (several_ ? !NoFarther(t.next_risk, SeenRisk(t.next_cell, after))
                                  : SeenRisk(t.next_cell, after) != t.next_risk)) {
    return "a patrolman's next state where the robot did not see it";
  }
  return {};
}

absl::string_view TransitionAudit::Impossible(const Transition& t, int step) const {
  const absl::string_view why = ImpossibleStep(t, step);
  if (!why.empty() || t.patrol.state == 0) return why;
  return ImpossiblePatrol(t);
}

absl::string_view TransitionAudit::ImpossibleStep(const Transition& t, int step) const {
  if (PlainStep(t, step)) return {};
  const StepEvents& e = t.events;
  // The move (GridWorld::Step): blocked means a bump and the robot stays.
  const int to = move_[static_cast<size_t>(t.cell) * kNumActions + t.action];
  if (t.action >= num_actions_) return "an action the run does not have";
  if (e.bump != (to < 0)) return to < 0 ? "a blocked move without a bump" : "a bump on a free move";
  if (t.next_cell != (to < 0 ? t.cell : to)) return "a next cell the action does not reach";
  const bool moved = t.next_cell != t.cell;
  // Targets and the mask.
  const int target = moved ? target_at_[t.next_cell] : -1;
  if (e.entered_target != target) return "a target entered off its cell";
  const uint32_t bit = target >= 0 ? uint32_t{1} << target : 0;
  if (e.collected != (target >= 0 && !(t.mask & bit))) {
    return e.collected ? "a target collected twice" : "a target entered but not collected";
  }
  if (t.next_mask != (t.mask | bit)) return "a next mask that is not the mask plus the target";
  // The exit, success and timeout.
  const bool exit = moved && t.next_cell == exit_cell_;
  if (e.entered_exit != exit) return "the exit entered off its cell";
  if (e.success != (exit && t.next_mask == all_targets_)) {
    return e.success ? "success without the exit and every target" : "success not claimed";
  }
  if (e.timeout && e.success) return "timeout with success";
  if (step > 0) {
    if (step > max_steps_) return "a step after max_steps";
    if (e.timeout != (!e.success && step == max_steps_)) return "a timeout not at max_steps";
  }
  // The layer (Policy::ChooseLayer, eq. 6).
  if (!layout_.layered) {
    if (t.layer != 0) return "a layer in a flat layout";
  } else if (t.mask == all_targets_ ? t.layer != layout_.ExitLayer()
                                    : t.layer >= layout_.num_targets || (t.mask >> t.layer & 1u)) {
    return "a layer the mask rules out";
  }
  // Risk states and caught.
  if (e.approached && (t.risk == 0 || t.next_risk == 0)) {
    return "the patrolman seen to come nearer while unseen";
  }
  if (!risk_observed_) {
    if (t.risk != 0 || t.next_risk != 0) return "a risk state where nothing can be seen";
  } else {
    const size_t states = layout_.num_risk_states;
    const int reach = risk_reach_[t.cell * states + t.risk];
    const int next_reach = risk_reach_[t.next_cell * states + t.next_risk];
    if (reach == Terrain::kUnreachable || next_reach == Terrain::kUnreachable) {
      return "a risk state no patrolman cell gives";
    }
    if (step > 0 && (reach > step - 1 || next_reach > step)) {
      return "a risk state the patrolman cannot reach by this step";
    }
    // One patrolman moves one cell a step; with several the nearest seen may be another one.
    if (!several_ && t.risk != 0 && t.next_risk != 0 &&
        AbsDiff(risk_distance_[t.risk], risk_distance_[t.next_risk]) > (moved ? 2 : 1)) {
      return "a risk distance that changes faster than two moves";
    }
    const bool together = risk_distance_[t.next_risk] == 0;
    if (together && !e.caught) return "on the patrolman's cell but not caught";
    // Swapped cells: the patrolman was where the robot went, and is where it came from.
    const bool swapped = several_ ? moved && NoFarther(t.risk, SeenRisk(t.cell, t.next_cell)) &&
                                        NoFarther(t.next_risk, SeenRisk(t.next_cell, t.cell))
                                  : moved && t.risk == SeenRisk(t.cell, t.next_cell) &&
                                        t.next_risk == SeenRisk(t.next_cell, t.cell);
    if (e.caught && !together && !swapped) {
      return "caught away from the patrolman";
    }
  }
  if (e.caught) {
    if (!map_.HasPatrolman()) return "caught on a map without a patrolman";
    if (step > 0 && terrain_.StartDistance(t.next_cell) > step) {
      return "caught where the patrolman cannot be by this step";
    }
  }
  return {};
}

absl::string_view TransitionAudit::CheckRecord(const EpisodeTrack& track, const Transition& t,
                                               const EpisodeSummary& r, bool* verified) const {
  *verified = false;
  if (r.targets != std::popcount(t.next_mask)) return "a record with other targets";
  if (r.success != t.events.success) return "a record with another success";
  if (track.from_start) {
    if (r.steps != track.steps) return "a record with other steps";
    if (r.collisions != track.collisions) return "a record with other collisions";
    // The same doubles added in the same order as the actor's AddStep: equal, but for a
    // build that rounds otherwise.
    if (!(std::abs(r.reward - track.reward) <= 1e-9 * std::max(1.0, std::abs(track.reward)))) {
      return "a record with another reward";
    }
    *verified = true;
    return {};
  }
  // Seen from a gap on: at least what was seen, the rest possible.
  if (r.steps < track.steps || r.collisions < track.collisions ||
      r.collisions - track.collisions > 2 * (r.steps - track.steps)) {
    return "a record with fewer steps or collisions than seen";
  }
  if (t.events.timeout && r.steps != max_steps_) return "a timeout record not at max_steps";
  return {};
}

std::optional<DropReason> TransitionAudit::Audit(uint64_t seq, DecodedBatch* batch,
                                                 EpisodeTrack* track) {
  using Position = EpisodeTrack::Position;
  EpisodeTrack k = *track;
  if (seq != k.last_seq + 1) k.position = Position::kUnknown;
  k.last_seq = seq;
  auto refuse = [&](DropReason why, absl::string_view what) -> std::optional<DropReason> {
    refusal_ = what;
    return why;
  };
  std::vector<EpisodeSummary>& records = batch->episodes;
  size_t next_record = 0, kept = 0;
  uint64_t unverified = 0;
  const Transition* prev = nullptr;  // the previous transition of this batch
  for (const Transition& t : batch->transitions) {
    // On its own first (its step number known when the episode was seen from its start),
    // then as the next step of the sender's stream.
    const bool starts = k.position == Position::kEpisodeStart;
    const int step = starts                                               ? 1
                     : k.position == Position::kInEpisode && k.from_start ? k.steps + 1
                                                                          : 0;
    if (const absl::string_view why = Impossible(t, step); !why.empty()) {
      return refuse(DropReason::kImpossible, why);
    }
    switch (k.position) {
      case Position::kEpisodeStart:
        if (t.cell != start_cell_ || t.mask != 0 || t.risk != start_risk_) {
          return refuse(DropReason::kImpossible, "an episode that does not begin at the start");
        }
        k = {.last_seq = k.last_seq,
             .position = Position::kInEpisode,
             .from_start = true,
             .last = {}};
        break;
      case Position::kInEpisode: {
        const Transition& last = prev != nullptr ? *prev : k.last;
        if (t.cell != last.next_cell || t.mask != last.next_mask || t.risk != last.next_risk) {
          return refuse(DropReason::kImpossible, "a step that does not begin where the last ended");
        }
        if (t.layer != last.layer && !Policy::LayerCompleted(layout_, last.layer, last.events)) {
          return refuse(DropReason::kImpossible, "a layer changed before it was completed");
        }
        break;
      }
      case Position::kUnknown:
        k = {.last_seq = k.last_seq,
             .position = Position::kInEpisode,
             .from_start = false,
             .last = {}};
        break;
    }
    ++k.steps;
    k.collisions += t.events.Collisions();
    k.reward += task_reward_[TaskRewardIndex(t.events)];
    if (k.steps > max_steps_) return refuse(DropReason::kImpossible, "a step after max_steps");
    prev = &t;
    if (!t.events.Done()) continue;
    if (next_record == records.size()) {
      return refuse(DropReason::kEpisode, "an episode that ended without its record");
    }
    bool verified = false;
    if (const absl::string_view why = CheckRecord(k, t, records[next_record], &verified);
        !why.empty()) {
      return refuse(DropReason::kEpisode, why);
    }
    if (verified) {
      records[kept++] = records[next_record];
    } else {
      ++unverified;
    }
    ++next_record;
    k.position = Position::kEpisodeStart;
  }
  if (next_record != records.size()) {
    return refuse(DropReason::kEpisode, "a record of no episode that ended in the batch");
  }
  if (prev != nullptr) k.last = *prev;
  records.resize(kept);
  episodes_unverified_ += unverified;
  *track = k;
  return std::nullopt;
}

}  // namespace mndq
