// The central learner of the distributed system (DESIGN.md §8): it owns the k layered tables,
// Q_e and the Dyna model (a DynaLearner), takes transition batches from every actor, checks
// each against the run (common/wire/wire.h), applies the direct update, the model insert and n_p
// MNE-guided planning steps per real transition, broadcasts versioned snapshots of the tables,
// publishes stats, and ends the run with a "done" snapshot.
#ifndef MNDQ_LEARNER_LEARNER_H_
#define MNDQ_LEARNER_LEARNER_H_

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/agent/dyna_learner.h"
#include "common/run/run_setup.h"
#include "common/transport/transport.h"
#include "common/wire/delta_chain.h"
#include "common/wire/drop_reason.h"
#include "common/wire/table_delta.h"
#include "common/wire/wire.h"
#include "learner/background_eval.h"
#include "learner/learner_watch.h"
#include "learner/transition_audit.h"
#include "proto/mndq.pb.h"

namespace mndq {

struct LearnerOptions {
  std::string run_id;
  absl::Duration broadcast_interval = absl::Milliseconds(50);
  absl::Duration stats_interval = absl::Seconds(1);
  // Between keyframes (full snapshots, at least this often) the broadcasts are deltas of the
  // rows that changed (common/wire/table_delta.h); zero: every broadcast is a full snapshot.
  absl::Duration keyframe_interval = absl::Seconds(10);
  // A row goes out in a delta when a value moved by more than this since the actors got it
  // (0: any change; the lock-step mode always uses 0).
  double delta_tolerance = 0;
  // Table values on the wire as float32, half the bytes (--wire_float32; DESIGN.md §8); the
  // lock-step mode always sends float64, so that its actor acts with the learner's values.
  bool wire_float32 = true;
  int64_t max_episodes = 1000;                         // from all actors together
  absl::Duration max_time = absl::InfiniteDuration();  // the run ends at whichever comes first
  // Broadcast after every batch (mndq_train --lockstep: one actor, one step per batch).
  bool lockstep = false;
  // An actor whose last batch is older than this is not alive.
  absl::Duration actor_timeout = absl::Seconds(3);
  int stats_window = 100;  // episodes in the moving window
  // An actor id, or one process of it, not heard from for this long is forgotten: its state,
  // its acknowledgements in the snapshots and its entry in the checkpoints (proto/README.md
  // "Limits").
  absl::Duration identity_expiry = absl::Minutes(1);
  // Called for every episode an actor reports (mndq_train's progress line), and for every
  // stats message published.
  std::function<void(const struct EpisodeLogRow&)> on_episode;
  std::function<void(const proto::Stats&)> on_stats;
  // Checkpoints: written to this path (empty: none) every interval and when the run ends.
  std::string checkpoint_path;
  absl::Duration checkpoint_interval = absl::Seconds(30);
  // Called before every checkpoint is written: mndq_learner flushes episodes.csv there, so the
  // file always holds at least the episodes the checkpoint counts.
  std::function<void()> before_checkpoint;
  // Keep every episode in memory (episodes()) and in every checkpoint. mndq_learner does not:
  // it streams them to episodes.csv through on_episode, and its checkpoints hold the count and
  // the stats window only, so its memory does not grow with the run.
  bool keep_episode_log = true;
  // The greedy policy evaluated in the background (learner/background_eval.h) every interval
  // (zero: never), on this many episodes; the newest result rides on every stats message.
  absl::Duration eval_interval = absl::ZeroDuration();
  int eval_episodes = 20;
  // End the run once a background evaluation reaches success >= until_success and collisions
  // <= until_collisions (the time-to-quality benchmark, tools/time_to_quality.sh); off when
  // until_success is above 1.
  double until_success = 2;
  double until_collisions = 0;
  // Threads that apply each batch (--learner_threads; DynaLearner::LearnBatch): 1 applies
  // the transitions one after another, exactly as the direct mode does.
  int threads = 1;
  // Start as a standby (learner/standby.cc; mndq_learner --standby).
  bool standby = false;
  // A standby's Run returns (OK) right after it took over, so that the caller goes on with Run
  // at another CPU priority (mndq_learner: a standby's thread runs at a lower one).
  bool return_at_takeover = false;
};

struct EpisodeLogRow {
  uint32_t actor = 0;
  uint64_t number = 0;  // the run's episode number (1, 2, …; a standby goes on from its state's)
  EpisodeSummary summary;
};

class Learner {
 public:
  // The newest stats messages stats_log() keeps (mndq_learner streams every one to stats.csv
  // through on_stats as it is published).
  static constexpr size_t kMaxStatsLog = 64;
  // Quarantine (see Drop): an honest actor's batches are never refused, so the threshold only
  // has to stay above what a restart can cause (a few duplicates or a gap).
  static constexpr uint32_t kQuarantineRefusals = 20;
  static constexpr absl::Duration kQuarantineWindow = absl::Seconds(1);
  static constexpr absl::Duration kQuarantineTime = absl::Seconds(30);
  static constexpr size_t kMaxOriginsWatched = 1024;

