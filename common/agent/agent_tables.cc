#include "common/agent/agent_tables.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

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
    const double gib = static_cast<double>(values) * sizeof(double) / (1 << 30);
    return absl::InvalidArgumentError(absl::StrCat(
        map.source, ": --algo=", variant.name, " needs a table of ", states, " states (",
        l.layered ? absl::StrCat(l.num_cells, " cells")
                  : absl::StrCat(l.num_cells, " cells x 2^", l.num_targets, " target masks"),
        ") x ", l.NumTables(), " tables x ", l.num_actions, " actions = ", values, " values, ",
        absl::StrFormat("%.3g", gib), " GiB of doubles; the largest this project allows is ",
        kMaxTableValues, " values (", kMaxTableValues * sizeof(double) >> 20,
        " MiB): use a layered variant (", LayeredVariantNames(), ")"));
  }
  // The Dyna model indexes every (S, S_e) pair (common/agent/model.h).
  const int64_t pairs = states * l.num_risk_states;
  if (pairs > kMaxTableValues || l.num_risk_states > (1 << 16)) {
    return absl::InvalidArgumentError(absl::StrCat(
        map.source, ": --algo=", variant.name, " needs a model over ", states, " states x ",
        l.num_risk_states, " risk states = ", pairs, " pairs; the most this project allows is ",
        kMaxTableValues, " (lower --sensing_range or --theta_bins)"));
  }
  return l;
}

}  // namespace mndq
