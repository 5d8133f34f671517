#include "learner/learner.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/run/proto_convert.h"
#include "common/util/files.h"
#include "common/wire/wire.h"
#include "glog/logging.h"
#include "learner/checkpoint.h"

namespace mndq {
namespace {

constexpr absl::Duration kWriteTimeout = absl::Seconds(5);
constexpr absl::Duration kRebroadcast = absl::Milliseconds(500);
// Batches the run loop takes from the reader at a time.
constexpr int kTakeBatches = 64;
// How often the run loop forgets what expired (LearnerOptions::identity_expiry).
constexpr absl::Duration kExpiryInterval = absl::Seconds(1);

uint64_t SaturatingAdd(uint64_t a, uint64_t b) {
  uint64_t sum;
  return __builtin_add_overflow(a, b, &sum) ? ~uint64_t{0} : sum;
}

// An actor's report of what it dropped, with only the names of DropReason: anything else is
// summed under kOtherDropReason, so that no sender can add keys to the stats.
DropCounts KnownReasons(DropCounts reported) {
  uint64_t other = 0;
  bool any_other = false;
  for (auto it = reported.begin(); it != reported.end();) {
    if (DropReasonFromName(it->first)) {
      ++it;
      continue;
    }
    other = SaturatingAdd(other, it->second);
    any_other = true;
    it = reported.erase(it);
  }
  if (any_other) reported.emplace(kOtherDropReason, other);
  return reported;
}

}  // namespace

namespace {

// A keyframe must fit one sample (kMaxSnapshotBytes): a run whose tables do not would never
// reach its actors, so it is refused before it starts. Room is left for the header and the
// acknowledgements.
absl::Status SnapshotFits(const TableLayout& layout, const LearnerOptions& options) {
  const double risk_values = static_cast<double>(layout.num_risk_states) * layout.num_actions;
  const double values =
      static_cast<double>(layout.NumStates()) * layout.NumTables() * layout.num_actions +
      risk_values * (1 + kNumPatrolBehaviours) +
      static_cast<double>(layout.num_patrol_states) * kNumPatrolBehaviours;
  const bool f32 = options.wire_float32 && !options.lockstep;
  const double bytes = values * (f32 ? 4 : 8) + (1 << 20);
  if (bytes <= static_cast<double>(kMaxSnapshotBytes)) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrFormat(
      "the tables of this map and algorithm are %.1f MB as %s, more than the %d MB one "
      "snapshot may hold on the wire (kMaxSnapshotBytes)%s",
      values * (f32 ? 4 : 8) / 1e6, f32 ? "float32" : "float64", kMaxSnapshotBytes >> 20,
      f32                ? ": use a smaller map or fewer targets"
      : options.lockstep ? ": --lockstep sends float64; train without it"
                         : ": --wire_float32 (the default) halves them"));
}

}  // namespace

absl::StatusOr<std::unique_ptr<Learner>> Learner::Create(const proto::RunConfig& config,
                                                         Transport* transport,
                                                         const LearnerOptions& options) {
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::FromConfig(config);
  if (!setup.ok()) return setup.status();
  if (absl::Status fits = SnapshotFits((*setup)->layout(), options); !fits.ok()) return fits;
  std::unique_ptr<Learner> l(new Learner(config, std::move(*setup), options));
  auto config_writer = transport->CreateWriter(Topic::kConfig);
  auto tables_writer = transport->CreateWriter(Topic::kTables);
  // Deltas have a topic of their own (keep-last kTableDeltasDepth): a reliable reader delivers
  // one writer's samples in order, so behind a keyframe still in transit (34 MB on a 256x256
  // map) or a repaired loss they arrive in a burst, of which a keep-last-1 reader would keep
  // only the newest.
  auto deltas_writer = transport->CreateWriter(Topic::kTableDeltas);
  auto stats_writer = transport->CreateWriter(Topic::kStats);
  auto reader = transport->CreateReader(Topic::kTransitions);
  auto watch = LearnerWatch::Create(transport, options.run_id);
  auto tables_reader = transport->CreateReader(Topic::kTables);
  for (const absl::Status& s :
       {config_writer.status(), tables_writer.status(), deltas_writer.status(),
        stats_writer.status(), reader.status(), watch.status(), tables_reader.status()}) {
    if (!s.ok()) return s;
  }
  if (options.standby) {
    // A standby follows the deltas (standby.cc). Without them (DDS Security permissions made
    // before it did: deploy/security/make_certs.sh) it follows the keyframes, and the batches
    // since the newest wait in its model.
    if (auto deltas_reader = transport->CreateReader(Topic::kTableDeltas); deltas_reader.ok()) {
      l->deltas_reader_ = std::move(*deltas_reader);
    } else {
      LOG(WARNING) << "standby of run " << options.run_id << ": no reader of the table deltas ("
                   << deltas_reader.status().message()
                   << "); it follows the keyframes only (every --keyframe_interval_s)";
    }
  }
  l->reader_created_ = absl::Now();
  l->tables_reader_ = std::move(*tables_reader);
  l->origin_ = transport->origin();
  l->active_ = !options.standby;
  l->watch_ = std::move(*watch);
  l->config_writer_ = std::move(*config_writer);
  l->tables_writer_ = std::move(*tables_writer);
  l->deltas_writer_ = std::move(*deltas_writer);
  l->stats_writer_ = std::move(*stats_writer);
  l->transitions_reader_ = std::move(*reader);
  Learner* learner = l.get();
  l->transitions_reader_->SetSkip(
      [learner](uint64_t origin) { return learner->Quarantined(origin, absl::Now()); });
  return l;
}

