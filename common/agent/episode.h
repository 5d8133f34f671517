// One episode of acting in the grid world with a policy over a set of tables. Training,
// evaluation and (later) the distributed actors all run episodes through this one loop; what
// happens to each transition is the caller's `on_step`.
#ifndef MNDQ_COMMON_AGENT_EPISODE_H_
#define MNDQ_COMMON_AGENT_EPISODE_H_

#include "absl/functional/function_ref.h"
#include "common/agent/agent_tables.h"
#include "common/agent/policy.h"
#include "common/agent/transition.h"
#include "common/env/grid_world.h"

namespace mndq {

struct EpisodeSummary {
  double reward = 0;  // task reward summed over the episode
  int steps = 0;
  int collisions = 0;  // bumps + caught (Table 2)
  int targets = 0;     // targets collected
  bool success = false;
  bool completed = true;  // false when on_step stopped the episode early
  GameTally game = {};    // the MNE policy's decisions (mndq, qlearning_mne)
};

// Adds one step's events and task reward to `summary`; Finish sets steps and targets.
void AddStep(const StepEvents& events, double task_reward, EpisodeSummary& summary);
void FinishSummary(const GridWorld& env, EpisodeSummary& summary);

// Means over a set of episodes (all 0 for none).
struct EpisodeMeans {
  int episodes = 0;
  double reward = 0;
  double steps = 0;
  double collisions = 0;
  double success_rate = 0;
};
template <typename Range>
EpisodeMeans Average(const Range& summaries) {
  EpisodeMeans m;
  for (const EpisodeSummary& s : summaries) {
    ++m.episodes;
    m.reward += s.reward;
    m.steps += s.steps;
    m.collisions += s.collisions;
    m.success_rate += s.success;
  }
  if (m.episodes > 0) {
    m.reward /= m.episodes;
    m.steps /= m.episodes;
    m.collisions /= m.episodes;
    m.success_rate /= m.episodes;
  }
  return m;
}

// The transition of one step: what the robot observed before (`obs`) and after (`next`) it,
// with the patrolman's observed behaviour (StepEvents::approached) and its decision.
Transition MakeTransition(const Observation& obs, int action, int layer, const StepEvents& events,
                          const Observation& next, const GridWorld& env);

// Gives `env` the patrolman's table of `tables` (it acts on it for the whole episode), resets
// it, then steps until the episode ends or `on_step` returns false. `tables` may change inside
// `on_step` (the direct learner updates them in place; an actor swaps in a newer snapshot).
EpisodeSummary RunEpisode(GridWorld& env, const Observer& observer, const Policy& policy,
                          const AgentTables& tables, double epsilon, Rng& rng,
                          absl::FunctionRef<bool(const Transition&, const GridWorld&)> on_step);

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_EPISODE_H_
