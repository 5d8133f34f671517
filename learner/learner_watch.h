// The other learners of a run (issue 11, item 4): every process that publishes a configuration
// of the run as the learner (on the config topic, in the run's partition, one DecodeConfig
// accepts), alive by DDS liveliness, other than this one. mndq_learner refuses to start while there
// is one, and a running learner reports them in its stats (Stats.other_learners) and its log, so
// that two learners of one run never train on the same traffic silently.
#ifndef MNDQ_LEARNER_LEARNER_WATCH_H_
#define MNDQ_LEARNER_LEARNER_WATCH_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/transport/transport.h"

namespace mndq {

class LearnerWatch {
 public:
  // The transport must outlive the watch.
  static absl::StatusOr<std::unique_ptr<LearnerWatch>> Create(Transport* transport,
                                                              std::string run_id);

  // Takes what the config topic holds; the other learners alive now (at most kMaxOthers).
  std::vector<uint64_t> Others();
  // The other standby learners alive (their announcements) as of the last Others().
  const std::vector<uint64_t>& Standbys() const { return standbys_; }
  // Waits up to `wait` for another learner to show; then, while one is alive, up to `grace`
  // for it to go (a learner killed a moment ago is alive until its DDS lease runs out).
  // Returns one still alive after that, or 0 when there is none (or `stop`).
  uint64_t WaitForOther(absl::Duration wait, absl::Duration grace, const std::atomic<bool>& stop);

  static constexpr size_t kMaxOthers = 16;

 private:
  LearnerWatch(Transport* transport, std::string run_id, std::unique_ptr<Reader> reader)
      : transport_(transport), run_id_(std::move(run_id)), reader_(std::move(reader)) {}

  Transport* transport_;
  std::string run_id_;
  std::unique_ptr<Reader> reader_;
  std::vector<uint64_t> seen_;      // origins that published the run's configuration
  std::vector<uint64_t> standbys_;  // origins that announced a standby of the run
};

}  // namespace mndq

#endif  // MNDQ_LEARNER_LEARNER_WATCH_H_
