#include "learner/learner_flags.h"

#include "absl/time/time.h"
#include "common/cli/cli.h"
#include "common/util/worker_pool.h"
#include "gflags/gflags.h"
#include "learner/background_eval.h"

DEFINE_double(eval_interval_s, 5,
              "evaluate the greedy policy in the background this often (seconds; 0: never): the "
              "stats' eval and stats.csv's eval_* columns");
DEFINE_int32(eval_background_episodes, 20, "greedy episodes of each background evaluation");
DEFINE_string(until_quality, "",
              "S,C: end the run once a background evaluation has success >= S and collisions <= "
              "C per episode (e.g. 0.9,0.1; tools/time_to_quality.sh); empty: no such end");

DEFINE_double(keyframe_interval_s, 10,
              "send the tables whole at least this often (seconds), and between those only the "
              "rows that changed (deltas); 0: every broadcast whole");

DEFINE_double(delta_tolerance, 0,
              "a delta holds the values that moved by more than this fraction of themselves since "
              "the actors got it (0: every change, so actors hold the learner's tables as sent: "
              "rounded to float32 with --wire_float32)");

DEFINE_bool(wire_float32, true,
            "send the tables' values as float32 (half the bytes; the learner keeps float64, and "
            "checkpoints hold float64); false: float64, the actors hold the learner's values "
            "exactly");

DEFINE_int32(learner_threads, 1,
             "threads that apply the actors' batches (direct updates and planning); 1: one "
             "after another, deterministic (docs/performance.md: what measures best here)");

namespace mndq {

void ApplyLearnerFlagsOrExit(LearnerOptions* options) {
  RequireFlag(FLAGS_eval_interval_s >= 0 && FLAGS_eval_interval_s <= 1e6, "eval_interval_s",
              FLAGS_eval_interval_s, "must be in [0, 1e6] (0: no background evaluation)");
  RequireFlag(FLAGS_eval_background_episodes >= 1 && FLAGS_eval_background_episodes <= 100000,
              "eval_background_episodes", FLAGS_eval_background_episodes, "must be in [1, 100000]");
  RequireFlag(FLAGS_keyframe_interval_s >= 0 && FLAGS_keyframe_interval_s <= 3600,
              "keyframe_interval_s", FLAGS_keyframe_interval_s,
              "must be in [0, 3600] (0: every broadcast a full snapshot)");
  options->keyframe_interval = absl::Seconds(FLAGS_keyframe_interval_s);
  RequireFlag(FLAGS_learner_threads >= 1 && FLAGS_learner_threads <= WorkerPool::kMaxWorkers,
              "learner_threads", FLAGS_learner_threads, "must be in [1, 256]");
  options->threads = FLAGS_learner_threads;
  options->wire_float32 = FLAGS_wire_float32;
  RequireFlag(FLAGS_delta_tolerance >= 0 && FLAGS_delta_tolerance <= 1e6, "delta_tolerance",
              FLAGS_delta_tolerance, "must be in [0, 1e6]");
  options->delta_tolerance = FLAGS_delta_tolerance;
  options->eval_interval = absl::Seconds(FLAGS_eval_interval_s);
  options->eval_episodes = FLAGS_eval_background_episodes;
  if (FLAGS_until_quality.empty()) return;
  const absl::StatusOr<QualityBar> bar = ParseQualityBar(FLAGS_until_quality);
  RequireFlag(bar.ok(), "until_quality", FLAGS_until_quality,
              bar.ok() ? "" : bar.status().message());
  RequireFlag(FLAGS_eval_interval_s > 0, "until_quality", FLAGS_until_quality,
              "needs the background evaluation (--eval_interval_s > 0)");
  options->until_success = bar->success;
  options->until_collisions = bar->collisions;
}

}  // namespace mndq
