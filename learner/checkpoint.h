// Learner checkpoints on disk (README "Checkpoints"): a protobuf Checkpoint behind a header
// that makes damage visible:
//   "MNDQCKPT" | format version (u32) | payload length (u64) | FNV-1a 64 of the payload (u64)
//   | payload
// all little-endian. Written atomically: a temporary file in the same folder, fsync, rename
// over the old one, fsync of the folder; the last good checkpoint is never half overwritten.
#ifndef MNDQ_LEARNER_CHECKPOINT_H_
#define MNDQ_LEARNER_CHECKPOINT_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "proto/mndq.pb.h"

namespace mndq {

inline constexpr uint32_t kCheckpointFormat = 1;
inline constexpr char kCheckpointFile[] = "checkpoint.pb";

std::string EncodeCheckpointFile(const proto::Checkpoint& checkpoint);
// Refuses, saying which, a file that is not a checkpoint, is truncated, fails its checksum,
// or has another format or schema version.
absl::StatusOr<proto::Checkpoint> DecodeCheckpointFile(absl::string_view bytes,
                                                       const std::string& path);
absl::StatusOr<proto::Checkpoint> ReadCheckpointFile(const std::string& path);

}  // namespace mndq

#endif  // MNDQ_LEARNER_CHECKPOINT_H_