Learner::Learner(const proto::RunConfig& config, std::unique_ptr<RunSetup> setup,
                 const LearnerOptions& options)
    : config_(config),
      setup_(std::move(setup)),
      options_(options),
      dyna_(setup_->variant(), setup_->params(), setup_->risk_states(), setup_->layout(),
            Rng(config.seed(), Rng::kLearnerOwner, Stream::kPlanning)),
      precision_(options.wire_float32 && !options.lockstep ? ValuePrecision::kFloat32
                                                           : ValuePrecision::kFloat64),
      delta_(setup_->layout(), options.lockstep ? 0.0 : options.delta_tolerance, precision_) {
  start_ = last_stats_time_ = absl::Now();
  if (options_.threads > 1) pool_ = std::make_unique<WorkerPool>(options_.threads);
  if (options_.eval_interval > absl::ZeroDuration() && options_.eval_episodes > 0) {
    std::optional<QualityBar> bar;
    if (options_.until_success <= 1) {
      bar = QualityBar{.success = options_.until_success, .collisions = options_.until_collisions};
    }
    eval_ = std::make_unique<BackgroundEval>(*setup_, options_.eval_episodes, config.seed(), bar);
  }
}

proto::Checkpoint Learner::MakeCheckpoint() const {
  proto::Checkpoint c;
  c.set_schema(kWireSchema);
  *c.mutable_config() = config_;
  c.mutable_tables()->ParseFromString(EncodeSnapshot(
      dyna_.tables(), {.version = version_, .transitions_applied = transitions_total_}));
  AddModelEntries(dyna_.model(), &c);
  for (uint64_t word : dyna_.planning_rng().GetState()) {
    c.add_planning_rng(word);
  }
  c.set_planning_updates(dyna_.planning_updates());
  c.set_transitions_total(transitions_total_);
  // The whole log, or (not kept) the stats window only; the count either way.
  for (const EpisodeLogRow& row :
       options_.keep_episode_log ? episodes_
                                 : std::vector<EpisodeLogRow>(window_.begin(), window_.end())) {
    ToProto(row.summary, c.add_episodes());
    c.add_episode_actors(row.actor);
  }
  c.set_episodes_total(episodes_total_);
  // What expired is not checkpointed: a resumed learner does not inherit a flood.
  const absl::Time now = absl::Now();
  for (const auto& [id, a] : actors_) {
    for (const auto& [number, inc] : a.incarnations) {
      if (!Remembered(inc.last_seen, now)) continue;
      proto::ActorAck* ack = c.add_actors();
      ack->set_actor_id(id);
      ack->set_incarnation(number);
      ack->set_seq(inc.last_seq);
    }
  }
  c.set_written_unix_ns(absl::ToUnixNanos(now));
  c.set_run_id(options_.run_id);
  c.set_epoch(epoch_);
  return c;
}

absl::Status Learner::WriteCheckpoint() const {
  if (options_.checkpoint_path.empty()) return absl::OkStatus();
  if (options_.before_checkpoint) options_.before_checkpoint();
  return WriteFileAtomically(options_.checkpoint_path, EncodeCheckpointFile(MakeCheckpoint()));
}

