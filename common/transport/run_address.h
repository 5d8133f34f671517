// What names a run on the network: its run id (the DDS partition every topic of the run uses,
// and the folder its files go to) and the DDS domain. Checked where a user gives them (flags)
// and where a message names them.
#ifndef MNDQ_COMMON_TRANSPORT_RUN_ADDRESS_H_
#define MNDQ_COMMON_TRANSPORT_RUN_ADDRESS_H_

#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace mndq {

// A run id names a DDS partition and a folder: 1–64 of [A-Za-z0-9._-], not starting with '.'.
absl::Status ValidateRunId(absl::string_view run_id);

// Largest domain id whose ports fit Cyclone's default port mapping: the unicast discovery
// port of participant index i is 7400 + 250·domain + 10 + 2·i, and deploy/cyclonedds.xml
// allows indices up to 300, so 7410 + 250·230 + 600 = 65510 is the last that fits.
inline constexpr int kMaxDdsDomain = 230;
absl::Status ValidateDdsDomain(int64_t domain);

// The DDS partition of actor `actor_id`'s transitions in run `run_id`: "<run_id>.actor-<id>".
// deploy/security/make_certs.sh lets identity actor-<i> publish transitions in its own only, so
// a reader knows from DDS which actor a writer may speak for.
std::string ActorPartition(absl::string_view run_id, uint32_t actor_id);
// The partition expression a reader of every actor's transitions uses: "<run_id>.actor-*".
std::string AnyActorPartition(absl::string_view run_id);
// The actor `partition` is ActorPartition of in `run_id` (the decimal id as ActorPartition
// writes it, up to 2^32 - 2), or nullopt.
std::optional<uint32_t> ActorOfPartition(absl::string_view run_id, absl::string_view partition);

}  // namespace mndq

#endif  // MNDQ_COMMON_TRANSPORT_RUN_ADDRESS_H_
