#include "common/agent/dyna_learner.h"

#include <algorithm>
#include <bit>

#include "common/agent/rewards.h"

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
  for (int n = 0; n < planning_steps_; ++n) PlanStep();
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
  while (static_cast<int>(worker_rngs_.size()) < workers - 1) {
    worker_rngs_.emplace_back(rng_.Next(), Rng::kLearnerOwner, Stream::kPlanning);
  }
  // Each worker counts the planning steps it took (what the stats report is what was done).
  uint64_t steps[WorkerPool::kMaxWorkers] = {};
  pool->Run([&](int w) {
    Rng& rng = w == 0 ? rng_ : worker_rngs_[w - 1];
    // Contiguous shares, the first ones one longer when the batch does not divide.
    const size_t share = batch.size() / workers, extra = batch.size() % workers;
    const size_t begin = w * share + std::min<size_t>(w, extra);
    const size_t end = begin + share + (static_cast<size_t>(w) < extra ? 1 : 0);
    for (size_t i = begin; i < end; ++i) {
      UpdateWith<SharedAccess>(batch[i]);
      for (int n = 0; n < planning_steps_; ++n) PlanWith<SharedAccess>(rng);
      steps[w] += planning_steps_;
    }
  });
  for (int w = 0; w < workers; ++w) planning_updates_ += steps[w];
}

void DynaLearner::LearnInserted(const Transition& real) {
  Update(real);
  LearnPatrol(tables_.patrol.values(), real.patrol, real.events.caught, real.events.Done(),
              params_);
  for (int n = 0; n < planning_steps_; ++n) PlanStep();
}

template <typename Access>
void DynaLearner::UpdateWith(const Transition& t) {
  const TableLayout& l = tables_.layout;
  const StepRewards r = RewardsFor(t.events, params_, l.num_targets);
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
  if (l.risk) {
    // Q_e and, where the patrolman was seen, Q_e^j of the behaviour observed; both bootstrap
    // on Q_e (what follows does not depend on this step's behaviour).
    const double target =
        r.risk +
        (t.events.success ? 0 : gamma * QTable::MaxOf<Access>(tables_.risk.Row(t.next_risk, 0), n));
    double& q = tables_.risk.Row(t.risk, 0)[t.action];
    const double old = Access::Load(q);
    Access::Store(q, old + alpha * (target - old));
    if (t.risk != 0) {
      double& qj =
          tables_.risk_by_behaviour.Row(t.risk, t.events.approached ? kTrack : kPatrol)[t.action];
      const double old_j = Access::Load(qj);
      Access::Store(qj, old_j + alpha * (target - old_j));
    }
  }
}

template <typename Access>
void DynaLearner::PlanWith(Rng& rng) {
  const TableLayout& l = tables_.layout;
  const Model::Entry& entry = model_.Sample(rng);
  Observation obs;
  l.Decode(model_.KeyState(entry.key), &obs.cell, &obs.mask);
  obs.risk = model_.KeyRisk(entry.key);
  obs.seen = obs.risk != 0;
  if (obs.seen) obs.offset = risk_states_.Representative(obs.risk);
  int action;
  if (std::has_single_bit(entry.actions_seen)) {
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
  UpdateWith<Access>(t);
}

template void DynaLearner::UpdateWith<PlainAccess>(const Transition&);
template void DynaLearner::PlanWith<PlainAccess>(Rng&);

}  // namespace mndq