absl::StatusOr<std::unique_ptr<Learner>> Learner::Resume(const proto::Checkpoint& c,
                                                         Transport* transport,
                                                         const LearnerOptions& options) {
  absl::StatusOr<std::unique_ptr<Learner>> made = Create(c.config(), transport, options);
  if (!made.ok()) return made.status();
  Learner& l = **made;
  auto refuse = [](absl::string_view why) {
    return absl::InvalidArgumentError(
        absl::StrCat("checkpoint does not fit its configuration: ", why));
  };
  absl::StatusOr<CheckpointLearningState> state = DecodeLearningState(c, l.setup_->layout());
  if (!state.ok()) return state.status();
  l.dyna_.mutable_tables() = std::move(state->tables);
  l.dyna_.mutable_model() = std::move(state->model);
  l.dyna_.planning_rng().SetState(state->planning_rng);
  l.dyna_.set_planning_updates(state->planning_updates);
  if (c.episodes_size() != c.episode_actors_size()) return refuse("the episode log");
  // Checkpoints before episodes_total existed hold the whole log.
  l.episodes_total_ = c.has_episodes_total() ? c.episodes_total() : c.episodes_size();
  if (l.episodes_total_ < static_cast<uint64_t>(c.episodes_size()))
    return refuse("the episode count");
  if (options.keep_episode_log && l.episodes_total_ != static_cast<uint64_t>(c.episodes_size())) {
    return refuse(absl::StrCat("it holds the last ", c.episodes_size(), " of ", l.episodes_total_,
                               " episodes (mndq_learner's), not the whole log"));
  }
  for (int i = 0; i < c.episodes_size(); ++i) {
    const EpisodeLogRow row{.actor = c.episode_actors(i), .summary = FromProto(c.episodes(i))};
    if (options.keep_episode_log) l.episodes_.push_back(row);
    l.window_.push_back(row);
    if (static_cast<int>(l.window_.size()) > options.stats_window) l.window_.pop_front();
  }
  const absl::Time now = absl::Now();
  // Within the limits (an older learner's checkpoint may hold more): the lowest ids first.
  int skipped = 0;
  for (const proto::ActorAck& ack : c.actors()) {
    // Not seen since the checkpoint: not alive until it sends again.
    skipped += !l.RestoreProcess(
        {.actor_id = ack.actor_id(), .incarnation = ack.incarnation(), .seq = ack.seq()},
        now - options.actor_timeout - absl::Seconds(1),
        /*from_snapshot=*/false);
  }
  if (skipped > 0) {
    LOG(WARNING) << "checkpoint: " << skipped << " of " << c.actors_size()
                 << " actor processes past the limits (" << kMaxActors << " ids, "
                 << kMaxIncarnations << " processes each) not taken";
  }
  l.version_ = state->table_version;
  l.epoch_ = c.epoch() + 1;
  l.transitions_total_ = c.transitions_total();
  l.broadcast_transitions_ = l.transitions_total_;
  l.last_stats_transitions_ = l.transitions_total_;  // rates count from the resume on
  l.last_stats_planning_ = c.planning_updates();
  LOG(INFO) << "resumed run " << options.run_id << " at table version " << l.version_ << ", "
            << l.transitions_total_ << " transitions, " << l.episodes_total_ << " episodes";
  return made;
}

void Learner::Drop(DropReason why, const Envelope& e) {
  const absl::string_view reason = DropReasonName(why);
  const uint64_t n = ++dropped_[std::string(reason)];
  LOG_EVERY_T(WARNING, 1) << "dropped a transition batch from sender " << e.sender << ": " << reason
                          << " (" << n << " for this reason so far)";
  if (e.origin == 0 || why == DropReason::kQuarantined) return;
  // Refusals per process (DDS participant), in windows of kQuarantineWindow.
  const absl::Time now = absl::Now();
  if (origins_.size() >= kMaxOriginsWatched && !origins_.contains(e.origin)) {
    std::erase_if(origins_, [&](const auto& o) {
      return now - o.second.window_start > kQuarantineWindow && now >= o.second.until;
    });
    if (origins_.size() >= kMaxOriginsWatched) return;
  }
  SenderRecord& r = origins_[e.origin];
  if (now - r.window_start > kQuarantineWindow) r = {.window_start = now, .until = r.until};
  if (++r.refusals < kQuarantineRefusals) return;
  r.until = now + kQuarantineTime;
  r.refusals = 0;
  LOG(WARNING) << "quarantined DDS participant " << e.origin << " (sender " << e.sender << ") for "
               << absl::FormatDuration(kQuarantineTime) << ": " << kQuarantineRefusals
               << " of its batches refused within " << absl::FormatDuration(kQuarantineWindow);
}

bool Learner::Quarantined(uint64_t origin, absl::Time now) const {
  const auto it = origins_.find(origin);
  return it != origins_.end() && now < it->second.until;
}

std::vector<uint64_t> Learner::QuarantinedNow(absl::Time now) const {
  std::vector<uint64_t> out;
  for (const auto& [origin, r] : origins_) {
    if (now < r.until) out.push_back(origin);
  }
  return out;
}

size_t Learner::processes_tracked() const {
  size_t n = 0;
  for (const auto& [id, a] : actors_) n += a.incarnations.size();
  return n;
}

bool Learner::Admit(uint32_t id, uint64_t incarnation, absl::Time now) {
  auto found = actors_.find(id);
  if (found == actors_.end()) {
    if (actors_.size() >= static_cast<size_t>(kMaxActors)) ExpireIdle(now);
    if (actors_.size() < static_cast<size_t>(kMaxActors)) return true;
    LOG_EVERY_T(WARNING, 1) << "refused actor id " << id << ": the learner tracks " << kMaxActors
                            << " actor ids already (a new one is taken when one of them has "
                            << "not been heard from for "
                            << absl::FormatDuration(options_.identity_expiry) << ")";
    return false;
  }
  std::map<uint64_t, Incarnation>& processes = found->second.incarnations;
  std::erase_if(processes, [&](const auto& p) { return !Remembered(p.second.last_seen, now); });
  if (processes.size() < static_cast<size_t>(kMaxIncarnations)) return true;
  const auto oldest = std::min_element(
      processes.begin(), processes.end(),
      [](const auto& x, const auto& y) { return x.second.last_seen < y.second.last_seen; });
  if (now - oldest->second.last_seen > options_.actor_timeout) {
    processes.erase(oldest);
    return true;
  }
  LOG_EVERY_T(WARNING, 1) << "refused process " << incarnation << " of actor id " << id << ": "
                          << kMaxIncarnations << " processes of that id are alive";
  return false;
}

