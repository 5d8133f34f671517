// What a watcher of a run (mndq_monitor, mndq_dashboard) takes from its learner: the stats
// messages of the learner it follows, checked (StatsFilter), and the learner's configuration
// (ConfigWatch).
#ifndef MNDQ_TOOLS_STATS_WATCH_H_
#define MNDQ_TOOLS_STATS_WATCH_H_

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "common/transport/transport.h"
#include "common/wire/drop_reason.h"
#include "common/wire/wire.h"
#include "glog/logging.h"
#include "proto/mndq.pb.h"

namespace mndq {

// A learner that comes back (resumed) starts its sequence again; it cannot do so sooner than
// DDS notices the old one is gone (deploy/cyclonedds.xml's lease is 3 s).
constexpr absl::Duration kRestartAfter = absl::Seconds(3);

// A learner is silent once no stats came for three of its stats intervals, and never sooner
// than DDS's lease (3 s): mndq_monitor and mndq_dashboard say so then. `config`: the
// learner's (null: not come yet).
inline bool Silent(absl::Duration quiet, const proto::RunConfig* config) {
  const double interval_ms = config != nullptr ? config->settings().stats_interval_ms() : 0;
  return quiet > std::max(absl::Seconds(3), absl::Milliseconds(3 * interval_ms));
}

// Takes the stats messages of the run's learner and drops, counting them by reason, those
// that are not its, do not decode, or come out of sequence. The learner is the process
// (Envelope::origin) whose stats it took first; another's are dropped as "foreign" while that
// one is alive, and followed when it is gone (a resumed learner).
class StatsFilter {
 public:
  StatsFilter(Reader* reader, std::string run_id) : reader_(reader), run_id_(std::move(run_id)) {}

  // The stats `e` carries, or none when it is dropped.
  std::optional<proto::Stats> Take(const Envelope& e) {
    proto::Stats s;
    DropReason reason = DropReason::kDecode;
    if (const std::optional<DropReason> why = CheckLearnerEnvelope(e, run_id_)) {
      Drop(*why);
      return std::nullopt;
    }
    if (!DecodeStats(e.payload, run_id_, &s, &reason)) {
      Drop(reason);
      return std::nullopt;
    }
    const absl::Time now = absl::Now();
    // Sequence numbers per process: another's cannot move the learner's.
    if (newest_.size() >= 64 && !newest_.contains(e.origin)) newest_.clear();
    auto [it, first] = newest_.try_emplace(e.origin, e.seq, now);
    if (e.seq == 0 || (!first && e.seq > it->second.first + kMaxSeqGap)) {
      Drop(DropReason::kSequence);
      return std::nullopt;
    }
    if (!first && e.seq <= it->second.first && now - it->second.second < kRestartAfter) {
      Drop(DropReason::kDuplicate);
      return std::nullopt;
    }
    it->second = {e.seq, now};
    if (e.origin != learner_ && (learner_ == 0 || !reader_->OriginAlive(learner_))) {
      if (learner_ != 0) {
        LOG(INFO) << "the learner followed (DDS participant " << learner_
                  << ") is gone; following participant " << e.origin;
      }
      learner_ = e.origin;
    }
    if (e.origin != learner_) {
      foreign_ = e.origin;
      Drop(DropReason::kForeign);
      return std::nullopt;
    }
    return s;
  }

  const DropCounts& dropped() const { return dropped_; }
  // The process followed as the learner (0: none yet).
  uint64_t learner() const { return learner_; }
  // The last process whose stats were dropped as foreign (0: none).
  uint64_t foreign() const { return foreign_; }

 private:
  void Drop(DropReason why) {
    const absl::string_view reason = DropReasonName(why);
    const uint64_t n = ++dropped_[std::string(reason)];
    LOG_EVERY_T(WARNING, 1) << "dropped a stats message: " << reason << " (" << n
                            << " for this reason so far)";
  }

  Reader* reader_;
  std::string run_id_;
  uint64_t learner_ = 0;  // the process followed
  uint64_t foreign_ = 0;
  DropCounts dropped_;
  // The newest sequence number taken from each process, and when: a replayed or older one is
  // dropped, unless nothing came for a while (a learner started again counts from 1).
  std::map<uint64_t, std::pair<uint64_t, absl::Time>> newest_;
};

// The learner's configuration, by the process that published it: the header and the limits
// of the screen.
class ConfigWatch {
 public:
  ConfigWatch(Reader* reader, std::string run_id)  // reader null: none
      : reader_(reader), run_id_(std::move(run_id)) {}
  void Poll() {
    std::vector<Envelope> got;
    if (reader_ == nullptr || !reader_->Take(&got, 16).ok()) return;
    for (const Envelope& e : got) {
      proto::RunConfig config;
      DropReason reason = DropReason::kDecode;
      if (CheckLearnerEnvelope(e, run_id_) || !DecodeConfig(e.payload, &config, &reason)) {
        continue;
      }
      if (configs_.size() >= 16 && !configs_.contains(e.origin)) configs_.clear();
      configs_[e.origin] = std::move(config);
    }
  }
  std::optional<proto::RunConfig> Of(uint64_t origin) const {
    const auto it = configs_.find(origin);
    return it == configs_.end() ? std::nullopt : std::optional(it->second);
  }

 private:
  Reader* reader_;
  std::string run_id_;
  std::map<uint64_t, proto::RunConfig> configs_;
};

}  // namespace mndq

#endif  // MNDQ_TOOLS_STATS_WATCH_H_