  // The transport must outlive the learner.
  static absl::StatusOr<std::unique_ptr<Learner>> Create(const proto::RunConfig& config,
                                                         Transport* transport,
                                                         const LearnerOptions& options);

  // Goes on with the run a checkpoint holds: its configuration, tables, model, planning
  // stream, counters, episodes and each actor's sequence. Refuses, saying why, a checkpoint
  // whose contents do not fit its own configuration.
  static absl::StatusOr<std::unique_ptr<Learner>> Resume(const proto::Checkpoint& checkpoint,
                                                         Transport* transport,
                                                         const LearnerOptions& options);
  // Everything Resume needs, as of now.
  proto::Checkpoint MakeCheckpoint() const;
  // Writes MakeCheckpoint() to options.checkpoint_path (atomically).
  absl::Status WriteCheckpoint() const;

  // Publishes the configuration and a first table, then learns until the run ends (episodes,
  // time) or `stop` becomes true; always ends with a "done" snapshot and final stats.
  // As a standby (options.standby) it first takes the active learner's newest tables, then
  // applies every batch as the active one does and publishes nothing but its announcement,
  // until no active learner of the run is alive: then it takes over with a higher epoch and
  // goes on as above. A standby stopped, or whose active learner ended the run, ends without
  // publishing. Returns Aborted when another active learner supersedes this one (a higher
  // epoch: one that took over while this one was taken for dead); it then publishes nothing more.
  absl::Status Run(const std::atomic<bool>& stop);
  bool active() const { return active_; }
  uint64_t epoch() const { return epoch_; }

  // One envelope of the transitions topic: checked, then applied or dropped and counted.
  void Ingest(const Envelope& envelope);
  // The stats message as of now.
  proto::Stats MakeStats(absl::Time now);
  // The acknowledgements a snapshot published at `now` carries: the newest sequence number of
  // every process heard from within options.identity_expiry (alive or waiting for this very
  // acknowledgement), at most kMaxActors * kMaxIncarnations.
  std::vector<ActorAck> Acks(absl::Time now) const;

  const RunSetup& setup() const { return *setup_; }
  const proto::RunConfig& config() const { return config_; }
  const AgentTables& tables() const { return dyna_.tables(); }
  uint64_t table_version() const { return version_; }
  // The run ended because a background evaluation reached LearnerOptions::until_*.
  bool quality_reached() const { return quality_reached_; }
  uint64_t transitions_total() const { return transitions_total_; }
  uint64_t planning_updates() const { return dyna_.planning_updates(); }
  // Empty unless options.keep_episode_log.
  const std::vector<EpisodeLogRow>& episodes() const { return episodes_; }
  uint64_t episodes_total() const { return episodes_total_; }
  // The newest kMaxStatsLog stats messages, oldest first.
  const std::deque<proto::Stats>& stats_log() const { return stats_log_; }
  const std::map<std::string, uint64_t>& dropped() const { return dropped_; }
  uint64_t snapshot_bytes() const { return snapshot_bytes_; }
  // Actor ids and processes it keeps state for now (at most kMaxActors, kMaxIncarnations
  // each: common/wire/wire.h).
  size_t actors_tracked() const { return actors_.size(); }
  size_t processes_tracked() const;
  // Snapshots and stats messages it did not send: larger than kMaxSnapshotBytes,
  // kMaxStatsBytes.
  uint64_t sends_refused() const { return sends_refused_; }
  // Keyframes sent because an actor was behind (ActorBehind), not because one was due.
  uint64_t keyframes_for_behind() const { return keyframes_for_behind_; }
  // A standby's: the active learner's keyframes and deltas whose tables it took.
  uint64_t keyframes_followed() const { return keyframes_followed_; }
  uint64_t deltas_followed() const { return deltas_followed_; }

