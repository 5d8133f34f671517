// Learner checkpoints on disk (docs/fault_tolerance.md): a protobuf Checkpoint behind a header
// that makes damage visible:
//   "MNDQCKPT" | format version (u32) | payload length (u64) | FNV-1a 64 of the payload (u64)
//   | payload
// all little-endian. Written atomically: a temporary file in the same folder, fsync, rename
// over the old one, fsync of the folder; the last good checkpoint is never half overwritten.
#ifndef MNDQ_LEARNER_CHECKPOINT_H_
#define MNDQ_LEARNER_CHECKPOINT_H_

#include <array>
#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/agent/agent_tables.h"
#include "common/agent/model.h"
#include "proto/mndq.pb.h"

namespace mndq {

inline constexpr uint32_t kCheckpointFormat = 1;
inline constexpr char kCheckpointFile[] = "checkpoint.pb";

std::string EncodeCheckpointFile(const proto::Checkpoint& checkpoint);
// Refuses, saying which, a file that is not a checkpoint, is truncated, fails its checksum,
// or has another format or schema (kWireSchema).
absl::StatusOr<proto::Checkpoint> DecodeCheckpointFile(absl::string_view bytes,
                                                       const std::string& path);
absl::StatusOr<proto::Checkpoint> ReadCheckpointFile(const std::string& path);

// The learning state a checkpoint holds, decoded: the tables and their version, the Dyna
// model and the planning stream (Learner::Resume puts them back).
struct CheckpointLearningState {
  AgentTables tables;
  uint64_t table_version = 0;
  Model model;
  std::array<uint64_t, 4> planning_rng = {};
  uint64_t planning_updates = 0;
};
// Checks them against `layout` (the checkpoint's own configuration's): refuses, saying which
// part, tables of other sizes or with bad values, a model entry or outcome that does not fit,
// a planning stream that is not 4 words.
absl::StatusOr<CheckpointLearningState> DecodeLearningState(const proto::Checkpoint& checkpoint,
                                                            const TableLayout& layout);
// The model's entries into checkpoint.model, in insertion order: for each entry the outcomes
// of the actions it has seen, in action order (the inverse of DecodeLearningState's).
void AddModelEntries(const Model& model, proto::Checkpoint* checkpoint);

}  // namespace mndq

#endif  // MNDQ_LEARNER_CHECKPOINT_H_
