#include "common/agent/agent_tables.h"

#include "absl/strings/str_cat.h"

namespace mndq {

absl::StatusOr<TableLayout> MakeLayout(const Variant& variant, const GridMap& map,
                                       const Params& resolved, const RiskStates& risk_states) {
  TableLayout l;
  l.layered = variant.layered;
  l.risk = variant.risk;
  l.num_cells = map.NumCells();
  l.num_targets = map.NumTargets();
  l.num_actions = resolved.NumActions();
  l.num_risk_states = variant.risk ? risk_states.count() : 1;
  l.num_patrol_states = PatrolStates(resolved.observation_radius).count();
  const int64_t states = l.layered ? l.num_cells : (int64_t{l.num_cells} << l.num_targets);
  const int64_t values = states * l.NumTables() * l.num_actions;
  if ((!l.layered && l.num_targets > 24) || values > kMaxTableValues) {
    return absl::InvalidArgumentError(absl::StrCat(
        map.source, ": --algo=", variant.name, " needs a table of ", states, " states (",
        l.num_targets, " targets); more than this project allows (", kMaxTableValues, " values)"));
  }
  return l;
}

}  // namespace mndq