void Learner::ExpireIdle(absl::Time now) {
  last_expiry_ = now;
  for (auto a = actors_.begin(); a != actors_.end();) {
    if (Remembered(a->second.last_seen, now) &&
        a->second.incarnations.size() <= 1) {  // the common case: nothing to look at
      ++a;
      continue;
    }
    std::map<uint64_t, Incarnation>& processes = a->second.incarnations;
    const size_t before = processes.size();
    std::erase_if(processes, [&](const auto& p) { return !Remembered(p.second.last_seen, now); });
    if (processes.empty()) {
      a = actors_.erase(a);
      continue;
    }
    if (processes.size() != before) {
      a->second.blocked_s = 0;
      for (const auto& [number, p] : processes) a->second.blocked_s += p.blocked_s;
    }
    ++a;
  }
}

bool Learner::RestoreProcess(const ActorAck& ack, absl::Time last_seen, bool from_snapshot) {
  const auto found = actors_.find(ack.actor_id);
  if (found == actors_.end() ? actors_.size() >= kMaxActors
                             : found->second.incarnations.size() >= kMaxIncarnations &&
                                   !found->second.incarnations.contains(ack.incarnation)) {
    return false;
  }
  ActorState& a = actors_[ack.actor_id];
  a.incarnations[ack.incarnation] = {.last_seq = ack.seq,
                                     .blocked_base = std::nullopt,
                                     .last_seen = last_seen,
                                     .from_snapshot = from_snapshot};
  a.last_seen = last_seen;
  return true;
}

void Learner::RefuseSend(const char* what, size_t bytes, size_t max) {
  ++sends_refused_;
  LOG_EVERY_T(ERROR, 1) << "did not send a " << what << " of " << bytes << " bytes: more than "
                        << max << " (" << sends_refused_ << " messages not sent so far)";
}

void Learner::Ingest(const Envelope& e) {
  // Before anything is parsed: a quarantined sender costs a lookup (and the reader does not
  // copy its payloads: the skip set in Create).
  if (e.skipped || (e.origin != 0 && !origins_.empty() && Quarantined(e.origin, absl::Now()))) {
    return Drop(DropReason::kQuarantined, e);
  }
  if (e.run_id != options_.run_id) return Drop(DropReason::kRunId, e);
  if (e.sender > kMaxActorId) return Drop(DropReason::kSender, e);
  // The actor DDS says the writer is for (its partition; with Security, its identity's only).
  if (e.bound_sender.has_value() && *e.bound_sender != e.sender) {
    return Drop(DropReason::kImpostor, e);
  }
  DecodedBatch batch;
  DropReason reason = DropReason::kDecode;
  if (!DecodeBatch(e.payload, setup_->map(), setup_->params(), setup_->layout(), &batch, &reason)) {
    return Drop(reason, e);
  }
  if (batch.actor_id != e.sender) return Drop(DropReason::kSender, e);
  const absl::Time now = absl::Now();
  if (e.seq == 0) return HeardCall(e, batch, now);
  // Nothing is made for a sender before its batch passed every check: state only for what
  // is applied.
  const auto found = actors_.find(e.sender);
  const Incarnation* known = nullptr;
  if (found != actors_.end()) {
    const auto it = found->second.incarnations.find(batch.incarnation);
    if (it != found->second.incarnations.end()) known = &it->second;
  }
  // The process's identity is its DDS writer's, not the payload's: a batch of another
  // participant never moves this process's sequence (or anything else of it).
  if (known != nullptr && known->origin != 0 && e.origin != known->origin) {
    return Drop(DropReason::kImpostor, e);
  }
  const uint64_t last_seq = known == nullptr ? 0 : known->last_seq;
  if (e.seq - std::min(e.seq, last_seq) > kMaxSeqGap) {
    return Drop(DropReason::kSequence, e);
  }
  if (e.seq <= last_seq) {
    if (known->from_snapshot) return;  // in the tables a standby took (standby.cc)
    ++found->second.duplicates;
    return Drop(DropReason::kDuplicate, e);
  }
  // Possible on the map and consistent with the sender's stream (learner/transition_audit.h).
  EpisodeTrack track = known == nullptr ? EpisodeTrack{} : known->track;
  if (const std::optional<DropReason> why = audit_.Audit(e.seq, &batch, &track)) {
    LOG_EVERY_T(WARNING, 1) << "actor " << e.sender << ": " << audit_.refusal();
    return Drop(*why, e);
  }
  if (known == nullptr && !Admit(e.sender, batch.incarnation, now)) {
    return Drop(DropReason::kIdentities, e);
  }
  ActorState& a = actors_[e.sender];
  auto [it, first] = a.incarnations.try_emplace(batch.incarnation);
  Incarnation& inc = it->second;
  inc.track = track;
  if (first && a.incarnations.size() > 1) {
    LOG_EVERY_T(INFO, 1) << "actor " << e.sender << ": a new process (incarnation "
                         << batch.incarnation << ")";
  }
  int concurrent = 0;
  for (const auto& [number, other] : a.incarnations) {
    concurrent += &other == &inc || now - other.last_seen <= options_.actor_timeout;
  }
  if (concurrent > 1) {
    LOG_EVERY_T(WARNING, 5) << "actor id " << e.sender << " is used by " << concurrent
                            << " processes at once; give each actor its own --actor_id";
  }
  if (e.seq > inc.last_seq + 1) {
    a.lost += e.seq - inc.last_seq - 1;
    // A standby that missed batches (cut off, paused) takes the active learner's state again.
    if (!active_ && took_state_ && !applying_kept_) {
      resync_ = true;
      gap_lost_[e.sender] += e.seq - inc.last_seq - 1;
    }
    LOG_EVERY_T(WARNING, 1) << "actor " << e.sender << ": " << e.seq - inc.last_seq - 1
                            << " batch(es) missing before seq " << e.seq;
  }
  inc.origin = e.origin;
  inc.from_snapshot = false;
  inc.following = batch.following;
  inc.last_seq = e.seq;
  inc.last_seen = a.last_seen = now;
  if (!inc.blocked_base.has_value()) inc.blocked_base = batch.blocked_s;
  inc.blocked_s = std::max(0.0, batch.blocked_s - *inc.blocked_base);
  a.foreign_readers = batch.foreign_readers;
  inc.dropped = batch.dropped.empty() ? DropCounts{} : KnownReasons(std::move(batch.dropped));
  a.blocked_s = 0;
  for (const auto& [number, other] : a.incarnations) a.blocked_s += other.blocked_s;
  a.heard = true;
  ++a.batches;
  a.transitions += batch.transitions.size();
  a.policy_lag = version_ > batch.table_version ? version_ - batch.table_version : 0;
  if (batch.table_version != a.table_version) {
    a.table_version = batch.table_version;
    a.version_since = now;
  }
  if (!active_ && took_state_) {
    Defer(e.sender, batch.incarnation, e.seq, batch.transitions, now);
  } else {
    dyna_.LearnBatch(batch.transitions, pool_.get());
  }
  transitions_total_ += batch.transitions.size();
  for (const EpisodeSummary& s : batch.episodes) {
    // A batch can finish several episodes; the run's log stops at max_episodes exactly.
    if (static_cast<int64_t>(episodes_total_) >= options_.max_episodes) break;
    ++a.episodes;
    ++episodes_total_;
    const EpisodeLogRow row{.actor = e.sender, .number = episodes_total_, .summary = s};
    if (options_.keep_episode_log) episodes_.push_back(row);
    if (options_.on_episode) options_.on_episode(row);
    window_.push_back(row);
    if (static_cast<int>(window_.size()) > options_.stats_window) window_.pop_front();
  }
}

