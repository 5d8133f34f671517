#include "actor/actor.h"

#include <unistd.h>

#include <algorithm>
#include <optional>
#include <random>
#include <string>

#include "absl/strings/str_cat.h"
#include "common/wire/delta_chain.h"
#include "common/wire/table_delta.h"
#include "common/wire/wire.h"
#include "glog/logging.h"

namespace mndq {
namespace {

constexpr absl::Duration kPoll = absl::Milliseconds(20);

}  // namespace

double ActorCounters::SwapLatencyQuantile(double q) const {
  if (swap_latency_ms.empty()) return 0;
  std::vector<double> sorted = swap_latency_ms;
  const size_t i = std::min(sorted.size() - 1, static_cast<size_t>(q * sorted.size()));
  std::nth_element(sorted.begin(), sorted.begin() + i, sorted.end());
  return sorted[i];
}

Actor::Actor(Transport* transport, const ActorOptions& options)
    : transport_(transport), options_(options) {
  // Not a learning stream: only tells this process apart from an earlier one with the same id.
  std::random_device device;
  incarnation_ = (uint64_t{device()} << 32) ^ device() ^ static_cast<uint64_t>(getpid());
}

absl::StatusOr<std::unique_ptr<Actor>> Actor::Connect(Transport* transport,
                                                      const ActorOptions& options,
                                                      const std::atomic<bool>& stop) {
  std::unique_ptr<Actor> a(new Actor(transport, options));
  auto config_reader = transport->CreateReader(Topic::kConfig);
  if (!config_reader.ok()) return config_reader.status();
  a->config_reader_ = std::move(*config_reader);
  const absl::Time deadline = absl::Now() + options.wait;
  // The configuration: transient-local, so it is there if a learner is.
  while (a->setup_ == nullptr) {
    if (stop.load()) return absl::CancelledError("stopped while waiting for the learner");
    if (absl::Now() >= deadline) {
      return absl::DeadlineExceededError(absl::StrCat("no learner answered within ",
                                                      absl::FormatDuration(options.wait), " on ",
                                                      transport->Describe()));
    }
    a->config_reader_->Wait(kPoll);
    a->PollConfig();
    // Only a standby answers: its active learner is gone, and it waits for an actor's call.
    if (a->setup_ == nullptr && !a->standbys_.empty()) {
      if (absl::Status s = a->CreateTransitionsWriter(); !s.ok()) return s;
      a->CallForLearner();
    }
  }
  a->tables_ = std::make_unique<AgentTables>(a->setup_->layout());
  auto tables_reader = transport->CreateReader(Topic::kTables);
  if (!tables_reader.ok()) return tables_reader.status();
  auto deltas_reader = transport->CreateReader(Topic::kTableDeltas);
  if (!deltas_reader.ok()) return deltas_reader.status();
  a->deltas_reader_ = std::move(*deltas_reader);
  if (absl::Status s = a->CreateTransitionsWriter(); !s.ok()) return s;
  a->tables_reader_ = std::move(*tables_reader);
  while (!a->have_table_) {
    if (stop.load()) return absl::CancelledError("stopped while waiting for the first table");
    if (absl::Now() >= deadline) {
      return absl::DeadlineExceededError(
          absl::StrCat("the learner sent its configuration but no table within ",
                       absl::FormatDuration(options.wait), " on ", transport->Describe()));
    }
    a->WaitForTables(kPoll);
    a->PollTables();
  }
  return a;
}

absl::Status Actor::CreateTransitionsWriter() {
  if (transitions_writer_ != nullptr) return absl::OkStatus();
  auto writer = transport_->CreateTransitionsWriter(options_.actor_id);
  if (!writer.ok()) return writer.status();
  transitions_writer_ = std::move(*writer);
  return absl::OkStatus();
}

void Actor::CallForLearner() {
  if (absl::Now() - last_call_ < kCallInterval) return;
  last_call_ = absl::Now();
  // Never sequenced: a call that no learner hears is not a lost batch.
  const Envelope e{.run_id = options_.run_id,
                   .sender = options_.actor_id,
                   .seq = 0,
                   .payload = EncodeBatch(options_.actor_id, incarnation_, version_, {}, {}, 0,
                                          counters_.dropped, foreign_readers_, 0)};
  if (transitions_writer_->Write(e, absl::Milliseconds(20)).ok()) ++counters_.learner_calls;
}

void Actor::Drop(const char* topic, DropReason why) {
  const absl::string_view reason = DropReasonName(why);
  const uint64_t n = ++counters_.dropped[std::string(reason)];
  LOG_EVERY_T(WARNING, 1) << "actor " << options_.actor_id << ": dropped a " << topic
                          << " message: " << reason << " (" << n << " for this reason so far)";
}

void Actor::PollConfig() {
  std::vector<Envelope> got;
  // Everything it holds: one sample per sender (keep-last 1, keyed by sender).
  if (!config_reader_->Take(&got, 1 << 16).ok()) return;
  for (const Envelope& e : got) {
    // A standby learner's announcement (learner/standby.cc): a reader of our transitions that
    // is the run's, not a stranger's; followed only once it publishes as the learner.
    const bool standby = e.sender == kStandbySender && e.run_id == options_.run_id;
    if (const std::optional<DropReason> why = CheckLearnerEnvelope(e, options_.run_id);
        why && !standby) {
      Drop("configuration", *why);
      continue;
    }
    proto::RunConfig config;
    DropReason reason = DropReason::kDecode;
    if (!DecodeConfig(e.payload, &config, &reason)) {
      Drop("configuration", reason);
      continue;
    }
    if (standby) {
      if (setup_ != nullptr && !SameRun(config, config_)) {
        Drop("configuration", DropReason::kConflict);
      } else if (standbys_.size() < kMaxCandidates &&
                 std::find(standbys_.begin(), standbys_.end(), e.origin) == standbys_.end()) {
        standbys_.push_back(e.origin);
      }
      continue;
    }
    if (setup_ != nullptr) {
      // A resumed learner publishes the run's configuration again; any other is not ours.
      if (!SameRun(config, config_)) {
        Drop("configuration", DropReason::kConflict);
        continue;
      }
      if (e.origin != learner_ && candidates_.size() < kMaxCandidates &&
          std::find(candidates_.begin(), candidates_.end(), e.origin) == candidates_.end()) {
        LOG(WARNING) << "actor " << options_.actor_id << ": another learner (DDS participant "
                     << e.origin << ") publishes run " << options_.run_id
                     << "; following participant " << learner_ << " while it is alive";
        candidates_.push_back(e.origin);
      }
      continue;
    }
    absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::FromConfig(config);
    CHECK(setup.ok()) << "DecodeConfig accepted it: " << setup.status();
    config_ = std::move(config);
    setup_ = std::move(*setup);
    learner_ = e.origin;
  }
}

bool Actor::FollowedLearnerAlive() {
  if (config_reader_->OriginAlive(learner_)) return true;
  PollConfig();  // a resumed learner's configuration may be waiting
  while (!candidates_.empty()) {
    const uint64_t next = candidates_.front();
    candidates_.erase(candidates_.begin());
    if (!config_reader_->OriginAlive(next)) continue;
    LOG(INFO) << "actor " << options_.actor_id << ": the learner followed (DDS participant "
              << learner_ << ") is gone; following participant " << next
              << ", which publishes the run's configuration";
    learner_ = next;
    return true;
  }
  return false;
}

bool Actor::PollTables() {
  std::vector<Envelope> got, deltas;
  if (!tables_reader_->Take(&got, 16).ok() ||
      !deltas_reader_->Take(&deltas, kTableDeltasDepth).ok()) {
    return false;
  }
  // Keyframes first: the deltas taken with one may be from its version on.
  bool swapped = false;
  for (const Envelope& e : got) {
    if (!FromLearner(e)) continue;
    DropReason reason = DropReason::kDecode;
    // A keyframe of tables the deltas have already brought (they outrun it), or of the ones
    // held: nothing to do, and its megabytes need no parsing. One older than the newest
    // keyframe seen is stale.
    uint64_t peek_epoch = 0, peek_version = 0;
    if (have_table_ && PeekSnapshotVersion(e.payload, &peek_epoch, &peek_version) &&
        peek_epoch == epoch_ && peek_version <= version_ &&
        std::pair(peek_epoch, peek_version) >= keyframe_seen_) {
      keyframe_seen_ = {peek_epoch, peek_version};
      continue;
    }
    // Decode into a scratch copy first: a snapshot older than ours is refused after parsing.
    AgentTables incoming(setup_->layout());
    SnapshotInfo info;
    if (!DecodeSnapshot(e.payload, &incoming, &info, &reason)) {
      Drop("table", reason);
      continue;
    }
    // Before the first table, anything from version 1 of any epoch follows.
    if (!SnapshotFollows({.version = version_, .epoch = epoch_}, info, &reason)) {
      Drop("table", reason);
      continue;
    }
    if (have_table_ && info.epoch > epoch_) {
      LOG(INFO) << "actor " << options_.actor_id << ": tables of a resumed learner (epoch "
                << info.epoch << ", version " << info.version << ")";
      acked_seq_ = seq_;  // the new learner acknowledges from its checkpoint on
    }
    epoch_ = info.epoch;
    tables_->SwapValues(incoming);
    Took(info);
    keyframe_seen_ = {info.epoch, info.version};
    ++counters_.keyframes;
    swapped = true;
  }
  for (const Envelope& e : deltas) {
    if (FromLearner(e)) TakeDelta(e.payload);
  }
  // The deltas that follow the tables held, in turn; those of older tables are of no use.
  if (!have_table_) return swapped;
  const uint64_t refused = deltas_.refused();
  const size_t applied = deltas_.Advance(epoch_, version_, tables_.get(),
                                         [&](const SnapshotInfo& info) { Took(info); });
  for (uint64_t i = refused; i < deltas_.refused(); ++i) Drop("table", DropReason::kNonFinite);
  counters_.deltas += applied;
  counters_.deltas_unused = deltas_.unused();
  return swapped || applied > 0;
}

void Actor::WaitForTables(absl::Duration timeout) {
  // Deltas are the usual news; a keyframe alone (a run that sends no deltas) is seen within a
  // millisecond.
  const absl::Time end = absl::Now() + timeout;
  for (absl::Time now = absl::Now(); now < end; now = absl::Now()) {
    if (deltas_reader_->Wait(std::min(absl::Milliseconds(1), end - now))) return;
    if (tables_reader_->Wait(absl::ZeroDuration())) return;
  }
}

bool Actor::FromLearner(const Envelope& e) {
  if (const std::optional<DropReason> why = CheckLearnerEnvelope(e, options_.run_id)) {
    Drop("table", *why);
    return false;
  }
  // Only the learner followed says "done", a new epoch or a newer version; another one's
  // tables count only once the followed one is gone and that one is followed instead.
  if (e.origin != learner_ && !(FollowedLearnerAlive() && e.origin == learner_)) {
    Drop("table", DropReason::kForeign);
    return false;
  }
  return true;
}

void Actor::TakeDelta(const std::string& payload) {
  proto::TableDelta delta;
  SnapshotInfo info;
  uint64_t base = 0;
  DropReason reason = DropReason::kDecode;
  if (!DecodeDelta(payload, *tables_, &delta, &info, &base, &reason)) {
    Drop("table", reason);
    return;
  }
  // Of the tables held or older ones (their keyframe came first): nothing to do.
  if (have_table_ && std::pair(info.epoch, info.version) <= std::pair(epoch_, version_)) {
    return;
  }
  if (have_table_ && !SnapshotFollows({.version = version_, .epoch = epoch_}, info, &reason)) {
    Drop("table", reason);
    return;
  }
  // Its acknowledgements stand whether or not the tables it needs are here yet, so the
  // batches in flight go on meanwhile.
  TakeAcks(info);
  if (info.epoch == epoch_) done_ |= info.done;
  // Kept until the tables of its base are held (a keyframe still on its way, or the delta
  // before it), or a keyframe passes it.
  deltas_.Keep(std::move(delta), info, base);
  counters_.deltas_unused = deltas_.unused();
}

void Actor::TakeAcks(const SnapshotInfo& info) {
  for (const ActorAck& ack : info.acks) {
    if (ack.actor_id == options_.actor_id && ack.incarnation == incarnation_) {
      acked_seq_ = std::max(acked_seq_, ack.seq);
    }
  }
}

void Actor::Took(const SnapshotInfo& info) {
  const double latency_ms = (absl::ToUnixNanos(absl::Now()) - info.published_unix_ns) / 1e6;
  // A clock that is off (or a made-up time) says nothing about latency.
  if (info.published_unix_ns > 0 && latency_ms >= 0 && latency_ms < 3.6e6 &&
      counters_.swap_latency_ms.size() < 100000) {
    counters_.swap_latency_ms.push_back(latency_ms);
  }
  TakeAcks(info);
  version_ = info.version;
  applied_ = info.transitions_applied;
  done_ = info.done;
  have_table_ = true;
  ++counters_.table_swaps;
}

absl::Status Actor::WaitForLearner(const std::atomic<bool>& stop) {
  if (LearnerReachable()) return absl::OkStatus();
  const absl::Time since = absl::Now();
  // Right after joining, discovery of the learner's reader can take a moment: say nothing then.
  bool said = false;
  while (!LearnerReachable()) {
    if (stop.load()) return absl::OkStatus();
    const absl::Duration gone = absl::Now() - since;
    if (!said && gone > absl::Seconds(1)) {
      LOG(WARNING) << "actor " << options_.actor_id << ": the learner of run " << options_.run_id
                   << " is gone; waiting up to " << absl::FormatDuration(options_.orphan_timeout)
                   << " for it";
      said = true;
      ++counters_.learner_gone;
    }
    CallForLearner();
    if (gone > options_.orphan_timeout) {
      return absl::UnavailableError(absl::StrCat(
          "the learner of run ", options_.run_id, " is gone: no learner of the run for ",
          absl::FormatDuration(options_.orphan_timeout), " on ", transport_->Describe()));
    }
    absl::SleepFor(absl::Milliseconds(100));
  }
  if (said) {
    LOG(INFO) << "actor " << options_.actor_id << ": a learner is back after "
              << absl::FormatDuration(absl::Now() - since);
    acked_seq_ = seq_;  // what was in flight went with the old learner
  }
  return absl::OkStatus();
}

absl::Status Actor::WaitUntilApplied(const std::atomic<bool>& stop) {
  const uint64_t sent = counters_.transitions_published;
  while (applied_ < sent && !done_ && !stop.load()) {
    WaitForTables(kPoll);
    PollTables();
    // A learner that ended the run is gone by design: its "done" is the answer, not a wait.
    if (done_) break;
    if (absl::Status s = WaitForLearner(stop); !s.ok()) return s;
  }
  return absl::OkStatus();
}

bool Actor::UpdateForeignReaders() {
  if (absl::Now() - foreign_checked_ < absl::Seconds(1)) return false;
  foreign_checked_ = absl::Now();
  PollConfig();  // a standby's announcement may be waiting
  const std::vector<uint64_t> readers = transitions_writer_->MatchedReaderOrigins();
  const uint32_t foreign =
      static_cast<uint32_t>(std::count_if(readers.begin(), readers.end(), [this](uint64_t o) {
        auto in = [o](const std::vector<uint64_t>& v) {
          return std::find(v.begin(), v.end(), o) != v.end();
        };
        return o != learner_ && !in(candidates_) && !in(standbys_);  // the run's learners
      }));
  // Said when it lasts two checks: a standby's reader can match a moment before its
  // announcement arrives.
  foreign_checks_ = foreign > 0 ? foreign_checks_ + 1 : 0;
  if (foreign_checks_ == 2) {
    LOG(WARNING) << "actor " << options_.actor_id << ": " << foreign
                 << " reader(s) of our transitions are not the learner's; without DDS Security "
                 << "a reader that does not read holds our writes";
  }
  const bool changed = foreign != foreign_readers_;
  foreign_readers_ = foreign;
  return changed;
}

absl::Status Actor::Flush(const std::atomic<bool>& stop) {
  if (batch_.empty() && batch_episodes_.empty()) return absl::OkStatus();
  PollConfig();
  if (absl::Status s = WaitForLearner(stop); !s.ok()) return s;
  // Flow control: wait while too many of our batches are not yet acknowledged. The learner
  // acknowledges in every snapshot (every broadcast interval), so this caps each actor's share
  // of a saturated learner instead of letting DDS favour one writer over another.
  if (!options_.lockstep && seq_ >= acked_seq_ + options_.max_in_flight) {
    const absl::Time start = absl::Now();
    ++counters_.flow_waits;
    while (seq_ >= acked_seq_ + options_.max_in_flight && !stop.load() && !done_) {
      WaitForTables(kPoll);
      PollTables();
      PollConfig();  // configurations are checked (and bad ones counted) while it waits too
      if (absl::Status s = WaitForLearner(stop); !s.ok()) return s;
    }
    counters_.flow_wait_time += absl::Now() - start;
    if (stop.load() && done_) return absl::OkStatus();
  }
  UpdateForeignReaders();
  auto payload = [this] {
    // Within what the learner takes (kMaxBlockedSeconds: it refuses more as "range").
    return EncodeBatch(
        options_.actor_id, incarnation_, version_, batch_, batch_episodes_,
        std::min(kMaxBlockedSeconds, absl::ToDoubleSeconds(transitions_writer_->blocked_time() +
                                                           counters_.flow_wait_time)),
        counters_.dropped, foreign_readers_, learner_);
  };
  Envelope e{
      .run_id = options_.run_id, .sender = options_.actor_id, .seq = ++seq_, .payload = payload()};
  while (true) {
    const absl::Status s = transitions_writer_->Write(e, absl::Milliseconds(100));
    if (s.ok()) break;
    if (!absl::IsDeadlineExceeded(s)) return s;
    ++counters_.write_retries;
    // Held back: a stranger's reader may be why; the batch, when it goes, says so.
    if (UpdateForeignReaders()) e.payload = payload();
    // The learner is not taking: keep the batch and try again, unless the run is over.
    PollTables();
    if (stop.load() || done_) {
      counters_.unsent_transitions += batch_.size();  // said in the log, never silent
      return absl::OkStatus();
    }
    if (absl::Status s = WaitForLearner(stop); !s.ok()) return s;
  }
  counters_.transitions_published += batch_.size();
  ++counters_.batches_published;
  batch_.clear();
  batch_episodes_.clear();
  batch_started_ = absl::Now();
  return absl::OkStatus();
}

absl::Status Actor::Run(const std::atomic<bool>& stop) {
  const uint64_t seed = options_.seed != 0 ? options_.seed : config_.seed();
  GridWorld env(setup_->terrain(), setup_->params(),
                Rng(seed, options_.actor_id, Stream::kEnvironment));
  Observer observer(setup_->variant().risk, setup_->risk_states());
  Rng rng(seed, options_.actor_id, Stream::kPolicy);
  batch_started_ = absl::Now();
  absl::Status error;
  while (!stop.load() && !done_ && error.ok()) {
    EpisodeSummary summary =
        RunEpisode(env, observer, setup_->policy(), *tables_, setup_->params().epsilon, rng,
                   [&](const Transition& t, const GridWorld& w) {
                     batch_.push_back(t);
                     if (w.Done())
                       return true;  // the summary goes into this batch, after the episode
                     if (options_.lockstep) {
                       if (absl::Status s = Flush(stop); !s.ok()) {
                         error = s;
                         return false;
                       }
                       if (absl::Status s = WaitUntilApplied(stop); !s.ok()) {
                         error = s;
                         return false;
                       }
                     } else {
                       if (static_cast<int>(batch_.size()) >= options_.batch_size ||
                           absl::Now() - batch_started_ >= options_.batch_interval) {
                         if (absl::Status s = Flush(stop); !s.ok()) {
                           error = s;
                           return false;
                         }
                       }
                       PollTables();
                     }
                     return !stop.load() && !done_;
                   });
    if (!summary.completed) break;
    ++counters_.episodes;
    batch_episodes_.push_back(summary);
    const bool full = static_cast<int>(batch_.size()) >= options_.batch_size ||
                      absl::Now() - batch_started_ >= options_.batch_interval;
    if (options_.lockstep || full) {
      if (absl::Status s = Flush(stop); !s.ok()) return s;
    }
    if (options_.lockstep) {
      if (absl::Status s = WaitUntilApplied(stop); !s.ok()) return s;
    } else {
      PollTables();
    }
  }
  if (!error.ok()) return error;
  // Stopped by a signal while the run goes on: what is left still goes out (one attempt).
  if (!done_) return Flush(stop);
  return absl::OkStatus();
}

}  // namespace mndq
