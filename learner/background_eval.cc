#include "learner/background_eval.h"

#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"

namespace mndq {

absl::StatusOr<QualityBar> ParseQualityBar(absl::string_view text) {
  const std::vector<std::string> parts = absl::StrSplit(text, ',');
  QualityBar bar;
  if (parts.size() != 2 || !absl::SimpleAtod(parts[0], &bar.success) ||
      !absl::SimpleAtod(parts[1], &bar.collisions) || !(bar.success >= 0 && bar.success <= 1) ||
      !(bar.collisions >= 0 && bar.collisions < 1e9)) {
    return absl::InvalidArgumentError(
        "must be S,C: success S in [0, 1] and collisions C >= 0 per episode, e.g. 0.9,0.1");
  }
  return bar;
}

BackgroundEval::BackgroundEval(const RunSetup& setup, int episodes, uint64_t seed,
                               std::optional<QualityBar> bar)
    : setup_(setup), episodes_(episodes), seed_(seed), bar_(bar), thread_([this] { Loop(); }) {}

BackgroundEval::~BackgroundEval() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

bool BackgroundEval::Offer(const AgentTables& tables, uint64_t version, double elapsed_s) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (busy_ || stop_) return false;
    busy_ = true;
  }
  // The copy outside the lock: only this thread sets pending_ while busy_ and it is unset.
  auto copy = std::make_unique<AgentTables>(tables);
  {
    std::lock_guard<std::mutex> lock(mu_);
    pending_ = std::move(copy);
    pending_version_ = version;
    pending_elapsed_s_ = elapsed_s;
  }
  cv_.notify_all();
  return true;
}

std::optional<BackgroundEvalResult> BackgroundEval::Latest() const {
  std::lock_guard<std::mutex> lock(mu_);
  return latest_;
}

std::optional<BackgroundEvalResult> BackgroundEval::FirstMeetingBar() const {
  std::lock_guard<std::mutex> lock(mu_);
  return first_meeting_bar_;
}

void BackgroundEval::WaitIdle() const {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [this] { return !busy_; });
}

void BackgroundEval::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [this] { return stop_ || pending_ != nullptr; });
    if (pending_ == nullptr) return;  // stopped with nothing to do
    std::unique_ptr<AgentTables> tables = std::move(pending_);
    BackgroundEvalResult r{.table_version = pending_version_, .elapsed_s = pending_elapsed_s_};
    lock.unlock();
    const auto start = std::chrono::steady_clock::now();
    r.eval = setup_.Evaluate(*tables, seed_, episodes_, nullptr);
    r.eval_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    lock.lock();
    latest_ = r;
    if (bar_.has_value() && !first_meeting_bar_.has_value() &&
        r.eval.success_rate >= bar_->success && r.eval.mean_collisions <= bar_->collisions) {
      first_meeting_bar_ = r;
    }
    busy_ = false;
    cv_.notify_all();
    if (stop_) return;
  }
}

}  // namespace mndq
