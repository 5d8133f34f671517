// Cyclone DDS transport (DESIGN.md §8). One participant per DdsTransport; one publisher and one
// subscriber, both in the partition named by the run id, for config, tables and stats; a
// transitions writer has a publisher of its own in its actor's partition (ActorPartition), and
// transitions readers a subscriber of every actor's partition; one topic per Topic, all of the
// Envelope type of proto/envelope.idl. Every handle has one owner that deletes it; deleting the
// participant deletes its children, so a transport must outlive its readers and writers.
//
// Configuration: deploy/cyclonedds.xml (loopback only, no multicast) unless the environment
// sets CYCLONEDDS_URI.
#ifndef MNDQ_COMMON_TRANSPORT_DDS_TRANSPORT_H_
#define MNDQ_COMMON_TRANSPORT_DDS_TRANSPORT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/transport/run_address.h"
#include "common/transport/transport.h"

namespace mndq {

// Transitions: samples a reader holds before every writer's writes block (backpressure). The
// topic has no key (BatchEnvelope), so that no sender can make the learner's reader keep state
// per made-up sender: a reader full of instances refuses new ones, and that once stalled the
// run (issue 11). Fairness among actors is the learner's: it takes everything it holds, and
// each actor keeps at most max_in_flight (128) batches beyond its acknowledgement, so 32 actors
// never fill the reader (with 512, 8 actors of one process did, and Cyclone's local delivery
// then reordered batches, counted as lost: loss_accounting_test). Honest batches are a few kB; a
// sender that floods 1 MiB ones is quarantined, after which the learner takes them without copying.
inline constexpr int32_t kDdsTransitionsDepth = 4096;

// Points CYCLONEDDS_URI at the project's deploy/cyclonedds.xml unless it is set already.
// Returns the configuration in use (a file URI or the user's setting).
absl::StatusOr<std::string> UseProjectDdsConfig();

// A run on a DDS domain, as discovery tells it (DdsTransport::ListRuns).
struct RunOnDomain {
  std::string run_id;
  int learners = 0;  // processes that write its configuration: its learner, and standbys
  int actors = 0;    // actor ids with a transitions writer in their partition
};

class DdsTransport : public Transport {
 public:
  static absl::StatusOr<std::unique_ptr<DdsTransport>> Create(uint32_t domain,
                                                              const std::string& run_id);
  ~DdsTransport() override;
  DdsTransport(const DdsTransport&) = delete;
  DdsTransport& operator=(const DdsTransport&) = delete;

  absl::StatusOr<std::unique_ptr<Writer>> CreateWriter(Topic topic) override;
  absl::StatusOr<std::unique_ptr<Writer>> CreateTransitionsWriter(uint32_t actor_id) override;
  absl::StatusOr<std::unique_ptr<Reader>> CreateReader(Topic topic) override;
  std::string Describe() const override;
  uint64_t origin() const override;

  // The runs whose writers DDS has discovered on the domain within `wait` (the partitions of
  // the configuration topic's writers, and of the transitions writers in them), by run id.
  // Needs nothing of the run this transport was made for.
  absl::StatusOr<std::vector<RunOnDomain>> ListRuns(absl::Duration wait);

 private:
  DdsTransport(uint32_t domain, std::string run_id) : domain_(domain), run_id_(std::move(run_id)) {}
  absl::StatusOr<int32_t> GetTopic(Topic topic);

  uint32_t domain_;
  std::string run_id_;
  int32_t participant_ = 0;  // dds_entity_t; owns everything below
  int32_t publisher_ = 0;
  int32_t subscriber_ = 0;
  int32_t actors_subscriber_ = 0;  // of transitions: every actor's partition, made on first use
  int32_t topics_[5] = {0, 0, 0, 0, 0};
};

}  // namespace mndq

#endif  // MNDQ_COMMON_TRANSPORT_DDS_TRANSPORT_H_