std::vector<ActorAck> Learner::Acks(absl::Time now) const {
  // Processes heard from recently, not only those alive: an actor that waits for its
  // acknowledgement (flow control) sends nothing meanwhile.
  std::vector<ActorAck> acks;
  for (const auto& [id, a] : actors_) {
    for (const auto& [number, inc] : a.incarnations) {
      if (!Remembered(inc.last_seen, now)) continue;
      acks.push_back({.actor_id = id, .incarnation = number, .seq = inc.last_seq});
    }
  }
  return acks;
}

absl::Status Learner::Broadcast(bool done, bool keyframe) {
  ++version_;
  broadcast_transitions_ = transitions_total_;
  const absl::Time now = absl::Now();
  SnapshotInfo info{.version = version_,
                    .transitions_applied = transitions_total_,
                    .done = done,
                    .published_unix_ns = absl::ToUnixNanos(now),
                    .epoch = epoch_,
                    .episodes_total = episodes_total_};
  info.acks = Acks(now);
  if (info.acks.size() > static_cast<size_t>(kMaxAcks)) {
    RefuseSend("table snapshot", info.acks.size(), kMaxAcks);
    return absl::OkStatus();
  }
  // The run's last tables, and the first after a gap, go out whole; so do tables at least
  // every keyframe interval, which bounds how long an actor that missed a delta waits.
  // A standby takes the state from a keyframe (learner/standby.cc; then it follows the deltas
  // as the actors do): they go out at every broadcast for kStandbyWelcome after a new one
  // shows, so that it takes the state at once (it needs a keyframe newer than its reader whose
  // acknowledgements cover 300 ms of what it received), and while one is alive at least every
  // StandbyKeyframeInterval, for one that missed batches or deltas (cut off, paused) and takes
  // the state again (Resync): it says nothing to this learner, which cannot tell.
  bool standby_alive = false;
  if (watch_ != nullptr) {
    for (uint64_t id : watch_->Standbys()) {
      if (standbys_seen_.size() >= kMaxStandbysSeen) standbys_seen_.clear();
      if (standbys_seen_.insert(id).second) standby_welcome_until_ = now + kStandbyWelcome;
      standby_alive = true;
    }
  }
  const absl::Duration interval =
      standby_alive ? std::min(options_.keyframe_interval, StandbyKeyframeInterval())
                    : options_.keyframe_interval;
  const bool due = keyframe || done || !delta_.has_base() || now < standby_welcome_until_ ||
                   now - last_keyframe_ >= interval;
  // An actor that missed a delta (or joined with an older keyframe) catches up now, not at the
  // next interval; while one stays behind, the spacing doubles (a keyframe that takes longer
  // than the spacing to arrive is not replaced before it does, and a process that only claims
  // old tables draws fewer and fewer).
  const bool actor_behind = options_.keyframe_interval > absl::ZeroDuration() && ActorBehind(now);
  if (!actor_behind) behind_spacing_ = kBehindKeyframeSpacing;
  const bool behind = !due && actor_behind && now - last_keyframe_ >= behind_spacing_;
  if (behind) {
    ++keyframes_for_behind_;
    behind_spacing_ = std::min(2 * behind_spacing_, options_.keyframe_interval);
  }
  keyframe = due || behind;
  std::string payload;
  if (delta_.has_base() && options_.keyframe_interval > absl::ZeroDuration()) {
    // A keyframe's version goes out as a delta too: an actor that holds the version before it
    // goes on at once, without waiting for the keyframe (slower to arrive: 34 MB on a 256x256
    // map), and only one that missed a delta needs the keyframe.
    size_t rows = 0;
    payload = delta_.Encode(dyna_.tables(), info, &rows, &dyna_.dirty(), /*exact=*/keyframe);
    // A delta of most of the tables' rows (early in a run, or a big planning sweep) saves
    // nothing (DeltaEncoder::Saves).
    if (delta_.Saves(rows)) {
      tables_sent_.set_deltas(tables_sent_.deltas() + 1);
      tables_sent_.set_delta_bytes(tables_sent_.delta_bytes() + payload.size());
      tables_sent_.set_delta_rows(tables_sent_.delta_rows() + rows);
      if (!keyframe) tables_sent_.set_full_bytes(tables_sent_.full_bytes() + snapshot_bytes_);
      if (absl::Status s = deltas_writer_->Write({.run_id = options_.run_id,
                                                  .sender = kLearnerSender,
                                                  .seq = ++seq_deltas_,
                                                  .payload = payload},
                                                 kWriteTimeout);
          !s.ok() || !keyframe) {
        return s;
      }
    } else {
      keyframe = true;
    }
  }
  payload = EncodeSnapshot(dyna_.tables(), info, precision_);
  if (payload.size() > kMaxSnapshotBytes) {
    RefuseSend("table snapshot", payload.size(), kMaxSnapshotBytes);
    return absl::OkStatus();
  }
  delta_.Keyframe(dyna_.tables());
  dyna_.dirty().Clear();  // the keyframe is the base: nothing changed since
  last_keyframe_ = now;
  snapshot_bytes_ = payload.size();
  tables_sent_.set_keyframes(tables_sent_.keyframes() + 1);
  tables_sent_.set_keyframe_bytes(tables_sent_.keyframe_bytes() + payload.size());
  tables_sent_.set_full_bytes(tables_sent_.full_bytes() + payload.size());
  return tables_writer_->Write({.run_id = options_.run_id,
                                .sender = kLearnerSender,
                                .seq = ++seq_tables_,
                                .payload = payload},
                               kWriteTimeout);
}

