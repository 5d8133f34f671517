// The learner's own look at how good its greedy policy is while it trains (issue 14, "time to
// quality"): every few seconds a copy of the tables goes to a thread of its own, which plays
// `episodes` greedy (ε = 0) episodes with them, as RunSetup::Evaluate does after training (the
// same seed every time, so two results differ only by the tables), and keeps the newest result
// for the stats message (proto::Stats eval_*; stats.csv). The learner's thread never waits for
// it: Offer hands tables over only when the evaluator is idle, and copies them on the caller's
// thread, so the evaluator never reads the tables the learner updates.
#ifndef MNDQ_LEARNER_BACKGROUND_EVAL_H_
#define MNDQ_LEARNER_BACKGROUND_EVAL_H_

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/agent/agent_tables.h"
#include "common/run/run_setup.h"

namespace mndq {

struct BackgroundEvalResult {
  uint64_t table_version = 0;  // of the tables evaluated
  double elapsed_s = 0;        // the learner's elapsed time when they were handed over
  double eval_seconds = 0;     // how long the evaluation took
  EvalResult eval = {};
};

// The quality bar of --until_quality: "S,C" means success >= S and collisions <= C, S in [0, 1]
// and C >= 0 ("0.9,0.1"). InvalidArgument saying what is wrong otherwise.
struct QualityBar {
  double success = 0;
  double collisions = 0;
};
absl::StatusOr<QualityBar> ParseQualityBar(absl::string_view text);

class BackgroundEval {
 public:
  // `setup` must outlive this object. With a `bar`, the first evaluation that meets it is kept
  // (FirstMeetingBar), however many come after it before anyone looks.
  BackgroundEval(const RunSetup& setup, int episodes, uint64_t seed,
                 std::optional<QualityBar> bar = std::nullopt);
  ~BackgroundEval();  // stops and joins the thread (an evaluation under way finishes first)
  BackgroundEval(const BackgroundEval&) = delete;
  BackgroundEval& operator=(const BackgroundEval&) = delete;

  // Copies `tables` for an evaluation, unless one is under way (false: nothing taken).
  bool Offer(const AgentTables& tables, uint64_t version, double elapsed_s);
  // The newest finished evaluation, if any.
  std::optional<BackgroundEvalResult> Latest() const;
  // The first finished evaluation with success >= bar.success and collisions <= bar.collisions.
  std::optional<BackgroundEvalResult> FirstMeetingBar() const;
  // Waits until no evaluation is pending or under way (tests).
  void WaitIdle() const;

 private:
  void Loop();

  const RunSetup& setup_;
  const int episodes_;
  const uint64_t seed_;
  const std::optional<QualityBar> bar_;
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  bool stop_ = false;
  bool busy_ = false;                     // pending_ set, or being evaluated
  std::unique_ptr<AgentTables> pending_;  // guarded by mu_ until the thread takes it
  uint64_t pending_version_ = 0;
  double pending_elapsed_s_ = 0;
  std::optional<BackgroundEvalResult> latest_;
  std::optional<BackgroundEvalResult> first_meeting_bar_;
  std::thread thread_;  // last: started once everything above is ready
};

}  // namespace mndq

#endif  // MNDQ_LEARNER_BACKGROUND_EVAL_H_
