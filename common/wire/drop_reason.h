// Why a receiver drops a message whole (proto/README.md "Validation"), and the name each
// reason has wherever it shows: the drop counts of Stats and TransitionBatch on the wire,
// the stats and every log line. One definition: the list below; the enum, the names and
// kAllDropReasons are generated from it, and drop_reason_test checks the names and
// proto/README.md's table against it. The names are part of the wire format: never rename one.
#ifndef MNDQ_COMMON_WIRE_DROP_REASON_H_
#define MNDQ_COMMON_WIRE_DROP_REASON_H_

#include <cstdint>
#include <optional>
#include <ostream>

#include "absl/strings/string_view.h"

namespace mndq {

// X(enumerator, name, what failed)
#define MNDQ_DROP_REASONS(X)                                                              \
  X(kDecode, "decode", "not a parsable payload, or too large")                            \
  X(kSchema, "schema", "another schema than this build's")                                \
  X(kRunId, "run_id", "another run's id")                                                 \
  X(kSender, "sender", "envelope and payload disagree, or not the learner")               \
  X(kDims, "dims", "sizes that do not fit the run")                                       \
  X(kRange, "range", "an index or a count outside the run's ranges")                      \
  X(kNonFinite, "nonfinite", "NaN or infinity")                                           \
  X(kDuplicate, "duplicate", "a sequence number seen already")                            \
  X(kStale, "stale", "a table older than (or the same as) the one held")                  \
  X(kSequence, "sequence", "far ahead (an absurd jump), or a call with transitions")      \
  X(kConflict, "conflict", "a valid run configuration that is not the run's")             \
  X(kIdentities, "identities", "a new actor id or process past the learner's limits")     \
  X(kImpossible, "impossible", "a transition the run's map and rules cannot produce")     \
  X(kEpisode, "episode", "an episode record the sender's transitions do not bear out")    \
  X(kImpostor, "impostor", "an actor process's identity sent by another DDS participant") \
  X(kForeign, "foreign", "a message of another learner than the one followed")            \
  X(kQuarantined, "quarantined", "a batch of a process quarantined for its refused batches")

#define MNDQ_DROP_REASON_ENUMERATOR(enumerator, name, what) enumerator,
enum class DropReason : uint8_t { MNDQ_DROP_REASONS(MNDQ_DROP_REASON_ENUMERATOR) };
#undef MNDQ_DROP_REASON_ENUMERATOR

#define MNDQ_DROP_REASON_VALUE(enumerator, name, what) DropReason::enumerator,
inline constexpr DropReason kAllDropReasons[] = {MNDQ_DROP_REASONS(MNDQ_DROP_REASON_VALUE)};
#undef MNDQ_DROP_REASON_VALUE

// The key under which a receiver sums the counts an actor reports for names that are none of
// the above (a newer build's, or made up): a report keeps at most these names and this one.
inline constexpr absl::string_view kOtherDropReason = "other";

// "decode", "run_id", ...: the name counted and shown.
absl::string_view DropReasonName(DropReason reason);
// The reason of that name; nullopt for any other string (actors report names of their own).
std::optional<DropReason> DropReasonFromName(absl::string_view name);
// Writes the name (logs, test failures).
std::ostream& operator<<(std::ostream& out, DropReason reason);

}  // namespace mndq

#endif  // MNDQ_COMMON_WIRE_DROP_REASON_H_
