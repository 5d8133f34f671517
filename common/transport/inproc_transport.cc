#include "common/transport/inproc_transport.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <optional>
#include <vector>

#include "absl/strings/str_cat.h"

namespace mndq {

const char* TopicName(Topic topic) {
  switch (topic) {
    case Topic::kConfig:
      return "mndq_config";
    case Topic::kTransitions:
      return "mndq_transitions";
    case Topic::kTables:
      return "mndq_tables";
    case Topic::kStats:
      return "mndq_stats";
    case Topic::kTableDeltas:
      return "mndq_table_deltas";
  }
  return "mndq_unknown";
}

// Like the DDS topics, keyed by sender: on transitions each sender has `capacity` places in
// every reader; on the other topics each sender's newest sample is kept.
struct InprocBus::Channel {
  struct Queue {
    uint64_t origin = 0;  // of the reader's transport
    std::deque<Envelope> items;
    std::map<uint32_t, size_t> per_sender;  // items of each sender (transitions)
  };
  bool keep_all = false;
  size_t capacity = 0;          // keep-all: per sender; keep-last: the depth per sender
  bool transient_local = true;  // keep-last: a new reader gets each sender's newest
  std::mutex mu;
  std::condition_variable changed;  // notified whenever items, readers or queues change
  std::map<uint32_t, Envelope> last ABSL_GUARDED_BY(mu);  // transient-local, per sender
  std::map<uint64_t, int> writers ABSL_GUARDED_BY(mu);    // live writers of each origin
  std::vector<Queue*> readers ABSL_GUARDED_BY(mu);
};

InprocBus::InprocBus(size_t transitions_capacity) : capacity_(transitions_capacity) {}
InprocBus::~InprocBus() = default;

uint64_t InprocBus::NewOrigin() {
  std::lock_guard lock(mu_);
  return ++origins_;
}

InprocBus::Channel* InprocBus::GetChannel(const std::string& run_id, Topic topic) {
  std::lock_guard lock(mu_);
  std::unique_ptr<Channel>& c = channels_[{run_id, topic}];
  if (c == nullptr) {
    c = std::make_unique<Channel>();
    c->keep_all = topic == Topic::kTransitions;
    c->capacity = c->keep_all ? capacity_ : topic == Topic::kTableDeltas ? kTableDeltasDepth : 1;
    c->transient_local = topic != Topic::kTableDeltas;
  }
  return c.get();
}

namespace {

using Channel = InprocBus::Channel;

// Waits on the channel until `ready()` holds or `timeout` passes; true when it holds.
template <typename Ready>
bool AwaitWithTimeout(Channel& c, std::unique_lock<std::mutex>& lock, absl::Duration timeout,
                      Ready ready) {
  if (timeout == absl::InfiniteDuration()) {
    c.changed.wait(lock, ready);
    return true;
  }
  // A year at most: steady_clock's time_point must not overflow.
  const auto wait = absl::ToChronoNanoseconds(std::min(timeout, absl::Hours(24 * 365)));
  return c.changed.wait_until(lock, std::chrono::steady_clock::now() + wait, ready);
}

class InprocWriter : public Writer {
 public:
  // `bound_sender`: what the envelopes' bound_sender says (transitions: the writer's actor).
  InprocWriter(Channel* c, uint64_t origin, std::optional<uint32_t> bound_sender)
      : c_(c), origin_(origin), bound_sender_(bound_sender) {
    std::lock_guard lock(c_->mu);
    ++c_->writers[origin_];
  }
  ~InprocWriter() override {
    std::lock_guard lock(c_->mu);
    if (--c_->writers[origin_] > 0) return;
    // As in DDS, a gone process's transient-local samples go with it.
    c_->writers.erase(origin_);
    std::erase_if(c_->last, [this](const auto& kv) { return kv.second.origin == origin_; });
  }

