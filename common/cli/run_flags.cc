#include "common/cli/run_flags.h"

#include "absl/strings/str_cat.h"
#include "common/cli/cli.h"
#include "common/env/map.h"
#include "common/run/run_files.h"
#include "common/run/run_setup.h"
#include "common/util/data_files.h"
#include "common/util/files.h"

DEFINE_string(map, "deploy/maps/scene2_20x20.txt", "map file (format: docs/training.md, 'Maps')");
DEFINE_string(algo, "mndq", "mndq, exp1, exp2, exp3, qlearning, dynaq, qlearning_mne or ddpg");
DEFINE_uint64(seed, 1, "seed of every random stream of the run");
DEFINE_int32(eval_episodes, 100, "greedy (ε = 0) evaluation episodes after training");
DEFINE_string(patrolman, "learned",
              "learned (the paper's: greedy per episode on its own table Q_p) or scripted "
              "(tracks a robot it sees with probability --p_track)");
// Every parameter of common/env/params.h as a flag of the same name (--ddpg_<name> for the
// DDPG ones, docs/algorithm.md "The DDPG baseline"), with its default and help.
#define MNDQ_DEFINE_TASK_FLAG(type, name, default_value, help, ...) \
  DEFINE_##type(name, default_value, help);
#define MNDQ_DEFINE_DDPG_FLAG(type, name, default_value, help, ...) \
  DEFINE_##type(ddpg_##name, default_value, help);
MNDQ_TASK_PARAMS(MNDQ_DEFINE_TASK_FLAG)
MNDQ_DDPG_PARAMS(MNDQ_DEFINE_DDPG_FLAG)
#undef MNDQ_DEFINE_TASK_FLAG
#undef MNDQ_DEFINE_DDPG_FLAG

namespace mndq {

Params ParamsFromFlags() {
  Params p;
#define MNDQ_TASK_FROM_FLAG(type, name, ...) p.name = FLAGS_##name;
#define MNDQ_DDPG_FROM_FLAG(type, name, ...) p.ddpg.name = FLAGS_ddpg_##name;
  MNDQ_TASK_PARAMS(MNDQ_TASK_FROM_FLAG)
  MNDQ_DDPG_PARAMS(MNDQ_DDPG_FROM_FLAG)
#undef MNDQ_TASK_FROM_FLAG
#undef MNDQ_DDPG_FROM_FLAG
  if (absl::Status s = ParsePatrolMode(FLAGS_patrolman, &p.patrolman); !s.ok()) ExitBadInput(s);
  return p;
}

proto::RunConfig RunConfigFromFlagsOrExit(int episodes) {
  RequireFlag(episodes >= 0, "episodes", episodes, "must be >= 0");
  RequireFlag(FLAGS_eval_episodes >= 0, "eval_episodes", FLAGS_eval_episodes, "must be >= 0");
  if (FLAGS_map.empty())
    ExitBadInput(absl::InvalidArgumentError("--map is empty: give a map file"));
  const std::string map_path = ResolveMapPath(FLAGS_map);
  absl::StatusOr<std::string> text = ReadFile(map_path);
  if (!text.ok()) {
    ExitBadInput(absl::InvalidArgumentError(absl::StrCat("--map: ", text.status().message())));
  }
  absl::StatusOr<GridMap> map = ParseMap(*text, map_path);
  if (!map.ok()) ExitBadInput(map.status());
  PrintMapLine(*map);
  absl::StatusOr<std::unique_ptr<RunSetup>> setup =
      RunSetup::Create(*map, ParamsFromFlags(), FLAGS_algo);
  if (!setup.ok()) ExitBadInput(setup.status());
  return MakeRunConfig(FLAGS_algo, FLAGS_seed, episodes, FLAGS_eval_episodes, map_path, *text,
                       (*setup)->params());
}

}  // namespace mndq
