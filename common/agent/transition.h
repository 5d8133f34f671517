// One real or simulated transition, as the agent sees it: what the learner updates from and
// what the Dyna model stores (DESIGN.md §5). It carries no rewards: those come from the
// events through RewardsFor.
#ifndef MNDQ_COMMON_AGENT_TRANSITION_H_
#define MNDQ_COMMON_AGENT_TRANSITION_H_

#include <cstdint>

#include "common/env/events.h"
#include "common/env/patrolman.h"

namespace mndq {

struct Transition {
  int32_t cell = 0;    // S
  uint32_t mask = 0;   // targets collected before the step
  int32_t risk = 0;    // S_e (0: patrolman not seen, or a variant without risk)
  int32_t action = 0;  // A
  int32_t layer = 0;   // layer m active when A was chosen
  StepEvents events;
  int32_t next_cell = 0;  // S'
  uint32_t next_mask = 0;
  int32_t next_risk = 0;  // S'_e
  // The environment's patrolman in this step, for its table Q_p (real transitions only; the
  // model does not keep it).
  PatrolDecision patrol = {};
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_TRANSITION_H_