 private:
  // One process of an actor id: its sequence numbers are its own.
  struct Incarnation {
    // The DDS participant whose writer sent its first batch (Envelope::origin): only that one
    // may send more under this identity (0: not known yet, as after a resume).
    uint64_t origin = 0;
    uint64_t last_seq = 0;
    double blocked_s = 0;  // since this learner first heard of it (the process reports its own)
    // What the process reported when this learner first heard from it: 0 for a new process; its
    // report then for one restored from a checkpoint (unset until it is heard from), so that its
    // counters start again at the resume.
    std::optional<double> blocked_base = 0.0;
    absl::Time last_seen;
    // Known from the active learner's acknowledgements (a standby's start): what this learner
    // then receives up to last_seq is in the tables it took, so it is skipped, not counted.
    bool from_snapshot = false;
    uint64_t following = 0;                        // the learner its newest batch says it follows
    std::map<std::string, uint64_t> dropped = {};  // what the process says it dropped
    EpisodeTrack track = {};                       // its stream, as the audit follows it
  };
  struct ActorState {
    std::map<uint64_t, Incarnation> incarnations;  // by the batch's incarnation number
    uint64_t transitions = 0;
    uint64_t batches = 0;
    uint64_t lost = 0;
    uint64_t duplicates = 0;
    uint64_t episodes = 0;
    uint64_t policy_lag = 0;
    uint64_t table_version = 0;  // its newest batch acted on these tables, since version_since
    absl::Time version_since;
    double blocked_s = 0;          // summed over its processes' newest reports
    uint32_t foreign_readers = 0;  // in its newest batch
    // Sent a batch to this learner: one only restored from a checkpoint is not in the stats.
    bool heard = false;
    absl::Time last_seen;
  };

  Learner(const proto::RunConfig& config, std::unique_ptr<RunSetup> setup,
          const LearnerOptions& options);
  // The tables to the actors, as a delta unless `keyframe` (or one is due).
  absl::Status Broadcast(bool done, bool keyframe = false);
  absl::Status PublishStats(absl::Time now, bool done);
  // Counts a dropped batch; the log says so at most once a second. A process (DDS
  // participant) with kQuarantineRefusals refused batches within kQuarantineWindow is
  // quarantined for kQuarantineTime: its batches are dropped unread ("quarantined").
  void Drop(DropReason reason, const Envelope& envelope);
  bool Quarantined(uint64_t origin, absl::Time now) const;
  std::vector<uint64_t> QuarantinedNow(absl::Time now) const;
  // Whether a new process `incarnation` of actor `id` fits the limits (kMaxActors,
  // kMaxIncarnations), making room by forgetting what expired or, among a full id's
  // processes, the one heard from longest ago when it is not alive.
  bool Admit(uint32_t id, uint64_t incarnation, absl::Time now);
  // A process known from a checkpoint or the active learner's snapshot (its acknowledgement),
  // not heard from itself since `last_seen`; false when it does not fit the limits.
  bool RestoreProcess(const ActorAck& ack, absl::Time last_seen, bool from_snapshot);
  // Forgets the processes, and the actor ids, not heard from for options_.identity_expiry.
  void ExpireIdle(absl::Time now);
  // Whether a process heard from at `last_seen` is still remembered at `now`.
  bool Remembered(absl::Time last_seen, absl::Time now) const {
    return now - last_seen <= options_.identity_expiry;
  }
  // Counts and logs (at most once a second) a message not sent for its size.
  void RefuseSend(const char* what, size_t bytes, size_t max);

