// The learner's roles (issue 12): one active learner publishes the run's configuration, tables
// and stats; a standby (mndq_learner --standby) announces itself under kStandbySender, starts
// from the active learner's newest snapshot (its tables, version, epoch and acknowledgements:
// a state transfer over DDS, since the snapshots carry them anyway and a standby on another
// host has no access to the active one's checkpoint), applies every batch DDS delivers to it as
// the active one does, and takes over when no active learner of the run is alive (DDS
// liveliness: its lease) and the actors call for a learner (their learner is gone for them too),
// with an epoch above every one it saw, so that the actors follow it. A standby that missed
// batches (cut off, paused) takes the active learner's state again.
// An active learner that the actors have left for another active one (their batches say whom
// they follow) is superseded and stops publishing; one that only claims a higher epoch is not.
#include <algorithm>

#include "absl/strings/str_cat.h"
#include "common/wire/table_delta.h"
#include "glog/logging.h"
#include "learner/learner.h"

namespace mndq {

absl::Status Learner::PublishConfig() {
  return config_writer_->Write({.run_id = options_.run_id,
                                .sender = kLearnerSender,
                                .seq = 1,
                                .payload = config_.SerializeAsString()},
                               absl::Seconds(1));
}

absl::Status Learner::AnnounceStandby() {
  if (last_announcement_ == absl::InfinitePast()) {
    LOG(INFO)
        << "standby of run " << options_.run_id << " (DDS participant " << origin_
        << "): applies what the actors send, publishes nothing until the active learner is gone";
  }
  // Again every second: the announcements of all standbys share one key, and a reader keeps
  // the newest sample of a key only, so one that joins later may see only one of them at first.
  last_announcement_ = absl::Now();
  return config_writer_->Write({.run_id = options_.run_id,
                                .sender = kStandbySender,
                                .seq = 1,
                                .payload = config_.SerializeAsString()},
                               absl::Seconds(1));
}

void Learner::WatchOtherLearners(absl::Time now) {
  std::vector<Envelope> got;
  if (!tables_reader_->Take(&got, 16).ok()) return;
  for (const Envelope& e : got) {
    if (e.origin == 0 || e.origin == origin_ || CheckLearnerEnvelope(e, options_.run_id)) continue;
    AgentTables tables(setup_->layout());
    SnapshotInfo info;
    DropReason reason = DropReason::kDecode;
    if (!DecodeSnapshot(e.payload, &tables, &info, &reason)) continue;
    if (other_epochs_.size() >= kMaxOtherLearners && !other_epochs_.contains(e.origin)) {
      std::erase_if(other_epochs_,
                    [&](const auto& o) { return !tables_reader_->OriginAlive(o.first); });
      if (other_epochs_.size() >= kMaxOtherLearners) continue;
    }
    uint64_t& epoch = other_epochs_[e.origin];
    epoch = std::max(epoch, info.epoch);
    if (active_) continue;
    if (info.done) run_over_ = true;
    if (took_state_) {
      // The active learner's newer tables replace this one's. Another learner's only once the
      // actors follow it (one that took over: not a rogue's that claims a higher epoch).
      if (e.origin != followed_ &&
          (info.epoch <= epoch_ || FollowedInstead(now) != e.origin || resync_)) {
        continue;
      }
      followed_ = e.origin;
      if (std::pair(info.epoch, info.version) > std::pair(epoch_, version_)) {
        Follow(std::move(tables), info, now);
      }
      continue;
    }
    // The state transfer: a snapshot whose acknowledgements reach the start of the unbroken
    // stretch of every actor's batches this learner has received for a while (what it does
    // not cover reached this learner, so none is missed; the first batches a reader that just
    // matched gets can be older ones followed by a jump), or, after a while, any (the gap is
    // then counted lost).
    if (took_state_ || absl::FromUnixNanos(info.published_unix_ns) < reader_created_) continue;
    if (!transfer_any_ && !std::all_of(info.acks.begin(), info.acks.end(), [&](const ActorAck& a) {
          const auto it = stretch_.find(a.actor_id);
          return it != stretch_.end() && it->second.first <= a.seq + 1 &&
                 now - it->second.since >= absl::Milliseconds(300);
        })) {
      continue;
    }
    Follow(std::move(tables), info, now);
    followed_ = e.origin;
    // The run's counts go on (what it receives from here on adds to them).
    transitions_total_ = info.transitions_applied;
    episodes_total_ = info.episodes_total;
    for (const ActorAck& ack : info.acks) {
      RestoreProcess(ack, now - options_.actor_timeout, /*from_snapshot=*/true);
    }
    took_state_ = true;
    LOG(INFO) << "standby of run " << options_.run_id << ": took the tables of learner " << e.origin
              << " (epoch " << info.epoch << ", version " << info.version << ", "
              << info.acks.size() << " actor processes)";
  }
  FollowDeltas(now);
}

void Learner::Defer(uint32_t actor, uint64_t incarnation, uint64_t seq,
                    const std::vector<Transition>& transitions, absl::Time now) {
  if (transitions.empty()) return;
  for (const Transition& t : transitions) dyna_.Remember(t);
  pending_.push_back({.actor = actor,
                      .incarnation = incarnation,
                      .seq = seq,
                      .received = now,
                      .transitions = transitions});
  pending_transitions_ += transitions.size();
  while (pending_transitions_ > kMaxPendingTransitions) {
    tables_own_ = true;  // no delta applies to them now
    for (const Transition& t : pending_.front().transitions) dyna_.LearnInserted(t);
    pending_transitions_ -= pending_.front().transitions.size();
    pending_.pop_front();
  }
}

void Learner::Follow(AgentTables&& tables, const SnapshotInfo& info, absl::Time now) {
  dyna_.mutable_tables() = std::move(tables);
  tables_own_ = false;
  ++keyframes_followed_;
  Acknowledged(info, now);
}

void Learner::FollowDeltas(absl::Time now) {
  std::vector<Envelope> got;
  if (deltas_reader_ == nullptr ||
      !deltas_reader_->Take(&got, kMaxOtherLearners * kTableDeltasDepth).ok()) {
    return;
  }
  // Before the state is taken (from a keyframe) there is nothing to apply them to.
  if (active_ || !took_state_) return;
  for (const Envelope& e : got) {
    if (e.origin != followed_ || CheckLearnerEnvelope(e, options_.run_id)) continue;
    proto::TableDelta delta;
    SnapshotInfo info;
    uint64_t base = 0;
    DropReason reason = DropReason::kDecode;
    if (!DecodeDelta(e.payload, dyna_.tables(), &delta, &info, &base, &reason) ||
        info.epoch != epoch_ || info.version <= version_) {
      continue;
    }
    if (info.done) run_over_ = true;
    deltas_.Keep(std::move(delta), info, base);
  }
  // Tables that learned on their own are not the base of any delta: the next keyframe.
  if (tables_own_) return;
  const uint64_t refused = deltas_.refused();
  deltas_followed_ += deltas_.Advance(epoch_, version_, &dyna_.mutable_tables(),
                                      [&](const SnapshotInfo& info) { Acknowledged(info, now); });
  if (deltas_.refused() > refused) {
    LOG_FIRST_N(WARNING, 10) << "standby of run " << options_.run_id << ": a delta after version "
                             << version_
                             << " refused (its steps give values that are not finite on the "
                                "tables held); the tables stay as they are until a keyframe";
  }
}

void Learner::Acknowledged(const SnapshotInfo& info, absl::Time now) {
  version_ = info.version;
  epoch_ = info.epoch;
  std::map<std::pair<uint32_t, uint64_t>, uint64_t> acked;
  for (const ActorAck& a : info.acks) acked[{a.actor_id, a.incarnation}] = a.seq;
  std::erase_if(pending_, [&](const Pending& p) {
    const auto it = acked.find({p.actor, p.incarnation});
    const bool held = it != acked.end() ? p.seq <= it->second : now - p.received > kPendingExpiry;
    if (held) pending_transitions_ -= p.transitions.size();
    return held;
  });
}

void Learner::ApplyPending() {
  tables_own_ |= !pending_.empty();
  for (const Pending& p : pending_) {
    for (const Transition& t : p.transitions) dyna_.LearnInserted(t);
  }
  pending_.clear();
  pending_transitions_ = 0;
}

absl::Status Learner::WriteStandbyCheckpoint() {
  if (pending_.empty()) return WriteCheckpoint();
  AgentTables followed = dyna_.tables();
  const Rng rng = dyna_.planning_rng();
  const uint64_t planning_updates = dyna_.planning_updates();
  for (const Pending& p : pending_) {
    for (const Transition& t : p.transitions) dyna_.LearnInserted(t);
  }
  absl::Status s = WriteCheckpoint();
  // As it was: the batches wait on, and the planning they were given here is not counted.
  dyna_.mutable_tables() = std::move(followed);
  dyna_.planning_rng() = rng;
  dyna_.set_planning_updates(planning_updates);
  return s;
}

void Learner::HeardCall(const Envelope& e, const DecodedBatch& batch, absl::Time now) {
  // A call carries nothing to apply; one that does is not a call.
  if (!batch.transitions.empty() || !batch.episodes.empty()) {
    return Drop(DropReason::kSequence, e);
  }
  if (calls_.size() >= kMaxActors && !calls_.contains(e.sender)) {
    std::erase_if(calls_, [&](const auto& c) { return now - c.second > absl::Seconds(1); });
    if (calls_.size() >= kMaxActors) return;
  }
  calls_[e.sender] = now;
}

bool Learner::Called(absl::Time now) const {
  return std::any_of(calls_.begin(), calls_.end(),
                     [&](const auto& c) { return now - c.second <= absl::Seconds(1); });
}

uint64_t Learner::FollowedInstead(absl::Time now) const {
  uint64_t followed = 0;
  for (const auto& [id, a] : actors_) {
    for (const auto& [number, inc] : a.incarnations) {
      if (now - inc.last_seen > absl::Seconds(1)) continue;
      if (inc.following == 0 || inc.following == origin_) return 0;
      followed = inc.following;
    }
  }
  return followed;
}

bool Learner::TakeActiveState(absl::Duration wait, const std::atomic<bool>& stop, bool resync) {
  // Batches that come meanwhile are kept, then applied after the tables are taken (those the
  // tables hold already are skipped: Incarnation::from_snapshot).
  constexpr size_t kMaxKept = 1 << 16;
  constexpr absl::Duration kExact = absl::Seconds(3);  // then any snapshot will do
  std::vector<Envelope> kept;
  const absl::Time start = absl::Now();
  for (const absl::Time end = start + wait; !took_state_ && !stop.load() && absl::Now() < end;) {
    tables_reader_->Wait(absl::Milliseconds(5));
    const size_t before = kept.size();
    if (!transitions_reader_->Take(&kept, 64).ok()) break;
    for (size_t i = before; i < kept.size(); ++i) {
      const Envelope& e = kept[i];
      auto [it, fresh] = stretch_.try_emplace(e.sender);
      Stretch& st = it->second;
      if (fresh || (e.seq != st.last + 1 && e.seq > st.last)) {
        st.first = e.seq;
        st.since = absl::Now();
      }
      st.last = std::max(st.last, e.seq);
    }
    transfer_any_ = absl::Now() - start >= kExact || kept.size() >= kMaxKept;
    WatchOtherLearners(absl::Now());
    // None to take it from (after a partition it is seen again a moment after the actors):
    // CheckRole's turn.
    if (resync && transfer_any_ && watch_->Others().empty()) break;
  }
  stretch_.clear();
  applying_kept_ = true;
  for (const Envelope& e : kept) Ingest(e);
  applying_kept_ = false;
  return took_state_;
}

void Learner::Resync(const std::atomic<bool>& stop) {
  resync_ = false;
  uint64_t missed = 0;
  for (const auto& [id, n] : gap_lost_) missed += n;
  LOG(WARNING) << "standby of run " << options_.run_id << ": missed " << missed
               << " batch(es) (cut off or paused); taking the active learner's state again";
  took_state_ = transfer_any_ = false;
  reader_created_ = absl::Now();  // a snapshot published from now on
  if (TakeActiveState(absl::Seconds(10), stop, /*resync=*/true)) {
    // What it missed is in the tables it took.
    for (const auto& [id, n] : gap_lost_) {
      if (auto it = actors_.find(id); it != actors_.end()) {
        it->second.lost -= std::min(n, it->second.lost);
      }
    }
  } else {
    LOG(WARNING) << "standby of run " << options_.run_id
                 << ": no snapshot of an active learner; the missed batches stay counted lost";
    took_state_ = true;  // goes on from what it has
  }
  gap_lost_.clear();
}

absl::Status Learner::CheckRole(absl::Time now) {
  WatchOtherLearners(now);
  const std::vector<uint64_t> others = watch_->Others();  // active learners alive
  if (!active_) {
    seen_active_ |= !others.empty();
    // Not before it has seen the active learner alive (its configuration comes a moment after
    // the reader is made), or 10 s have passed; and only while an actor calls for a learner:
    // the actors are the witnesses that the active one is gone, not just out of this one's
    // reach (a standby cut off from the run hears no actor, and stays a standby).
    if (!others.empty() || run_over_ || (!seen_active_ && now - start_ < absl::Seconds(10)) ||
        !Called(now)) {
      may_take_over_since_ = absl::InfiniteFuture();
      if (now - last_announcement_ >= absl::Seconds(1)) return AnnounceStandby();
      return absl::OkStatus();
    }
    // Several standbys: the one with the lowest DDS participant id takes over, the others (and
    // one that never took the active learner's state) wait (and then see it active); after
    // kStandbyDefer they go ahead (that one may not hear the actors), and the actors' choice
    // settles it (FollowedInstead).
    const std::vector<uint64_t>& standbys = watch_->Standbys();
    if (may_take_over_since_ == absl::InfiniteFuture()) may_take_over_since_ = now;
    const bool first = took_state_ && std::all_of(standbys.begin(), standbys.end(),
                                                  [&](uint64_t o) { return o > origin_; });
    if (!first && !standbys.empty() && now - may_take_over_since_ < kStandbyDefer) {
      return absl::OkStatus();
    }
    uint64_t highest = epoch_;
    for (const auto& [origin, epoch] : other_epochs_) highest = std::max(highest, epoch);
    epoch_ = highest + 1;
    ApplyPending();  // what the active learner's last snapshot did not hold
    active_ = true;
    deltas_reader_.reset();  // its own deltas from now on
    deltas_.Clear();
    took_over_ = true;
    LOG(WARNING) << "standby of run " << options_.run_id
                 << ": no active learner is alive; taking over as the active learner (epoch "
                 << epoch_ << ", version " << version_ << "; it followed " << keyframes_followed_
                 << " keyframes and " << deltas_followed_ << " deltas)";
    if (absl::Status s = PublishConfig(); !s.ok()) return s;
    return Broadcast(false);
  }
  // Another active learner supersedes this one once the actors have left this one for it
  // (their batches say whom they follow): one that merely claims a higher epoch (a rogue,
  // without DDS Security) changes nothing while the actors stay with this one.
  const uint64_t followed = FollowedInstead(now);
  if (followed == 0 || std::find(others.begin(), others.end(), followed) == others.end()) {
    return absl::OkStatus();
  }
  superseded_ = true;
  const auto it = other_epochs_.find(followed);
  LOG(ERROR) << "learner of run " << options_.run_id << " (epoch " << epoch_
             << "): superseded by learner " << followed << " (epoch "
             << (it == other_epochs_.end() ? 0 : it->second)
             << "), which the actors follow now (it took over while this one was taken for "
                "dead); publishing nothing more";
  return absl::OkStatus();
}

}  // namespace mndq
