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
      if (CheckLearnerEnvelope(e, run_id_).has_value()) continue;
      if (std::find(seen_.begin(), seen_.end(), e.origin) != seen_.end()) continue;
      // A learner publishes a configuration a learner could run; garbage on the config topic
      // is nobody's, and must not keep a learner from starting.
      proto::RunConfig config;
      DropReason reason = DropReason::kDecode;
      if (!DecodeConfig(e.payload, &config, &reason)) continue;
      if (seen_.size() >= kMaxOthers)
        std::erase_if(seen_, [&](uint64_t o) { return !reader_->OriginAlive(o); });
      if (seen_.size() < kMaxOthers) seen_.push_back(e.origin);
    }
  }
  std::erase_if(seen_, [&](uint64_t o) { return !reader_->OriginAlive(o); });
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
