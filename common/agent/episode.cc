#include "common/agent/episode.h"

#include <bit>

#include "common/agent/rewards.h"

namespace mndq {

Transition MakeTransition(const Observation& obs, int action, int layer, const StepEvents& events,
                          const Observation& next, const GridWorld& env) {
  Transition t;
  t.cell = obs.cell;
  t.mask = obs.mask;
  t.risk = obs.risk;
  t.action = action;
  t.layer = layer;
  t.events = events;
  t.events.approached = Observer::Approached(obs, next);
  t.next_cell = next.cell;
  t.next_mask = next.mask;
  t.next_risk = next.risk;
  t.patrol = env.patrol_decision();
  return t;
}

EpisodeSummary RunEpisode(GridWorld& env, const Observer& observer, const Policy& policy,
                          const AgentTables& tables, double epsilon, Rng& rng,
                          absl::FunctionRef<bool(const Transition&, const GridWorld&)> on_step) {
  env.SetPatrolValues(tables.patrol.values());
  env.Reset();
  const TableLayout& layout = tables.layout;
  EpisodeSummary summary;
  Observation obs = observer.Observe(env);
  int layer = policy.ChooseLayer(tables, obs.cell, obs.mask, rng);
  while (!env.Done()) {
    const int action = policy.Act(tables, obs, layer, epsilon, rng, &summary.game);
    const StepEvents events = env.Step(action);
    const Observation next = observer.Observe(env);
    const Transition t = MakeTransition(obs, action, layer, events, next, env);
    const bool go_on = on_step(t, env);
    AddStep(events, RewardsFor(events, policy.params(), layout.num_targets).task, summary);
    obs = next;
    if (!go_on && !events.Done()) {
      summary.completed = false;
      break;
    }
    if (Policy::LayerCompleted(layout, layer, events) && !events.Done()) {
      layer = policy.ChooseLayer(tables, obs.cell, obs.mask, rng);
    }
  }
  FinishSummary(env, summary);
  return summary;
}

void AddStep(const StepEvents& events, double task_reward, EpisodeSummary& summary) {
  summary.collisions += events.Collisions();
  summary.reward += task_reward;
  summary.success = events.success;
}

void FinishSummary(const GridWorld& env, EpisodeSummary& summary) {
  summary.steps = env.steps();
  summary.targets = std::popcount(env.collected());
}

}  // namespace mndq
