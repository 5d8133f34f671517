#include "common/agent/dyna_learner.h"

#include <bit>

namespace mndq {

DynaLearner::DynaLearner(const Variant& variant, const Params& params,
                         const RiskStates& risk_states, const TableLayout& layout, Rng planning_rng)
    : variant_(variant),
      params_(params),
      risk_states_(risk_states),
      policy_(variant, params, risk_states),
      planning_steps_(variant.planning ? params.planning_steps : 0),
      tables_(layout),
      dirty_(layout.NumStates()),
      model_(layout),
      rng_(planning_rng) {}

void DynaLearner::Learn(const Transition& real) {
  Update(real);
  LearnPatrol(tables_.patrol.values(), real.patrol, real.events.caught, real.events.Done(),
              params_);
  if (planning_steps_ == 0) return;
  model_.Insert(real);
  Plan(planning_steps_);
}

void DynaLearner::LearnBatch(std::span<const Transition> batch, WorkerPool* pool) {
  if (pool == nullptr || pool->size() == 1 || batch.size() < 2) {
    for (const Transition& t : batch) Learn(t);
    return;
  }
  for (const Transition& t : batch) {
    LearnPatrol(tables_.patrol.values(), t.patrol, t.events.caught, t.events.Done(), params_);
    if (planning_steps_ > 0) model_.Insert(t);
  }
  const int workers = pool->size();
  if (workers_.empty()) workers_.push_back({.rng = rng_});
  while (static_cast<int>(workers_.size()) < workers) {
    workers_.push_back({.rng = Rng(rng_.Next(), Rng::kLearnerOwner, Stream::kPlanning)});
  }
  workers_[0].rng = rng_;
  // The planning steps, n_p for each transition, dealt in proportion to the entries owned:
  // worker w takes those from begin(w) to begin(w + 1).
  const uint64_t plan_steps = uint64_t{batch.size()} * planning_steps_;
  uint64_t begin[WorkerPool::kMaxWorkers + 1] = {};
  model_.IndexOwners(workers);
  if (plan_steps > 0) {
    uint64_t owned = 0;
    for (int w = 0; w < workers; ++w) {
      owned += model_.Owned(w).size();
      begin[w + 1] = plan_steps * owned / model_.observed_states();
    }
  }
  pool->Run([&](int w) { LearnOwned(batch, w, begin[w + 1] - begin[w], workers_[w].rng); });
  rng_ = workers_[0].rng;
  planning_updates_ += plan_steps;
}

void DynaLearner::LearnOwned(std::span<const Transition> batch, int worker, uint64_t plan_steps,
                             Rng& rng) {
  const TableLayout& l = tables_.layout;
  for (const Transition& t : batch) {
    if (model_.Owner(l.State(t.cell, t.mask)) == worker) UpdateWith<SharedAccess>(t);
  }
  // As Plan: each entry drawn one step ahead and fetched meanwhile.
  const std::vector<int32_t>& owned = model_.Owned(worker);
  const std::vector<Model::Entry>& entries = model_.entries();
  if (plan_steps == 0) return;
  int32_t next = owned[rng.UniformInt(owned.size())];
  for (uint64_t n = 0; n < plan_steps; ++n) {
    const int32_t i = next;
    if (n + 1 < plan_steps) {
      next = owned[rng.UniformInt(owned.size())];
      __builtin_prefetch(&entries[next]);
    }
    UpdateWith<SharedAccess>(Simulated<SharedAccess>(entries[i], rng));
  }
}

void DynaLearner::Plan(int steps) {
  if (steps <= 0) return;
  // Each step's entry is drawn one step ahead and fetched while the step before runs: it is one
  // of thousands to millions, seldom in the cache (a planning step waited on it for a third of
  // its time).
  const std::vector<Model::Entry>& entries = model_.entries();
  size_t next = model_.SampleIndex(rng_);
  for (int n = 0; n < steps; ++n) {
    const size_t i = next;
    if (n + 1 < steps) {
      next = model_.SampleIndex(rng_);
      __builtin_prefetch(&entries[next]);
    }
    UpdateWith<PlainAccess>(Simulated<PlainAccess>(entries[i], rng_));
  }
  planning_updates_ += steps;
}

void DynaLearner::LearnInserted(const Transition& real) {
  Update(real);
  LearnPatrol(tables_.patrol.values(), real.patrol, real.events.caught, real.events.Done(),
              params_);
  Plan(planning_steps_);
}

template <typename Access>
void DynaLearner::UpdateWith(const Transition& t) {
  const StepRewards r = RewardsFor(t.events, params_, tables_.layout.num_targets);
  UpdateMain<Access>(t, r);
  if (tables_.layout.risk) UpdateRisk<Access>(RiskStepOf(t, r.risk));
}

template <typename Access>
void DynaLearner::UpdateMain(const Transition& t, const StepRewards& r) {
  const TableLayout& l = tables_.layout;
  const double alpha = params_.alpha, gamma = params_.gamma;
  const int n = l.num_actions;
  const int s = l.State(t.cell, t.mask), s_next = l.State(t.next_cell, t.next_mask);
  if constexpr (Access::kShared) {
    dirty_.MarkShared(s);
  } else {
    dirty_.Mark(s);
  }
  if (l.layered) {
    for (int i = 0; i < l.NumTables(); ++i) {
      double& q = tables_.main.Row(s, i)[t.action];
      const double bootstrap =
          r.LayerTerminal(i) ? 0 : gamma * QTable::MaxOf<Access>(tables_.main.Row(s_next, i), n);
      const double old = Access::Load(q);
      Access::Store(q, old + alpha * (r.Layer(i) + bootstrap - old));
    }
  } else {
    double& q = tables_.main.Row(s, 0)[t.action];
    const double bootstrap =
        t.events.success ? 0 : gamma * QTable::MaxOf<Access>(tables_.main.Row(s_next, 0), n);
    const double old = Access::Load(q);
    Access::Store(q, old + alpha * (r.task + bootstrap - old));
  }
}

template <typename Access>
void DynaLearner::UpdateRisk(const RiskStep& step) {
  // Q_e and, where the patrolman was seen, Q_e^j of the behaviour observed; both bootstrap
  // on Q_e (what follows does not depend on this step's behaviour).
  const double alpha = params_.alpha, gamma = params_.gamma;
  const int n = tables_.layout.num_actions;
  const double target =
      step.reward +
      (step.success ? 0 : gamma * QTable::MaxOf<Access>(tables_.risk.Row(step.next_risk, 0), n));
  double& q = tables_.risk.Row(step.risk, 0)[step.action];
  const double old = Access::Load(q);
  Access::Store(q, old + alpha * (target - old));
  if (step.risk != 0) {
    double& qj =
        tables_.risk_by_behaviour.Row(step.risk, step.approached ? kTrack : kPatrol)[step.action];
    const double old_j = Access::Load(qj);
    Access::Store(qj, old_j + alpha * (target - old_j));
  }
}

template <typename Access>
Transition DynaLearner::Simulated(const Model::Entry& entry, Rng& rng) const {
  const TableLayout& l = tables_.layout;
  Observation obs;
  l.Decode(model_.KeyState(entry.key), &obs.cell, &obs.mask);
  obs.risk = model_.KeyRisk(entry.key);
  obs.seen = obs.risk != 0;
  if (obs.seen) obs.offset = risk_states_.Representative(obs.risk);
  int action;
  const uint32_t seen = entry.actions_seen;
  if ((seen & (seen - 1)) == 0) {  // std::has_single_bit, without a library call for popcount
    // One action observed here: whatever the search control picks, the step replays it
    // (an unobserved pick falls back to an observed one), so skip the choice.
    action = std::countr_zero(entry.actions_seen);
  } else if (variant_.policy_search_control) {
    action = policy_.Act<Access>(tables_, obs, entry.layer, params_.epsilon, rng);
    if (entry.Find(action) == nullptr) action = entry.RandomObservedAction(rng);
  } else {
    action = entry.RandomObservedAction(rng);
  }
  const Model::Outcome* out = entry.Find(action);
  Transition t;
  t.cell = obs.cell;
  t.mask = obs.mask;
  t.risk = obs.risk;
  t.action = action;
  t.layer = entry.layer;
  t.events = out->events;
  t.next_cell = out->next_cell;
  t.next_mask = out->next_mask;
  t.next_risk = out->next_risk;
  return t;
}

template void DynaLearner::UpdateWith<PlainAccess>(const Transition&);
template Transition DynaLearner::Simulated<PlainAccess>(const Model::Entry&, Rng&) const;

}  // namespace mndq
