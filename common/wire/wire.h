// Payload codecs with validation (proto/README.md). Whatever arrives from the network is
// checked against the run's layout before it can touch a table: a payload that fails is
// dropped whole, and the reason it gives is counted by the receiver.
#ifndef MNDQ_COMMON_WIRE_WIRE_H_
#define MNDQ_COMMON_WIRE_WIRE_H_

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "common/agent/agent_tables.h"
#include "common/agent/episode.h"
#include "common/agent/transition.h"
#include "common/env/map.h"
#include "common/env/params.h"
#include "common/transport/transport.h"
#include "common/wire/drop_reason.h"
#include "proto/mndq.pb.h"

namespace mndq {

// The schema of every payload: the version of its layout in proto/mndq.proto, carried in
// its `schema` field (RunConfig's `schema_version`); receivers drop any other ("schema").
// A RunConfig is the config topic's payload: kRunConfigSchema (common/run/run_files.h, which
// writes config.json) is this one, and wire.cc checks that they agree.
inline constexpr uint32_t kWireSchema = 1;
// Largest payload a receiver parses, and most transitions in one batch (an actor's
// --batch_size). A batch is at most kMaxBatchBytes: the largest an actor can make,
// kMaxBatchTransitions transitions each ending an episode, is 0.55 MB (wire_test), and
// proto/envelope.idl bounds BatchEnvelope's payload to it, so Cyclone refuses a larger sample
// before the learner copies it.
inline constexpr size_t kMaxPayloadBytes = 64u << 20;
inline constexpr int kMaxBatchTransitions = 1 << 13;
inline constexpr size_t kMaxBatchBytes = 1u << 20;
// And at most kMaxBatchHeaderBytes plus kMaxBatchEntryBytes per transition and per episode
// record (the largest take at most 48 and 32: wire_test), else it is padded ("decode").
inline constexpr size_t kMaxBatchHeaderBytes = 4096;
inline constexpr size_t kMaxBatchEntryBytes = 64;

// Sanity limits (proto/README.md "Validation"). Actor ids are 0…kMaxActorId. A batch whose
// sequence number jumps more than kMaxSeqGap past the sender's last is refused ("sequence"):
// an actor keeps at most 128 batches in flight, and a resumed learner misses at most a
// checkpoint interval of them. A snapshot more than kMaxVersionJump versions or kMaxEpochJump
// epochs beyond the held one is refused likewise.
inline constexpr uint32_t kMaxActorId = 65535;
inline constexpr uint64_t kMaxSeqGap = uint64_t{1} << 24;
inline constexpr uint64_t kMaxVersionJump = uint64_t{1} << 32;
inline constexpr uint64_t kMaxEpochJump = 1024;
// Acknowledgements in one snapshot; drop reasons in one report, and their length.
inline constexpr int kMaxAcks = 1 << 16;
inline constexpr int kMaxReasons = 32;
inline constexpr size_t kMaxReasonLength = 32;

// What a learner keeps per sender (proto/README.md "Limits"): at most kMaxActors actor ids
// (the DDS transitions reader's max_instances, common/transport/dds_transport.cc) and
// kMaxIncarnations processes per id; past them it refuses new ones ("identities"). So a
// snapshot carries at most kMaxActors * kMaxIncarnations acknowledgements, well within the
// actors' kMaxAcks, and a stats message at most kMaxActors actor rows.
inline constexpr int kMaxActors = 256;
inline constexpr int kMaxIncarnations = 16;
static_assert(kMaxActors * kMaxIncarnations <= kMaxAcks);
// A batch's blocked_s above this (about 32 years) is refused ("range"): sums of them stay
// finite.
inline constexpr double kMaxBlockedSeconds = 1e9;
// The largest snapshot and stats message a learner sends (it refuses to send a larger one,
// and says so): a snapshot within what receivers parse; a stats message of kMaxActors rows,
// each with every drop reason, is below 128 KiB.
inline constexpr size_t kMaxSnapshotBytes = kMaxPayloadBytes;
inline constexpr size_t kMaxStatsBytes = 256u << 10;

// Drop counts by reason name (DropReasonName), as processes keep and report them: keyed by
// the name, since an actor's report on the wire may hold names this build does not know.
using DropCounts = std::map<std::string, uint64_t>;

// A step's events as the bits of TransitionBatch.event_bits (proto/README.md), and back.
inline constexpr uint32_t kAllEventBits = (1u << 7) - 1;
uint32_t PackEvents(const StepEvents& events);
StepEvents UnpackEvents(uint32_t bits, int entered_target);

struct DecodedBatch {
  uint32_t actor_id = 0;
  uint64_t incarnation = 0;
  uint64_t table_version = 0;
  double blocked_s = 0;
  std::vector<Transition> transitions;
  std::vector<EpisodeSummary> episodes;
  DropCounts dropped;  // what the actor dropped, as it reports it
  uint32_t foreign_readers = 0;
  uint64_t following = 0;  // the learner it follows (its origin)
};

std::string EncodeBatch(uint32_t actor_id, uint64_t incarnation, uint64_t table_version,
                        const std::vector<Transition>& transitions,
                        const std::vector<EpisodeSummary>& episodes, double blocked_s = 0,
                        const DropCounts& dropped = {}, uint32_t foreign_readers = 0,
                        uint64_t following = 0);
// False, with `reason` set, when the payload must be dropped. So are the other checks below:
// `reason` is written only when they return false.
bool DecodeBatch(const std::string& payload, const GridMap& map, const Params& params,
                 const TableLayout& layout, DecodedBatch* out, DropReason* reason);

struct ActorAck {
  uint32_t actor_id = 0;
  uint64_t incarnation = 0;
  uint64_t seq = 0;
};

// Acknowledgements as a snapshot or delta carries them; AcksFromProto is false (and leaves
// `acks` empty) when one names an actor id past kMaxActorId.
void AcksToProto(const std::vector<ActorAck>& acks,
                 google::protobuf::RepeatedPtrField<proto::ActorAck>* out);
bool AcksFromProto(const google::protobuf::RepeatedPtrField<proto::ActorAck>& in,
                   std::vector<ActorAck>* acks);

// The tables a snapshot (or a checkpoint's) holds beside main and risk: Q_e^j and the
// patrolman's Q_p. Each is either absent (a writer from before they existed: zeros) or whole.
bool ExtraTableFits(const proto::TableSnapshot& s, const AgentTables& tables);
void CopyExtraTables(const proto::TableSnapshot& s, AgentTables* tables);

struct SnapshotInfo {
  uint64_t version = 0;
  uint64_t transitions_applied = 0;
  bool done = false;
  int64_t published_unix_ns = 0;
  std::vector<ActorAck> acks = {};
  uint64_t epoch = 0;           // which learner (a resumed one has a higher epoch)
  uint64_t episodes_total = 0;  // episodes the run has counted
};

// Writes `info` and the schema into a TableSnapshot or a TableDelta: the fields both carry, of
// the same names (one place for what a keyframe and a delta say about their tables).
template <typename TableMessage>
void SetSnapshotInfo(const SnapshotInfo& info, TableMessage* m) {
  m->set_schema(kWireSchema);
  m->set_version(info.version);
  m->set_transitions_applied(info.transitions_applied);
  m->set_episodes_total(info.episodes_total);
  m->set_done(info.done);
  m->set_published_unix_ns(info.published_unix_ns);
  m->set_epoch(info.epoch);
  AcksToProto(info.acks, m->mutable_acks());
}
// The other way, but for the acknowledgements (the decoders check those first).
template <typename TableMessage>
void GetSnapshotInfo(const TableMessage& m, SnapshotInfo* info) {
  info->version = m.version();
  info->transitions_applied = m.transitions_applied();
  info->episodes_total = m.episodes_total();
  info->done = m.done();
  info->published_unix_ns = m.published_unix_ns();
  info->epoch = m.epoch();
}

// How table values travel: exactly (float64), or as float32, half the bytes (DESIGN.md §8;
// the learner's --wire_float32). Checkpoints hold float64 always.
enum class ValuePrecision { kFloat64, kFloat32 };

// A finite double as a float: clamped to the float range first (a cast of a value outside it
// is undefined; Q values stay far inside it, bounded by the rewards over 1 - gamma).
inline float ToFloat(double v) {
  return static_cast<float>(std::clamp(v, -static_cast<double>(std::numeric_limits<float>::max()),
                                       static_cast<double>(std::numeric_limits<float>::max())));
}

// A value as it arrives at the other end with `precision`.
inline double AsSent(double v, ValuePrecision precision) {
  return precision == ValuePrecision::kFloat32 ? static_cast<double>(ToFloat(v)) : v;
}

std::string EncodeSnapshot(const AgentTables& tables, const SnapshotInfo& info,
                           ValuePrecision precision = ValuePrecision::kFloat64);
// Tables in a checkpoint file are not a DDS sample: they may be larger than one (float64
// tables of 256x256 with 26 targets: 70.8 MB), up to what protobuf parses.
inline constexpr size_t kMaxCheckpointTablesBytes = size_t{2000} << 20;

// Parses and checks a snapshot of at most `max_bytes` (kDecode above); only when it is valid
// are `tables` overwritten.
bool DecodeSnapshot(const std::string& payload, AgentTables* tables, SnapshotInfo* info,
                    DropReason* reason, size_t max_bytes = kMaxPayloadBytes);
// The (epoch, version) of a serialized TableSnapshot without parsing its tables: false when the
// payload is not a well-formed message (DecodeSnapshot then says why). Lets a receiver that
// holds newer tables skip an old keyframe's megabytes.
bool PeekSnapshotVersion(const std::string& payload, uint64_t* epoch, uint64_t* version);
// Whether a valid snapshot may follow the one held (epoch, version): false with `reason`
// kStale for an older or the same one, kSequence for an absurd jump ahead. The learner's
// first snapshot is version 1, so anything follows (epoch 0, version 0) but itself.
bool SnapshotFollows(const SnapshotInfo& held, const SnapshotInfo& incoming, DropReason* reason);

// The envelope of a message only the learner sends (config, tables, stats): nullopt when it
// names run `run_id` and the learner, else the reason to drop it (kRunId, kSender).
std::optional<DropReason> CheckLearnerEnvelope(const Envelope& envelope, absl::string_view run_id);

// A run configuration: parsable, the schema, a map and parameters that validate (kRange).
bool DecodeConfig(const std::string& payload, proto::RunConfig* config, DropReason* reason);

// Whether two configurations are of one run as an actor acts in it: the same algorithm, seed,
// map and parameters; the limits and settings a resumed learner may be given anew (episodes,
// max_seconds, RunSettings, and how the run was made) do not count.
bool SameRun(const proto::RunConfig& a, const proto::RunConfig& b);

// A stats message as a monitor of run `run_id` checks it: at most kMaxStatsBytes and
// parsable (kDecode), the schema and run id, at most kMaxActors actors and kMaxReasons
// reasons (kDims), finite numbers (kNonFinite), rates, means and counts in range, each
// actor's blocked_s at most kMaxIncarnations * kMaxBlockedSeconds, and totals that add up
// without overflow (kRange).
bool DecodeStats(const std::string& payload, absl::string_view run_id, proto::Stats* stats,
                 DropReason* reason);

}  // namespace mndq

#endif  // MNDQ_COMMON_WIRE_WIRE_H_