  // The roles (learner/standby.cc). Reads the other learners' snapshots: their epochs and, for a
  // standby, the active one's tables and acknowledgements (taken once, TakeActiveState).
  void WatchOtherLearners(absl::Time now);
  // A standby: waits up to `wait` for a snapshot of the active learner published after this
  // learner's reader matched, and starts from it. False when none came.
  // Gives up early when `resync` and no active learner is alive.
  bool TakeActiveState(absl::Duration wait, const std::atomic<bool>& stop, bool resync = false);
  // A standby that missed batches since it took the state: takes the newest state again (what
  // it missed is in it, so it is not lost); if none comes, goes on with what it has and the
  // missed batches stay counted lost.
  void Resync(const std::atomic<bool>& stop);
  // Every kRoleCheck: a standby takes over when no active learner is alive; an active one is
  // superseded when the actors have left it for another live one.
  absl::Status CheckRole(absl::Time now);
  // A standby that took the state: a batch's transitions go into the model at once and wait in
  // pending_ for the active learner's next snapshot, which holds their updates and planning
  // (then they are dropped); at a takeover (or a checkpoint) what still waits is applied.
  void Defer(uint32_t actor, uint64_t incarnation, uint64_t seq,
             const std::vector<Transition>& transitions, absl::Time now);
  // The active learner's snapshot, newer than the tables held: taken, and what it holds dropped
  // from pending_.
  void Follow(AgentTables&& tables, const SnapshotInfo& info, absl::Time now);
  // A standby that took the state: the followed learner's deltas (WatchOtherLearners), each
  // applied once the tables hold its base (DeltaChain), as an actor applies them.
  void FollowDeltas(absl::Time now);
  // The tables held are those of `info` (a keyframe's or a delta's): its version and epoch,
  // and what its acknowledgements hold dropped from pending_.
  void Acknowledged(const SnapshotInfo& info, absl::Time now);
  void ApplyPending();
  // A standby's checkpoint holds what it acknowledges: the tables with the batches still
  // waiting applied. Its own tables stay the active learner's (the base of its next delta),
  // and those batches wait on.
  absl::Status WriteStandbyCheckpoint();
  // An actor's call for a learner (sequence number 0): remembered, never applied or sequenced.
  void HeardCall(const Envelope& e, const DecodedBatch& batch, absl::Time now);
  // Whether an actor called for a learner within the last second.
  bool Called(absl::Time now) const;
  // The learner the actors follow instead of this one: when every actor process heard from in
  // the last second says (in its batches) it follows another, that one (the last seen); else 0.
  uint64_t FollowedInstead(absl::Time now) const;
  absl::Status PublishConfig();
  absl::Status AnnounceStandby();

  proto::RunConfig config_;
  std::unique_ptr<RunSetup> setup_;
  LearnerOptions options_;
  DynaLearner dyna_;                  // the tables, the Dyna model and the planning stream
  std::unique_ptr<WorkerPool> pool_;  // options_.threads > 1
  TransitionAudit audit_{*setup_};    // every batch against the map (after setup_)
  std::unique_ptr<Writer> config_writer_, tables_writer_, deltas_writer_, stats_writer_;
  std::unique_ptr<Reader> transitions_reader_;
  // Refusals of the processes that sent refused batches (at most kMaxOriginsWatched).
  struct SenderRecord {
    uint32_t refusals = 0;
    absl::Time window_start;
    absl::Time until;  // quarantined until then
  };
  std::map<uint64_t, SenderRecord> origins_;
  std::unique_ptr<LearnerWatch> watch_;  // the run's other learners
  uint32_t other_learners_ = 0;          // as of the last stats
  static constexpr absl::Duration kRoleCheck = absl::Milliseconds(100);
  static constexpr size_t kMaxOtherLearners = 16;
  uint64_t origin_ = 0;           // this process's, as readers see it
  bool active_ = true;            // false while a standby
  bool superseded_ = false;       // another active learner has a higher epoch
  bool took_over_ = false;        // a standby took over in this Run (return_at_takeover)
  bool run_over_ = false;         // a standby saw the active learner's "done"
  bool quality_reached_ = false;  // options_.until_success and until_collisions
  std::optional<BackgroundEvalResult> quality_eval_;  // the evaluation that reached them
  std::unique_ptr<Reader> tables_reader_;             // the other learners' snapshots
  std::unique_ptr<Reader> deltas_reader_;             // a standby's, of the followed one's deltas
  DeltaChain deltas_;                                 // those waiting for their base
  // A standby's tables applied batches on their own (Defer, past kMaxPendingTransitions):
  // no delta applies to them until the next keyframe replaces them.
  bool tables_own_ = false;
  uint64_t keyframes_followed_ = 0, deltas_followed_ = 0;
  std::map<uint64_t, uint64_t> other_epochs_;  // origin -> newest epoch (at most 16)
  bool took_state_ = false;                    // a standby's, from the active one
  bool seen_active_ = false;                   // a standby saw an active learner alive
  // Actors that called for a learner (a batch with sequence number 0 and nothing in it: their
  // learner is gone), when last heard: a standby takes over only while some do, so that one cut
  // off from the run (a network partition) never becomes a second active learner.
  std::map<uint32_t, absl::Time> calls_;
  // A standby's batches that the tables it holds do not include yet (Defer).
  struct Pending {
    uint32_t actor = 0;
    uint64_t incarnation = 0, seq = 0;
    absl::Time received;
    std::vector<Transition> transitions;
  };
  std::deque<Pending> pending_;
  size_t pending_transitions_ = 0;
  // Beyond it the oldest are applied (snapshots that do not come); kPendingExpiry: one that no
  // snapshot's acknowledgement names (the active learner never had it) is dropped after it.
  static constexpr size_t kMaxPendingTransitions = size_t{1} << 20;
  // Keyframes at every broadcast for kStandbyWelcome after a standby not seen before shows
  // (Broadcast): it takes the state from one; and while one is alive, at least every
  // StandbyKeyframeInterval.
  static constexpr absl::Duration kStandbyWelcome = absl::Seconds(2);
  static constexpr size_t kMaxStandbysSeen = 64;
  std::set<uint64_t> standbys_seen_;
  absl::Time standby_welcome_until_ = absl::InfinitePast();
  static constexpr absl::Duration kPendingExpiry = absl::Seconds(5);
  uint64_t followed_ = 0;  // the active learner whose snapshots a standby takes
  // Since when this standby may take over (CheckRole; InfiniteFuture while it may not): the
  // standby of the lowest DDS participant id does at once, the others kStandbyDefer later.
  absl::Time may_take_over_since_ = absl::InfiniteFuture();
  absl::Time last_announcement_ = absl::InfinitePast();
  static constexpr absl::Duration kStandbyDefer = absl::Seconds(2);
  // TakeActiveState: per actor, the unbroken stretch of sequence numbers received last.
  struct Stretch {
    uint64_t first = 0, last = 0;
    absl::Time since;
  };
  std::map<uint32_t, Stretch> stretch_;
  bool transfer_any_ = false;              // TakeActiveState: any snapshot will do
  bool applying_kept_ = false;             // TakeActiveState: applying the batches kept meanwhile
  bool resync_ = false;                    // a standby missed batches: Resync
  std::map<uint32_t, uint64_t> gap_lost_;  // per actor, the batches it missed meanwhile
  absl::Time reader_created_;              // when transitions_reader_ matched
  absl::Time next_role_check_;

