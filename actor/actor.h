// An environment actor of the distributed system (DESIGN.md §8): it receives the run's
// configuration and the learner's table snapshots, runs episodes of the grid world with the
// newest snapshot it holds (swapped in between steps, never an older one), and publishes its
// transitions in batches with the episodes that finished in them.
#ifndef MNDQ_ACTOR_ACTOR_H_
#define MNDQ_ACTOR_ACTOR_H_

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/agent/agent_tables.h"
#include "common/run/run_setup.h"
#include "common/transport/transport.h"
#include "common/wire/delta_chain.h"
#include "common/wire/drop_reason.h"
#include "common/wire/wire.h"
#include "proto/mndq.pb.h"

namespace mndq {

struct ActorOptions {
  std::string run_id;
  uint32_t actor_id = 0;
  // Seeds the actor's environment and policy streams with (seed, actor id); 0: the run's seed.
  uint64_t seed = 0;
  int batch_size = 1024;  // transitions (why 1024: docs/distributed.md, flow control)
  absl::Duration batch_interval = absl::Milliseconds(20);
  // Publish every step and wait for the table that includes it (mndq_train --lockstep).
  bool lockstep = false;
  // Flow control: at most this many batches beyond the learner's last acknowledgement.
  int max_in_flight = 128;
  absl::Duration wait = absl::Seconds(10);  // for the configuration and the first table
  // When the learner followed is gone (DDS liveliness), wait this long for one that resumes
  // the run, then stop with an error.
  absl::Duration orphan_timeout = absl::Seconds(60);
};

struct ActorCounters {
  uint64_t transitions_published = 0;
  uint64_t batches_published = 0;
  uint64_t episodes = 0;
  uint64_t table_swaps = 0;  // tables taken: keyframes + deltas
  uint64_t keyframes = 0;    // full snapshots taken
  uint64_t deltas = 0;       // deltas applied
  // Deltas never applied: a keyframe passed them before the tables of their base were held
  // (one before them was missed), or more than DeltaChain::kMaxKept waited.
  uint64_t deltas_unused = 0;
  uint64_t write_retries = 0;
  uint64_t flow_waits = 0;          // times it waited for the learner's acknowledgement
  uint64_t learner_gone = 0;        // times it found no learner and waited for one
  uint64_t unsent_transitions = 0;  // held when it stopped and the learner did not take them
  uint64_t learner_calls = 0;       // calls for a learner sent (CallForLearner)
  absl::Duration flow_wait_time;
  std::map<std::string, uint64_t> dropped;  // received snapshots and configs that failed
  // From the learner sending a snapshot to this actor swapping it in, in ms (the newest
  // 100000 swaps).
  std::vector<double> swap_latency_ms;
  double SwapLatencyQuantile(double q) const;
};

class Actor {
 public:
  // Waits for the run's configuration and a first table. The transport must outlive the actor.
  static absl::StatusOr<std::unique_ptr<Actor>> Connect(Transport* transport,
                                                        const ActorOptions& options,
                                                        const std::atomic<bool>& stop);

  // Runs episodes until the learner says "done" or `stop` becomes true.
  absl::Status Run(const std::atomic<bool>& stop);

  const RunSetup& setup() const { return *setup_; }
  const proto::RunConfig& config() const { return config_; }
  uint64_t table_version() const { return version_; }
  const ActorCounters& counters() const { return counters_; }
  const AgentTables& tables() const { return *tables_; }

  // Takes what the tables topic holds: a newer valid keyframe replaces the tables, a valid
  // delta of exactly the version held is applied to them (common/wire/table_delta.h). Returns
  // true if the tables changed. Run calls it; public for tests.
  bool PollTables();

