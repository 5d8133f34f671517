// The algorithm variants of the paper's §6 (DESIGN.md §7), as switches on one agent.
//
//   name           layered  risk (Q_e)  MNE  planning  search control
//   mndq           yes      yes         yes  n_p       the policy (MNE when seen)
//   exp1           yes      yes         no   n_p       the policy; seen: ε-greedy on Q_m + Q_e
//   exp2           yes      no          no   n_p       the policy; the patrolman is invisible
//   exp3           no       no          no   n_p       uniform: plain Dyna-Q over (S, mask)
//   qlearning      no       no          no   0         -
//   dynaq          no       no          no   n_p       uniform; the same agent as exp3
//   qlearning_mne  yes      yes         yes  0         -
//   ddpg           neural: actor–critic MLPs (common/ddpg/ddpg.h); the switches do not apply
// Search control "the policy" picks the planning action as the agent would act (DESIGN.md §5);
// "uniform" picks a uniformly random action observed in the state (Sutton & Barto §8.2).
#ifndef MNDQ_COMMON_AGENT_VARIANT_H_
#define MNDQ_COMMON_AGENT_VARIANT_H_

#include <string>
#include <vector>
#include "absl/strings/string_view.h"

#include "absl/status/statusor.h"

namespace mndq {

struct Variant {
  std::string name;
  bool layered = true;   // k layered tables (§5.1); else one table over (cell, collected mask)
  bool risk = true;      // risk monitoring: Q_e over S_e (§5.2)
  bool mne = true;       // the MNE policy when the patrolman is seen (§5.3); needs risk
  bool planning = true;  // Dyna planning with n_p steps; else n_p = 0
  bool policy_search_control = true;  // planning acts by the policy; else uniformly
  bool neural = false;                // the DDPG baseline: no tables; trained in one process only
};

absl::StatusOr<Variant> VariantByName(absl::string_view name);
// "mndq exp1 exp2 exp3 qlearning dynaq qlearning_mne".
std::string VariantNames();
// The layered ones, whose tables grow with the cells times the targets: "mndq exp1 exp2
// qlearning_mne".
std::string LayeredVariantNames();

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_VARIANT_H_
