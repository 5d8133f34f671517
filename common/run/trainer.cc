#include "common/run/trainer.h"

#include "common/run/ddpg_trainer.h"
#include "common/run/tabular_trainer.h"

namespace mndq {

absl::StatusOr<std::unique_ptr<Trainer>> MakeTrainer(const GridMap& map, const Params& params,
                                                     absl::string_view algo, uint64_t seed) {
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::Create(map, params, algo);
  if (!setup.ok()) return setup.status();
  if ((*setup)->variant().neural) return DdpgTrainer::Create(std::move(*setup), seed);
  return TabularTrainer::Create(map, params, algo, seed);
}

}  // namespace mndq