bool Learner::ActorBehind(absl::Time now) const {
  const uint64_t behind = std::max<uint64_t>(
      kBehindVersions,
      static_cast<uint64_t>(absl::FDivDuration(absl::Seconds(1), options_.broadcast_interval)));
  // Far behind, and on the same tables for a second: stuck, not batches that waited in this
  // learner's inbox (their versions move on).
  for (const auto& [id, a] : actors_) {
    if (now - a.last_seen <= options_.actor_timeout && a.policy_lag >= behind &&
        now - a.version_since >= absl::Seconds(1)) {
      return true;
    }
  }
  return false;
}

absl::Duration Learner::StandbyKeyframeInterval() const {
  // 1 s for a small map's tables, longer for large ones (at most about 4 MB/s of keyframes).
  return std::clamp(absl::Seconds(static_cast<double>(snapshot_bytes_) / 4e6), absl::Seconds(1),
                    absl::Seconds(5));
}

proto::Stats Learner::MakeStats(absl::Time now) {
  proto::Stats s;
  s.set_schema(kWireSchema);
  s.set_run_id(options_.run_id);
  s.set_elapsed_s(absl::ToDoubleSeconds(now - start_));
  s.set_epoch(epoch_);
  s.set_unix_time(absl::ToDoubleSeconds(now - absl::UnixEpoch()));
  s.set_planning_updates_total(dyna_.planning_updates());
  *s.mutable_tables_sent() = tables_sent_;
  s.set_table_version(version_);
  s.set_transitions_total(transitions_total_);
  const double dt = std::max(1e-9, absl::ToDoubleSeconds(now - last_stats_time_));
  s.set_transitions_per_s((transitions_total_ - last_stats_transitions_) / dt);
  s.set_planning_updates_per_s((dyna_.planning_updates() - last_stats_planning_) / dt);
  s.set_episodes_total(episodes_total_);
  s.set_window_episodes(window_.size());
  std::vector<EpisodeSummary> recent;
  for (const EpisodeLogRow& row : window_) recent.push_back(row.summary);
  const EpisodeMeans window = Average(recent);
  s.set_mean_reward(window.reward);
  s.set_mean_steps(window.steps);
  s.set_mean_collisions(window.collisions);
  s.set_success_rate(window.success_rate);
  uint32_t alive = 0;
  uint64_t lost = 0;
  for (const auto& [id, a] : actors_) {
    if (!a.heard) continue;  // restored from the checkpoint, not heard from since
    proto::ActorStats* as = s.add_actors();
    as->set_actor_id(id);
    as->set_alive(now - a.last_seen <= options_.actor_timeout);
    as->set_last_seen_s(absl::ToDoubleSeconds(now - a.last_seen));
    as->set_policy_lag(a.policy_lag);
    as->set_transitions(a.transitions);
    as->set_batches(a.batches);
    as->set_lost(a.lost);
    as->set_duplicates(a.duplicates);
    as->set_episodes(a.episodes);
    int processes = 0;
    for (const auto& [number, inc] : a.incarnations) {
      processes += now - inc.last_seen <= options_.actor_timeout;
    }
    as->set_processes(processes);
    as->set_blocked_s(a.blocked_s);
    as->set_foreign_readers(a.foreign_readers);
    for (const auto& [number, inc] : a.incarnations) {
      for (const auto& [reason, count] : inc.dropped) {
        uint64_t& sum = (*as->mutable_dropped())[reason];
        sum = SaturatingAdd(sum, count);
      }
    }
    alive += as->alive();
    lost += a.lost;
  }
  s.set_actors_alive(alive);
  uint64_t dropped_total = 0;
  for (const auto& [reason, count] : dropped_) {
    (*s.mutable_dropped())[reason] = count;
    dropped_total += count;
  }
  s.set_dropped_total(dropped_total);
  s.set_lost_total(lost);
  s.set_episodes_unverified(audit_.episodes_unverified());
  s.set_sends_refused(sends_refused_);
  s.set_other_learners(other_learners_);
  for (uint64_t origin : QuarantinedNow(now)) s.add_quarantined(origin);
  if (eval_ != nullptr) {
    if (const std::optional<BackgroundEvalResult> r =
            quality_eval_.has_value() ? quality_eval_ : eval_->Latest();
        r.has_value()) {
      proto::GreedyEval* g = s.mutable_eval();
      g->set_table_version(r->table_version);
      g->set_elapsed_s(r->elapsed_s);
      g->set_episodes(r->eval.episodes);
      g->set_success_rate(r->eval.success_rate);
      g->set_mean_collisions(r->eval.mean_collisions);
      g->set_mean_steps(r->eval.mean_steps);
      g->set_mean_reward(r->eval.mean_reward);
      g->set_eval_seconds(r->eval_seconds);
    }
  }
  return s;
}

