// The learner's check of every decoded transition against its own copy of the run (issue 11,
// item 2; proto/README.md "Validation"): what GridWorld::Step (common/env/grid_world.h) and
// RunEpisode (common/agent/episode.h) can produce, and nothing else. DecodeBatch has already
// checked that every index is in range; this checks that the transitions could have happened.
//
// What a transition must satisfy on its own (the map, the action and the mask decide it):
// - the next cell is the cell plus the action's move, or the cell itself with a bump exactly
//   when that move leaves the map or hits an obstacle (stay: the same cell, no bump);
// - a target is entered only by moving onto its cell, collected (the event and the next
//   mask's new bit) only there and only if not in the mask; the next mask is the mask plus
//   that bit, nothing else (so masks never lose bits);
// - the exit is entered only by moving onto it, success only there with every target in the
//   next mask; timeout never with success, and (step known, below) exactly at max_steps;
// - the layer (layered variants, eq. 6): an uncollected target's, the exit layer exactly when
//   every target is collected; a flat layout has layer 0;
// - risk states (eq. 7–9): 0 where the variant has no risk or the map no patrolman; else one
//   that some free cell, reachable by the patrolman and in the robot's sight, encodes;
//   between S_e and S'_e the distance changes by at most 2 (1 after a bump or stay); S'_e at
//   distance 0 means caught; caught otherwise only as a swap of cells, which S_e and S'_e
//   show exactly; no patrolman, no caught.
// What the sender's stream must satisfy (an EpisodeTrack per actor process, in order):
// - each transition starts where the one before ended (cell, mask, S_e), and keeps its layer
//   unless the one before completed it (Policy::LayerCompleted); after an episode's last step
//   the next starts at the robot's start with mask 0 and the start's S_e;
// - within an episode seen from its first step (its step number known): timeout exactly at
//   step max_steps, no step after it, the patrolman (who starts on its cell and moves at most
//   one cell a step) no further from its start than the step number where S_e or caught says
//   it is;
// - each episode record matches the episode that ended in the same batch, in order (an
//   actor sends a record with the batch that holds the episode's last step): steps,
//   collisions (bumps + caught, EpisodeSummary), targets, success and the task reward
//   (RewardsFor summed in step order: the same doubles the actor added, so equal exactly).
//   A record whose episode started before what this learner saw of the stream (a lost batch,
//   or a learner resumed mid-episode) is unverifiable: it must agree with what was seen
//   (targets, success, at least the steps and collisions seen) and is then not counted
//   (episodes_unverified), never taken.
// What it cannot check: where the patrolman is and how it moves (its patrol and its
// Bernoulli tracking are the environment's own stream, which the learner does not run), so a
// caught left out, a caught or S_e that a possible patrolman position explains, or an episode
// played honestly with a chosen policy all pass; a risk state 0 (not seen) is possible
// anywhere but at the episode's start; which layer eq. (6) chose when several are open (it
// depends on the actor's table version); and anything of a sender that sends honest
// transitions. A forged batch that replays another actor's real stream under its own
// incarnation is item 3's (the DDS writer's identity).
#ifndef MNDQ_LEARNER_TRANSITION_AUDIT_H_
#define MNDQ_LEARNER_TRANSITION_AUDIT_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "absl/strings/string_view.h"
#include "common/agent/transition.h"
#include "common/run/run_setup.h"
#include "common/wire/drop_reason.h"
#include "common/wire/wire.h"

