// Learner flags that mndq_learner and mndq_train --actors=N share: the background evaluation
// (learner/background_eval.h: --eval_interval_s, --eval_background_episodes,
// --until_quality) and the tables' keyframes (--keyframe_interval_s).
#ifndef MNDQ_LEARNER_LEARNER_FLAGS_H_
#define MNDQ_LEARNER_LEARNER_FLAGS_H_

#include "learner/learner.h"

namespace mndq {

// Checks the flags (exit 2 naming the flag) and sets the options they name.
void ApplyLearnerFlagsOrExit(LearnerOptions* options);

}  // namespace mndq

#endif  // MNDQ_LEARNER_LEARNER_FLAGS_H_