absl::Status Learner::PublishStats(absl::Time now, bool done) {
  const std::vector<uint64_t> others = watch_->Others();
  other_learners_ = others.size();
  if (!others.empty()) {
    LOG_EVERY_T(ERROR, 10) << "another learner publishes run " << options_.run_id
                           << " (DDS participant " << others.front() << ", " << others.size()
                           << " in all): the actors follow only one of them; stop the one "
                           << "started by mistake";
  }
  proto::Stats s = MakeStats(now);
  s.set_done(done);
  last_stats_time_ = now;
  last_stats_transitions_ = transitions_total_;
  last_stats_planning_ = dyna_.planning_updates();
  std::string payload = s.SerializeAsString();
  if (payload.size() > kMaxStatsBytes) {
    RefuseSend("stats message", payload.size(), kMaxStatsBytes);
    s.set_sends_refused(sends_refused_);
  }
  stats_log_.push_back(s);
  if (stats_log_.size() > kMaxStatsLog) stats_log_.pop_front();
  if (options_.on_stats) options_.on_stats(s);
  if (payload.size() > kMaxStatsBytes) return absl::OkStatus();
  return stats_writer_->Write({.run_id = options_.run_id,
                               .sender = kLearnerSender,
                               .seq = ++seq_stats_,
                               .payload = std::move(payload)},
                              kWriteTimeout);
}