 private:
  Actor(Transport* transport, const ActorOptions& options);
  // The tables of `info` are the ones held now (a keyframe's or a delta's).
  void Took(const SnapshotInfo& info);
  void TakeAcks(const SnapshotInfo& info);
  // A delta from the learner: checked, its acknowledgements taken, and kept in deltas_.
  void TakeDelta(const std::string& payload);
  // Whether a table message is the followed learner's (else dropped and counted).
  bool FromLearner(const Envelope& e);
  // Until a keyframe or a delta can be taken, or `timeout` passes.
  void WaitForTables(absl::Duration timeout);
  // Takes what the configuration topic holds: anything but the run's own configuration again
  // is dropped and counted. The first learner whose configuration it takes is the one it
  // follows (learner_); another that publishes the same is remembered, to follow when that
  // one is gone (a resumed learner).
  void PollConfig();
  // Whether the learner followed is alive (DDS liveliness of its configuration's writer). When
  // it is not, follows a live one that published the run's configuration, if there is one.
  bool FollowedLearnerAlive();
  // Counts the readers of our transitions that are not the learner's (at most once a second);
  // true when the count changed.
  bool UpdateForeignReaders();
  // While no learner of the run is followed and alive: a call for one (a batch with sequence
  // number 0 and nothing in it, at most every kCallInterval). A standby takes over only while
  // actors call (learner/standby.cc): it is how a standby tells "the active learner is gone"
  // from "this standby is cut off from the run".
  void CallForLearner();
  absl::Status CreateTransitionsWriter();
  // The learner is there to take our transitions: followed, alive, and reading them.
  bool LearnerReachable() {
    return transitions_writer_->MatchedReaders() > 0 && FollowedLearnerAlive();
  }
  // Counts a dropped table or configuration; the log says so at most once a second.
  void Drop(const char* topic, DropReason reason);
  absl::Status Flush(const std::atomic<bool>& stop);
  // Returns at once while a learner reads our transitions; otherwise says so, waits for one
  // (up to orphan_timeout) and fails if none comes.
  absl::Status WaitForLearner(const std::atomic<bool>& stop);
  // Lock-step: waits until the held tables include every transition published (the
  // snapshot's transitions_applied), the run is done or `stop`; fails as WaitForLearner does
  // when the learner goes away meanwhile (after a step and after an episode alike).
  absl::Status WaitUntilApplied(const std::atomic<bool>& stop);

  Transport* transport_;
  ActorOptions options_;
  proto::RunConfig config_;
  std::unique_ptr<RunSetup> setup_;
  std::unique_ptr<AgentTables> tables_;
  // Deltas waiting for the tables of their base.
  DeltaChain deltas_;
  std::pair<uint64_t, uint64_t> keyframe_seen_;  // (epoch, version) of the newest keyframe
  std::unique_ptr<Reader> config_reader_;
  std::unique_ptr<Reader> tables_reader_;  // keyframes
  std::unique_ptr<Reader> deltas_reader_;  // deltas
  std::unique_ptr<Writer> transitions_writer_;
  // Envelope::origin of the learner followed: tables (and "done") from any other are dropped
  // ("foreign"). And others that published the run's configuration (at most kMaxCandidates).
  uint64_t learner_ = 0;
  std::vector<uint64_t> candidates_;
  // Standby learners of the run (their announcements, at most kMaxCandidates): their readers of
  // our transitions are not foreign.
  std::vector<uint64_t> standbys_;
  // Readers of our transitions that are not the learner followed, as of foreign_checked_ (once
  // a second): reported in every batch.
  uint32_t foreign_readers_ = 0;
  absl::Time foreign_checked_ = absl::InfinitePast();
  int foreign_checks_ = 0;  // checks in a row that found a foreign reader
  static constexpr absl::Duration kCallInterval = absl::Milliseconds(200);
  absl::Time last_call_ = absl::InfinitePast();
  static constexpr size_t kMaxCandidates = 16;
  uint64_t version_ = 0;
  uint64_t epoch_ = 0;    // of the learner that sent the held tables
  uint64_t applied_ = 0;  // transitions in the held tables (lock-step)
  bool done_ = false;
  bool have_table_ = false;
  uint64_t incarnation_;
  uint64_t seq_ = 0;
  uint64_t acked_seq_ = 0;  // the newest of our batches the learner says it applied
  std::vector<Transition> batch_;
  std::vector<EpisodeSummary> batch_episodes_;
  absl::Time batch_started_;
  ActorCounters counters_;
};

}  // namespace mndq

#endif  // MNDQ_ACTOR_ACTOR_H_