  absl::Status Write(const Envelope& e, absl::Duration timeout) override {
    std::unique_lock lock(c_->mu);
    // Each copy carries the writer's origin, as DDS knows the writer, whatever the sender says.
    auto deliver = [this, &e](std::deque<Envelope>* items) {
      items->push_back(e);
      items->back().origin = origin_;
      items->back().bound_sender = bound_sender_;
    };
    if (c_->keep_all) {
      auto has_room = [this, &e]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(c_->mu) {
        for (Channel::Queue* q : c_->readers) {
          if (q->per_sender[e.sender] >= c_->capacity) return false;
        }
        return true;
      };
      if (!has_room()) {
        ++blocked_writes_;
        const absl::Time start = absl::Now();
        const bool room = AwaitWithTimeout(*c_, lock, timeout, has_room);
        blocked_time_ += absl::Now() - start;
        if (!room) return absl::DeadlineExceededError("transitions reader full");
      }
      for (Channel::Queue* q : c_->readers) {
        deliver(&q->items);
        ++q->per_sender[e.sender];
      }
    } else {
      if (c_->transient_local) {
        Envelope& last = c_->last[e.sender] = e;
        last.origin = origin_;
        last.bound_sender = bound_sender_;
      }
      // Keep-last: the sender's oldest sample in a reader goes when a newer one exceeds the
      // depth.
      for (Channel::Queue* q : c_->readers) {
        const auto same = [&e](const Envelope& x) { return x.sender == e.sender; };
        if (static_cast<size_t>(std::count_if(q->items.begin(), q->items.end(), same)) >=
            c_->capacity) {
          q->items.erase(std::find_if(q->items.begin(), q->items.end(), same));
        }
        deliver(&q->items);
      }
    }
    c_->changed.notify_all();
    return absl::OkStatus();
  }
  uint64_t blocked_writes() const override { return blocked_writes_; }
  absl::Duration blocked_time() const override { return blocked_time_; }
  int MatchedReaders() const override {
    std::lock_guard lock(c_->mu);
    return static_cast<int>(c_->readers.size());
  }
  std::vector<uint64_t> MatchedReaderOrigins() override {
    std::lock_guard lock(c_->mu);
    std::vector<uint64_t> out;
    for (const Channel::Queue* q : c_->readers) out.push_back(q->origin);
    return out;
  }

 private:
  Channel* c_;
  uint64_t origin_;
  std::optional<uint32_t> bound_sender_;
  uint64_t blocked_writes_ = 0;
  absl::Duration blocked_time_;
};

class InprocReader : public Reader {
 public:
  InprocReader(Channel* c, uint64_t origin) : c_(c) {
    queue_.origin = origin;
    std::lock_guard lock(c_->mu);
    if (!c_->keep_all) {
      for (const auto& [sender, e] : c_->last) queue_.items.push_back(e);
    }
    c_->readers.push_back(&queue_);
  }
  ~InprocReader() override {
    std::lock_guard lock(c_->mu);
    std::erase(c_->readers, &queue_);
    c_->changed.notify_all();  // a writer waiting for this reader's room goes on
  }

  absl::StatusOr<int> Take(std::vector<Envelope>* out, int max) override {
    std::lock_guard lock(c_->mu);
    int n = 0;
    while (n < max && !queue_.items.empty()) {
      if (c_->keep_all) --queue_.per_sender[queue_.items.front().sender];
      out->push_back(std::move(queue_.items.front()));
      queue_.items.pop_front();
      if ((out->back().skipped = Skip(out->back().origin))) out->back().payload.clear();
      ++n;
    }
    if (n > 0) c_->changed.notify_all();  // room for the writers
    return n;
  }

  bool Wait(absl::Duration timeout) override {
    std::unique_lock lock(c_->mu);
    auto ready = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(c_->mu) { return !queue_.items.empty(); };
    return AwaitWithTimeout(*c_, lock, timeout, ready);
  }

  bool OriginAlive(uint64_t origin) override {
    std::lock_guard lock(c_->mu);
    return c_->writers.contains(origin);
  }

 private:
  Channel* c_;
  Channel::Queue queue_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Writer>> InprocTransport::CreateWriter(Topic topic) {
  if (topic == Topic::kTransitions) {
    return absl::InvalidArgumentError(
        "a transitions writer is an actor's: CreateTransitionsWriter");
  }
  return std::make_unique<InprocWriter>(bus_->GetChannel(run_id_, topic), origin_, std::nullopt);
}

absl::StatusOr<std::unique_ptr<Writer>> InprocTransport::CreateTransitionsWriter(
    uint32_t actor_id) {
  return std::make_unique<InprocWriter>(bus_->GetChannel(run_id_, Topic::kTransitions), origin_,
                                        actor_id);
}

absl::StatusOr<std::unique_ptr<Reader>> InprocTransport::CreateReader(Topic topic) {
  return std::make_unique<InprocReader>(bus_->GetChannel(run_id_, topic), origin_);
}

std::string InprocTransport::Describe() const {
  return absl::StrCat("in-process transport, run id ", run_id_);
}

}  // namespace mndq