absl::Status Learner::Run(const std::atomic<bool>& stop) {
  // The second Run of a standby that took over (return_at_takeover) goes on where it was.
  const bool going_on = took_over_;
  took_over_ = false;
  if (!going_on) start_ = last_stats_time_ = absl::Now();
  if (!active_) {
    if (absl::Status s = AnnounceStandby(); !s.ok()) return s;
    if (!TakeActiveState(absl::Seconds(10), stop) && !stop.load()) {
      LOG(WARNING) << "standby of run " << options_.run_id
                   << ": no snapshot of the active learner within 10 s; starting from what it has";
    }
  } else if (!going_on) {
    if (absl::Status s = PublishConfig(); !s.ok()) return s;
    if (absl::Status s = Broadcast(false); !s.ok()) return s;
  }
  absl::Time next_broadcast = start_ + options_.broadcast_interval;
  absl::Time next_stats = start_ + options_.stats_interval;
  absl::Time next_checkpoint = start_ + options_.checkpoint_interval;
  const absl::Time end = options_.max_time == absl::InfiniteDuration() ? absl::InfiniteFuture()
                                                                       : start_ + options_.max_time;
  // Snapshots, stats and checkpoints when they are due; also between the batches of a big
  // inbox, so that a long backlog does not delay the snapshots the actors wait for.
  auto tick = [&]() -> absl::Status {
    const absl::Time now = absl::Now();
    if (now - last_expiry_ >= kExpiryInterval) ExpireIdle(now);
    if (now >= next_role_check_) {
      if (absl::Status s = CheckRole(now); !s.ok()) return s;
      next_role_check_ = now + kRoleCheck;
    }
    if (!active_ || superseded_) {
      // A standby publishes nothing; its checkpoints are its own (below).
      next_broadcast = next_stats = now + options_.broadcast_interval;
    } else if (now >= next_broadcast) {
      // Unchanged tables go out again now and then: a snapshot an actor never got (its reader
      // keeps one per sender, and anyone can write under the learner's key) would otherwise
      // leave it waiting for an acknowledgement for ever.
      if (transitions_total_ != broadcast_transitions_) {
        if (absl::Status s = Broadcast(false); !s.ok()) return s;
        last_broadcast_ = now;
      } else if (now - last_broadcast_ >= kRebroadcast) {
        if (absl::Status s = Broadcast(false, /*keyframe=*/true); !s.ok()) return s;
        last_broadcast_ = now;
      }
      next_broadcast = now + options_.broadcast_interval;
    }
    if (eval_ != nullptr && active_ && !superseded_) {
      // Busy with the previous tables: offered again at the next tick.
      if (now >= next_eval_ &&
          eval_->Offer(dyna_.tables(), version_, absl::ToDoubleSeconds(now - start_))) {
        next_eval_ = now + options_.eval_interval;
      }
      // The first evaluation that met the bar, even if newer ones came since: it ends the run,
      // and the stats from here on carry it.
      if (!quality_reached_) {
        quality_eval_ = eval_->FirstMeetingBar();
        quality_reached_ = quality_eval_.has_value();
      }
    }
    if (active_ && !superseded_ && now >= next_stats) {
      if (absl::Status s = PublishStats(now, false); !s.ok()) return s;
      next_stats = now + options_.stats_interval;
    }
    if (!options_.checkpoint_path.empty() && now >= next_checkpoint) {
      if (absl::Status s = active_ ? WriteCheckpoint() : WriteStandbyCheckpoint(); !s.ok()) {
        LOG(ERROR) << "checkpoint not written (the previous one stays): " << s;
      }
      next_checkpoint = absl::Now() + options_.checkpoint_interval;
    }
    return absl::OkStatus();
  };
  std::vector<Envelope> inbox;
  while (!stop.load() && !superseded_ && !run_over_ && !quality_reached_ &&
         (!active_ || static_cast<int64_t>(episodes_total_) < options_.max_episodes)) {
    const absl::Time now = absl::Now();
    if (active_ && now >= end) break;
    const absl::Time next = std::min({next_broadcast, next_stats, end});
    transitions_reader_->Wait(std::clamp(next - now, absl::ZeroDuration(), absl::Milliseconds(20)));
    inbox.clear();
    // In arrival order (the topic has no key), a few at a time: at most kTakeBatches ·
    // kMaxBatchBytes copied at once, however large the batches a sender floods with.
    absl::StatusOr<int> n = transitions_reader_->Take(&inbox, kTakeBatches);
    if (!n.ok()) return n.status();
    for (const Envelope& e : inbox) {
      Ingest(e);
      if (active_ && static_cast<int64_t>(episodes_total_) >= options_.max_episodes) break;
      if (options_.lockstep && transitions_total_ != broadcast_transitions_) {
        if (absl::Status s = Broadcast(false); !s.ok()) return s;
      }
      if (absl::Status s = tick(); !s.ok()) return s;
    }
    if (resync_ && !active_) Resync(stop);  // after the inbox: what it keeps comes after
    if (absl::Status s = tick(); !s.ok()) return s;
    if (took_over_ && options_.return_at_takeover) return absl::OkStatus();
  }
  if (superseded_) {
    return absl::AbortedError(absl::StrCat(
        "superseded: another learner of run ", options_.run_id,
        " took over with a higher epoch while this one was taken for dead; it publishes nothing "
        "more (start it again with --standby to back the active one up)"));
  }
  if (!active_) {
    // A standby ends without a word on the run's topics: the run is the active learner's.
    LOG(INFO) << "standby of run " << options_.run_id << " ends (version " << version_
              << "): it followed " << keyframes_followed_ << " keyframes and " << deltas_followed_
              << " deltas";
    ApplyPending();
    if (absl::Status s = WriteCheckpoint(); !s.ok()) LOG(ERROR) << "checkpoint not written: " << s;
    return absl::OkStatus();
  }
  if (absl::Status s = Broadcast(true); !s.ok()) return s;
  // After the last broadcast, so that the checkpoint holds the final version.
  if (absl::Status s = WriteCheckpoint(); !s.ok()) {
    LOG(ERROR) << "checkpoint not written (the previous one stays): " << s;
  }
  return PublishStats(absl::Now(), true);
}

}  // namespace mndq
