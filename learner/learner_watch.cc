#include "learner/learner_watch.h"

#include <algorithm>

#include "common/wire/wire.h"

namespace mndq {

absl::StatusOr<std::unique_ptr<LearnerWatch>> LearnerWatch::Create(Transport* transport,
                                                                   std::string run_id) {
  absl::StatusOr<std::unique_ptr<Reader>> reader = transport->CreateReader(Topic::kConfig);
  if (!reader.ok()) return reader.status();
  return std::unique_ptr<LearnerWatch>(
      new LearnerWatch(transport, std::move(run_id), std::move(*reader)));
}

std::vector<uint64_t> LearnerWatch::Others() {
  std::vector<Envelope> got;
  if (reader_->Take(&got, 1 << 10).ok()) {
    for (const Envelope& e : got) {
      if (e.origin == 0 || e.origin == transport_->origin()) continue;
      // A standby's announcement (learner/standby.cc) counts among the standbys only.
      const bool standby = e.sender == kStandbySender && e.run_id == run_id_;
      if (!standby && CheckLearnerEnvelope(e, run_id_).has_value()) continue;
      std::vector<uint64_t>& seen = standby ? standbys_ : seen_;
      if (std::find(seen.begin(), seen.end(), e.origin) != seen.end()) continue;
      // A learner publishes a configuration a learner could run; garbage on the config topic
      // is nobody's, and must not keep a learner from starting.
      proto::RunConfig config;
      DropReason reason = DropReason::kDecode;
      if (!DecodeConfig(e.payload, &config, &reason)) continue;
      if (seen.size() >= kMaxOthers)
        std::erase_if(seen, [&](uint64_t o) { return !reader_->OriginAlive(o); });
      if (seen.size() < kMaxOthers) seen.push_back(e.origin);
    }
  }
  std::erase_if(seen_, [&](uint64_t o) { return !reader_->OriginAlive(o); });
  // One that took over publishes as the learner: it is no standby any more.
  std::erase_if(standbys_, [&](uint64_t o) {
    return !reader_->OriginAlive(o) || std::find(seen_.begin(), seen_.end(), o) != seen_.end();
  });
  return seen_;
}

uint64_t LearnerWatch::WaitForOther(absl::Duration wait, absl::Duration grace,
                                    const std::atomic<bool>& stop) {
  const absl::Time start = absl::Now();
  while (Others().empty()) {
    if (stop.load() || absl::Now() - start >= wait) return 0;
    reader_->Wait(absl::Milliseconds(50));
  }
  const absl::Time found = absl::Now();
  while (true) {
    const std::vector<uint64_t> others = Others();
    if (others.empty() || stop.load()) return 0;
    if (absl::Now() - found >= grace) return others.front();
    absl::SleepFor(absl::Milliseconds(100));
  }
}

}  // namespace mndq