namespace mndq {

// What the audit knows of one sender's (actor process's) stream; small and copyable, kept with
// the learner's state of that process, so it is bounded and forgotten with it. Not in
// checkpoints: a resumed learner knows nothing of the episodes in progress.
struct EpisodeTrack {
  enum class Position : uint8_t {
    kEpisodeStart,  // the next transition is the first step of an episode
    kInEpisode,     // the next transition follows `last`
    kUnknown,       // after a gap: the next transition follows something not seen
  };
  uint64_t last_seq = 0;  // of the sender's last batch taken; 0: none
  Position position = Position::kEpisodeStart;
  bool from_start = false;  // the current episode was seen from its first step
  int steps = 0;            // of the current episode, as seen (from its start or the gap)
  int collisions = 0;
  double reward = 0;
  Transition last;  // the previous transition (kInEpisode)
};

class TransitionAudit {
 public:
  // The setup must outlive the audit.
  explicit TransitionAudit(const RunSetup& setup);

  // Checks the batch `seq` of the sender whose stream `track` follows. nullopt: every
  // transition is possible and every record consistent; `track` moves on, and
  // `batch->episodes` keeps the verified records only (the unverifiable ones are counted).
  // Else the reason to drop the batch whole (kImpossible, kEpisode) and `track` is untouched;
  // refusal() says what failed. A `seq` that does not follow `track` is a gap (lost or
  // dropped batches): the stream is followed again from the next episode start it shows.
  std::optional<DropReason> Audit(uint64_t seq, DecodedBatch* batch, EpisodeTrack* track);

  // Empty when the transition could have happened; else what makes it impossible. `step`:
  // its step number in its episode (1 for the first), 0 when not known.
  absl::string_view Impossible(const Transition& t, int step) const;

  // What the last refused batch failed on.
  absl::string_view refusal() const { return refusal_; }
  // Records taken without being verified: counted, never taken (since this learner started).
  uint64_t episodes_unverified() const { return episodes_unverified_; }

 private:
  // The common step, checked quickly: true only when Impossible's every rule holds for a move
  // or stay that enters nothing and is not caught (anything else takes the full check).
  bool PlainStep(const Transition& t, int step) const;
  // The record of an episode that ends with `t`, against what `track` saw of it; empty when
  // consistent (`*verified`: it was seen whole and matches exactly).
  absl::string_view CheckRecord(const EpisodeTrack& track, const Transition& t,
                                const EpisodeSummary& record, bool* verified) const;
  // The risk state a robot on `robot` observes of a patrolman on `patrol` (Observer).
  int SeenRisk(int robot, int patrol) const;
  // With several patrolmen the robot's S_e is the nearest one it sees, not necessarily the one a
  // check is about: whether risk state `seen` is no farther than `of` (the state that one
  // would give; anything when it gives 0, unseen).
  bool NoFarther(int seen, int of) const;
  // Impossible's rules of the robot's step (all but the patrolman's decision).
  absl::string_view ImpossibleStep(const Transition& t, int step) const;
  // Empty when the patrolman's decision in `t` (it saw the robot) could have happened: it stood
  // on a free cell within r_o of the robot, where the robot observed it as t.risk, and after the
  // step at most one cell away, observed as t.next_risk.
  absl::string_view ImpossiblePatrol(const Transition& t) const;

  const RunSetup& setup_;
  const GridMap& map_;
  const TableLayout& layout_;
  const Terrain& terrain_;
  PatrolStates patrol_states_;
  bool risk_observed_;  // the variant observes S_e and the map has a patrolman
  int num_actions_;
  int max_steps_;
  int start_cell_;
  int start_risk_;
  int exit_cell_;
  bool several_;  // the map has more than one patrolman
  uint32_t all_targets_;
  static constexpr int kTaskRewards = 16;  // bump, caught, collected, success
  double task_reward_[kTaskRewards];
  std::vector<int32_t> move_;         // [cell · kNumActions + action]: next cell, -1 a bump
  std::vector<int8_t> target_at_;     // [cell]: target index or -1
  std::vector<int> risk_distance_;    // [S_e]: RiskStates::Distance, -1 for 0 (not seen)
  std::vector<uint16_t> risk_reach_;  // [cell · num_risk_states + S_e]: see Impossible
  absl::string_view refusal_;
  uint64_t episodes_unverified_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_LEARNER_TRANSITION_AUDIT_H_