  uint64_t version_ = 0;
  uint64_t epoch_ = 0;                  // 0 for a fresh run, +1 per resume
  uint64_t broadcast_transitions_ = 0;  // transitions_total_ at the last broadcast
  uint64_t transitions_total_ = 0;
  uint64_t snapshot_bytes_ = 0;  // of the newest keyframe
  ValuePrecision precision_;     // of the values broadcast
  DeltaEncoder delta_;           // the tables as last broadcast
  absl::Time last_keyframe_;
  // An actor process alive whose batches have acted on the same tables for a second, this
  // many broadcasts (a second's worth, at least kBehindVersions) older than the newest, has
  // missed a delta, or joined with an older keyframe: a keyframe goes out then (Broadcast),
  // at most one per kBehindKeyframeSpacing, doubling while one stays behind.
  bool ActorBehind(absl::Time now) const;
  static constexpr uint64_t kBehindVersions = 20;
  static constexpr absl::Duration kBehindKeyframeSpacing = absl::Seconds(1);
  absl::Duration behind_spacing_ = kBehindKeyframeSpacing;  // doubles while one stays behind
  // While a standby is alive, keyframes at least this often (Broadcast).
  absl::Duration StandbyKeyframeInterval() const;
  uint64_t keyframes_for_behind_ = 0;  // sent for ActorBehind
  proto::TableTraffic tables_sent_;
  uint64_t sends_refused_ = 0;
  uint64_t seq_tables_ = 0, seq_deltas_ = 0, seq_stats_ = 0;
  std::map<uint32_t, ActorState> actors_;
  std::map<std::string, uint64_t> dropped_;
  std::vector<EpisodeLogRow> episodes_;
  uint64_t episodes_total_ = 0;
  std::deque<EpisodeLogRow> window_;
  std::deque<proto::Stats> stats_log_;  // a ring of kMaxStatsLog
  absl::Time start_;
  absl::Time last_stats_time_;
  absl::Time last_broadcast_;
  absl::Time last_expiry_;
  uint64_t last_stats_transitions_ = 0;
  uint64_t last_stats_planning_ = 0;
  absl::Time next_eval_;
  // Last: its thread reads setup_, so it goes first when the learner is destroyed.
  std::unique_ptr<BackgroundEval> eval_;
};

}  // namespace mndq

#endif  // MNDQ_LEARNER_LEARNER_H_
