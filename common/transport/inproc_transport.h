// In-process transport: threads of one process exchange envelopes through an InprocBus with
// the topic semantics of common/transport/transport.h. Deterministic, used by tests and by
// mndq_train's
// --transport=inproc. Locks are std::mutex and std::condition_variable, not absl::Mutex:
// ThreadSanitizer (MNDQ_SANITIZE=thread) sees pthread synchronization, but not that of
// Debian's libabsl, which is built without TSan annotations (every access under an
// absl::MutexLock then reads as a race).
#ifndef MNDQ_COMMON_TRANSPORT_INPROC_TRANSPORT_H_
#define MNDQ_COMMON_TRANSPORT_INPROC_TRANSPORT_H_

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/base/thread_annotations.h"
#include "common/transport/transport.h"

namespace mndq {

// Shared by every InprocTransport that should see each other. Thread-safe.
class InprocBus {
 public:
  // Envelopes of one sender a transitions reader holds before that sender's writes block.
  explicit InprocBus(size_t transitions_capacity = 256);
  ~InprocBus();

  struct Channel;
  // The channel of (run id, topic), created on first use; lives as long as the bus.
  Channel* GetChannel(const std::string& run_id, Topic topic);
  size_t capacity() const { return capacity_; }
  // A new origin (Envelope::origin) for a transport: 1, 2, 3, …
  uint64_t NewOrigin();

 private:
  size_t capacity_;
  std::mutex mu_;
  uint64_t origins_ ABSL_GUARDED_BY(mu_) = 0;
  std::map<std::pair<std::string, Topic>, std::unique_ptr<Channel>> channels_ ABSL_GUARDED_BY(mu_);
};

// One transport is one process, as DDS sees it: the envelopes its writers send carry its
// origin.
class InprocTransport : public Transport {
 public:
  // The bus must outlive the transport and everything it creates.
  InprocTransport(InprocBus* bus, std::string run_id)
      : bus_(bus), run_id_(std::move(run_id)), origin_(bus->NewOrigin()) {}
  uint64_t origin() const override { return origin_; }

  absl::StatusOr<std::unique_ptr<Writer>> CreateWriter(Topic topic) override;
  absl::StatusOr<std::unique_ptr<Writer>> CreateTransitionsWriter(uint32_t actor_id) override;
  absl::StatusOr<std::unique_ptr<Reader>> CreateReader(Topic topic) override;
  std::string Describe() const override;

 private:
  InprocBus* bus_;
  std::string run_id_;
  uint64_t origin_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_TRANSPORT_INPROC_TRANSPORT_H_
