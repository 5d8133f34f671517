#include "learner/learner.h"

#include "absl/strings/str_cat.h"
#include "common/wire.h"
#include "glog/logging.h"

namespace mndq {
namespace {

constexpr absl::Duration kWriteTimeout = absl::Seconds(5);

}  // namespace

absl::StatusOr<std::unique_ptr<Learner>> Learner::Create(const proto::RunConfig& config,
                                                         Transport* transport,
                                                         const LearnerOptions& options) {
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::FromConfig(config);
  if (!setup.ok()) return setup.status();
  std::unique_ptr<Learner> l(new Learner(config, std::move(*setup), transport, options));
  auto config_writer = transport->CreateWriter(Topic::kConfig);
  auto tables_writer = transport->CreateWriter(Topic::kTables);
  auto stats_writer = transport->CreateWriter(Topic::kStats);
  auto reader = transport->CreateReader(Topic::kTransitions);
  for (const absl::Status& s : {config_writer.status(), tables_writer.status(),
                                stats_writer.status(), reader.status()}) {
    if (!s.ok()) return s;
  }
  l->config_writer_ = std::move(*config_writer);
  l->tables_writer_ = std::move(*tables_writer);
  l->stats_writer_ = std::move(*stats_writer);
  l->transitions_reader_ = std::move(*reader);
  return l;
}

Learner::Learner(const proto::RunConfig& config, std::unique_ptr<RunSetup> setup,
                 Transport* transport, const LearnerOptions& options)
    : config_(config),
      setup_(std::move(setup)),
      transport_(transport),
      options_(options),
      learner_(setup_->variant(), setup_->params(), setup_->risk_states(), setup_->layout(),
               Rng(config.seed(), Rng::kLearnerOwner, Stream::kPlanning)) {
  start_ = last_stats_time_ = absl::Now();
}

void Learner::Ingest(const Envelope& e) {
  if (e.run_id != options_.run_id) return Drop(kDropRunId);
  DecodedBatch batch;
  const char* reason = nullptr;
  if (!DecodeBatch(e.payload, setup_->map(), setup_->params(), setup_->layout(), &batch,
                   &reason)) {
    LOG_EVERY_N(WARNING, 100) << "dropped a transition batch from sender " << e.sender << ": "
                              << reason << " (" << google::COUNTER << " so far)";
    return Drop(reason);
  }
  if (batch.actor_id != e.sender) return Drop(kDropSender);
  ActorState& a = actors_[e.sender];
  const absl::Time now = absl::Now();
  auto [it, first] = a.incarnations.try_emplace(batch.incarnation);
  Incarnation& inc = it->second;
  if (first && a.incarnations.size() > 1) {
    LOG(INFO) << "actor " << e.sender << ": a new process (incarnation " << batch.incarnation
              << ")";
  }
  // Forget processes of this id not heard from for a minute.
  std::erase_if(a.incarnations, [&](const auto& entry) {
    return &entry.second != &inc && now - entry.second.last_seen > absl::Minutes(1);
  });
  int concurrent = 0;
  for (const auto& [number, other] : a.incarnations) {
    concurrent += &other == &inc || now - other.last_seen <= options_.actor_timeout;
  }
  if (concurrent > 1) {
    LOG_EVERY_T(WARNING, 5) << "actor id " << e.sender << " is used by " << concurrent
                            << " processes at once; give each actor its own --actor_id";
  }
  if (e.seq <= inc.last_seq) {
    ++a.duplicates;
    return Drop(kDropDuplicate);
  }
  if (e.seq > inc.last_seq + 1) {
    a.lost += e.seq - inc.last_seq - 1;
    LOG(WARNING) << "actor " << e.sender << ": " << e.seq - inc.last_seq - 1
                 << " batch(es) missing before seq " << e.seq;
  }
  inc.last_seq = e.seq;
  inc.last_seen = a.last_seen = now;
  ++a.batches;
  a.transitions += batch.transitions.size();
  a.policy_lag = version_ > batch.table_version ? version_ - batch.table_version : 0;
  for (const Transition& t : batch.transitions) learner_.Learn(t);
  transitions_total_ += batch.transitions.size();
  for (const EpisodeSummary& s : batch.episodes) {
    // A batch can finish several episodes; the run's log stops at max_episodes exactly.
    if (static_cast<int64_t>(episodes_.size()) >= options_.max_episodes) break;
    ++a.episodes;
    episodes_.push_back({e.sender, s});
    if (options_.on_episode) options_.on_episode(episodes_.back());
    window_.push_back(s);
    if (static_cast<int>(window_.size()) > options_.stats_window) window_.pop_front();
  }
}

absl::Status Learner::Broadcast(bool done) {
  ++version_;
  broadcast_transitions_ = transitions_total_;
  SnapshotInfo info{version_, transitions_total_, done, absl::ToUnixNanos(absl::Now()), {}};
  for (const auto& [id, a] : actors_) {
    for (const auto& [number, inc] : a.incarnations) info.acks.push_back({id, number, inc.last_seq});
  }
  const std::string payload = EncodeSnapshot(learner_.tables(), info);
  snapshot_bytes_ = payload.size();
  return tables_writer_->Write({options_.run_id, kLearnerSender, ++seq_tables_, payload},
                               kWriteTimeout);
}

proto::Stats Learner::MakeStats(absl::Time now) {
  proto::Stats s;
  s.set_schema(kWireSchema);
  s.set_run_id(options_.run_id);
  s.set_elapsed_s(absl::ToDoubleSeconds(now - start_));
  s.set_table_version(version_);
  s.set_transitions_total(transitions_total_);
  const double dt = std::max(1e-9, absl::ToDoubleSeconds(now - last_stats_time_));
  s.set_transitions_per_s((transitions_total_ - last_stats_transitions_) / dt);
  s.set_planning_updates_per_s((learner_.planning_updates() - last_stats_planning_) / dt);
  s.set_episodes_total(episodes_.size());
  s.set_window_episodes(window_.size());
  const EpisodeMeans window = Average(window_);
  s.set_mean_reward(window.reward);
  s.set_mean_steps(window.steps);
  s.set_mean_collisions(window.collisions);
  s.set_success_rate(window.success_rate);
  uint32_t alive = 0;
  uint64_t lost = 0;
  for (const auto& [id, a] : actors_) {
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
  return s;
}

absl::Status Learner::PublishStats(absl::Time now, bool done) {
  proto::Stats s = MakeStats(now);
  s.set_done(done);
  last_stats_time_ = now;
  last_stats_transitions_ = transitions_total_;
  last_stats_planning_ = learner_.planning_updates();
  stats_log_.push_back(s);
  if (options_.on_stats) options_.on_stats(s);
  return stats_writer_->Write({options_.run_id, kLearnerSender, ++seq_stats_, s.SerializeAsString()},
                              kWriteTimeout);
}

absl::Status Learner::Run(const std::atomic<bool>& stop) {
  start_ = last_stats_time_ = absl::Now();
  if (absl::Status s = config_writer_->Write(
          {options_.run_id, kLearnerSender, 1, config_.SerializeAsString()}, kWriteTimeout);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = Broadcast(false); !s.ok()) return s;
  absl::Time next_broadcast = start_ + options_.broadcast_interval;
  absl::Time next_stats = start_ + options_.stats_interval;
  const absl::Time end = options_.max_time == absl::InfiniteDuration()
                             ? absl::InfiniteFuture()
                             : start_ + options_.max_time;
  std::vector<Envelope> inbox;
  while (!stop.load() && static_cast<int64_t>(episodes_.size()) < options_.max_episodes) {
    const absl::Time now = absl::Now();
    if (now >= end) break;
    const absl::Time next = std::min({next_broadcast, next_stats, end});
    transitions_reader_->Wait(std::clamp(next - now, absl::ZeroDuration(), absl::Milliseconds(20)));
    inbox.clear();
    // Everything the reader holds: a keyed DDS take returns one sender after another, so a
    // partial take could leave the same sender behind every time.
    absl::StatusOr<int> n = transitions_reader_->Take(&inbox, 4096);
    if (!n.ok()) return n.status();
    for (const Envelope& e : inbox) {
      Ingest(e);
      if (static_cast<int64_t>(episodes_.size()) >= options_.max_episodes) break;
      if (options_.lockstep && transitions_total_ != broadcast_transitions_) {
        if (absl::Status s = Broadcast(false); !s.ok()) return s;
      }
    }
    const absl::Time after = absl::Now();
    if (after >= next_broadcast) {
      if (transitions_total_ != broadcast_transitions_) {
        if (absl::Status s = Broadcast(false); !s.ok()) return s;
      }
      next_broadcast = after + options_.broadcast_interval;
    }
    if (after >= next_stats) {
      if (absl::Status s = PublishStats(after, false); !s.ok()) return s;
      next_stats = after + options_.stats_interval;
    }
  }
  if (absl::Status s = Broadcast(true); !s.ok()) return s;
  return PublishStats(absl::Now(), true);
}

}  // namespace mndq
