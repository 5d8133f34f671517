#include "common/wire/wire.h"

#include <array>
#include <cmath>

#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/wire_format_lite.h"

#include "absl/strings/str_cat.h"
#include "common/run/proto_convert.h"
#include "common/run/run_files.h"
#include "common/run/run_setup.h"

namespace mndq {

static_assert(kRunConfigSchema == kWireSchema, "one schema for every payload, RunConfig too");

namespace {

bool Fail(DropReason* reason, DropReason why) {
  *reason = why;
  return false;
}

template <typename T>
bool AllFinite(const google::protobuf::RepeatedField<T>& values) {
  for (T v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Drop counts as reported on the wire: at most kMaxReasons reasons of kMaxReasonLength.
bool ReasonsFit(const google::protobuf::Map<std::string, uint64_t>& counts) {
  if (counts.size() > static_cast<size_t>(kMaxReasons)) return false;
  for (const auto& [reason, count] : counts) {
    if (reason.empty() || reason.size() > kMaxReasonLength) return false;
  }
  return true;
}

// Sum of the counts, false on overflow.
bool SumCounts(const google::protobuf::Map<std::string, uint64_t>& counts, uint64_t* sum) {
  *sum = 0;
  for (const auto& [reason, count] : counts) {
    if (__builtin_add_overflow(*sum, count, sum)) return false;
  }
  return true;
}

bool InUnit(double v) { return v >= 0 && v <= 1; }

// One table's values in a snapshot: its float64 field or its float32 one.
struct SnapshotValues {
  const google::protobuf::RepeatedField<double>& f64;
  const google::protobuf::RepeatedField<float>& f32;

  // In one of the two fields only.
  bool OneField() const { return f64.empty() || f32.empty(); }
  size_t size() const { return f64.size() + f32.size(); }
  bool Finite() const { return AllFinite(f64) && AllFinite(f32); }
  // Into `to` (of size()); zeros when the table is absent.
  void CopyTo(std::vector<double>& to) const {
    if (!f64.empty()) {
      std::copy(f64.begin(), f64.end(), to.begin());
    } else if (!f32.empty()) {
      std::copy(f32.begin(), f32.end(), to.begin());
    } else {
      std::fill(to.begin(), to.end(), 0.0);
    }
  }
};

std::array<SnapshotValues, 4> Values(const proto::TableSnapshot& s) {
  return {SnapshotValues{s.main(), s.main_f32()}, SnapshotValues{s.risk(), s.risk_f32()},
          SnapshotValues{s.risk_by_behaviour(), s.risk_by_behaviour_f32()},
          SnapshotValues{s.patrol(), s.patrol_f32()}};
}

// `values` into a float64 or a float32 field.
void AddValues(const std::vector<double>& values, ValuePrecision precision,
               google::protobuf::RepeatedField<double>* f64,
               google::protobuf::RepeatedField<float>* f32) {
  if (precision == ValuePrecision::kFloat64) {
    f64->Add(values.begin(), values.end());
    return;
  }
  f32->Reserve(static_cast<int>(values.size()));
  for (double v : values) f32->AddAlreadyReserved(ToFloat(v));
}

}  // namespace

bool ExtraTableFits(const proto::TableSnapshot& s, const AgentTables& tables) {
  const auto values = Values(s);
  const size_t by_behaviour = values[2].size(), patrol = values[3].size();
  return values[2].OneField() && values[3].OneField() &&
         (by_behaviour == 0 || by_behaviour == tables.risk_by_behaviour.values().size()) &&
         (patrol == 0 || (s.num_patrol_states() == tables.patrol.states() &&
                          patrol == tables.patrol.values().size()));
}

void CopyExtraTables(const proto::TableSnapshot& s, AgentTables* tables) {
  const auto values = Values(s);
  values[2].CopyTo(tables->risk_by_behaviour.values());
  values[3].CopyTo(tables->patrol.values());
}

constexpr uint32_t kBump = 1u << 0;
constexpr uint32_t kCaught = 1u << 1;
constexpr uint32_t kCollected = 1u << 2;
constexpr uint32_t kEnteredExit = 1u << 3;
constexpr uint32_t kSuccess = 1u << 4;
constexpr uint32_t kTimeout = 1u << 5;
constexpr uint32_t kApproached = 1u << 6;

uint32_t PackEvents(const StepEvents& e) {
  return (e.bump ? kBump : 0) | (e.caught ? kCaught : 0) | (e.collected ? kCollected : 0) |
         (e.entered_exit ? kEnteredExit : 0) | (e.success ? kSuccess : 0) |
         (e.timeout ? kTimeout : 0) | (e.approached ? kApproached : 0);
}

StepEvents UnpackEvents(uint32_t bits, int entered_target) {
  StepEvents e;
  e.bump = bits & kBump;
  e.caught = bits & kCaught;
  e.collected = bits & kCollected;
  e.entered_exit = bits & kEnteredExit;
  e.success = bits & kSuccess;
  e.timeout = bits & kTimeout;
  e.approached = bits & kApproached;
  e.entered_target = static_cast<int8_t>(entered_target);
  return e;
}

std::string EncodeBatch(uint32_t actor_id, uint64_t incarnation, uint64_t table_version,
                        const std::vector<Transition>& transitions,
                        const std::vector<EpisodeSummary>& episodes, double blocked_s,
                        const DropCounts& dropped, uint32_t foreign_readers, uint64_t following) {
  proto::TransitionBatch b;
  b.set_schema(kWireSchema);
  b.set_actor_id(actor_id);
  b.set_incarnation(incarnation);
  b.set_blocked_s(blocked_s);
  b.set_foreign_readers(foreign_readers);
  b.set_following(following);
  b.set_table_version(table_version);
  const int n = static_cast<int>(transitions.size());
  for (auto* field : {b.mutable_cell(), b.mutable_risk(), b.mutable_action(), b.mutable_layer(),
                      b.mutable_entered_target(), b.mutable_next_cell(), b.mutable_next_risk()}) {
    field->Reserve(n);
  }
  for (const Transition& t : transitions) {
    b.add_cell(t.cell);
    b.add_mask(t.mask);
    b.add_risk(t.risk);
    b.add_action(t.action);
    b.add_layer(t.layer);
    b.add_event_bits(PackEvents(t.events));
    b.add_entered_target(t.events.entered_target);
    b.add_next_cell(t.next_cell);
    b.add_next_mask(t.next_mask);
    b.add_next_risk(t.next_risk);
    b.add_patrol_state(t.patrol.state);
    b.add_patrol_behaviour(t.patrol.behaviour);
    b.add_patrol_next_state(t.patrol.next_state);
  }
  for (const EpisodeSummary& s : episodes) ToProto(s, b.add_episodes());
  for (const auto& [reason, count] : dropped) (*b.mutable_dropped())[reason] = count;
  return b.SerializeAsString();
}

bool DecodeBatch(const std::string& payload, const GridMap& map, const Params& params,
                 const TableLayout& layout, DecodedBatch* out, DropReason* reason) {
  if (payload.size() > kMaxBatchBytes) return Fail(reason, DropReason::kDecode);
  proto::TransitionBatch b;
  if (!b.ParseFromString(payload)) return Fail(reason, DropReason::kDecode);
  if (b.schema() != kWireSchema) return Fail(reason, DropReason::kSchema);
  const int n = b.cell_size();
  if (n > kMaxBatchTransitions || b.episodes_size() > kMaxBatchTransitions) {
    return Fail(reason, DropReason::kDims);
  }
  // No more bytes than its transitions and records can take: nothing else (an unknown field
  // that pads a few real transitions to a megabyte) rides along.
  if (payload.size() >
      kMaxBatchHeaderBytes + kMaxBatchEntryBytes * (size_t{1} * n + b.episodes_size())) {
    return Fail(reason, DropReason::kDecode);
  }
  for (int size :
       {b.mask_size(), b.risk_size(), b.action_size(), b.layer_size(), b.event_bits_size(),
        b.entered_target_size(), b.next_cell_size(), b.next_mask_size(), b.next_risk_size()}) {
    if (size != n) return Fail(reason, DropReason::kDims);
  }
  const bool has_patrol = b.patrol_state_size() > 0;  // empty: an actor from before Q_p
  for (int size : {b.patrol_state_size(), b.patrol_behaviour_size(), b.patrol_next_state_size()}) {
    if (has_patrol && size != n) return Fail(reason, DropReason::kDims);
    if (!has_patrol && size != 0) return Fail(reason, DropReason::kDims);
  }
  const uint32_t mask_limit = uint32_t{1} << layout.num_targets;
  auto free_cell = [&](int32_t c) { return c >= 0 && c < layout.num_cells && !map.obstacle[c]; };
  out->actor_id = b.actor_id();
  out->incarnation = b.incarnation();
  if (!std::isfinite(b.blocked_s()) || b.blocked_s() < 0) {
    return Fail(reason, DropReason::kNonFinite);
  }
  if (b.blocked_s() > kMaxBlockedSeconds) return Fail(reason, DropReason::kRange);
  out->blocked_s = b.blocked_s();
  out->table_version = b.table_version();
  if (!ReasonsFit(b.dropped())) return Fail(reason, DropReason::kDims);
  out->dropped = DropCounts(b.dropped().begin(), b.dropped().end());
  out->foreign_readers = b.foreign_readers();
  out->following = b.following();
  out->transitions.clear();
  out->transitions.reserve(n);
  for (int i = 0; i < n; ++i) {
    Transition t;
    t.cell = b.cell(i);
    t.mask = b.mask(i);
    t.risk = b.risk(i);
    t.action = b.action(i);
    t.layer = b.layer(i);
    t.next_cell = b.next_cell(i);
    t.next_mask = b.next_mask(i);
    t.next_risk = b.next_risk(i);
    const int entered = b.entered_target(i);
    if (!free_cell(t.cell) || !free_cell(t.next_cell) || t.mask >= mask_limit ||
        t.next_mask >= mask_limit || t.risk < 0 || t.risk >= layout.num_risk_states ||
        t.next_risk < 0 || t.next_risk >= layout.num_risk_states || t.action < 0 ||
        t.action >= layout.num_actions || t.layer < 0 || t.layer >= layout.NumTables() ||
        (b.event_bits(i) & ~kAllEventBits) != 0 || entered < -1 || entered >= layout.num_targets) {
      return Fail(reason, DropReason::kRange);
    }
    t.events = UnpackEvents(b.event_bits(i), entered);
    if (has_patrol) {
      const int32_t state = b.patrol_state(i), behaviour = b.patrol_behaviour(i),
                    next = b.patrol_next_state(i);
      const bool chose = behaviour == kPatrol || behaviour == kTrack;
      if (state < 0 || state >= layout.num_patrol_states || next < 0 ||
          next >= layout.num_patrol_states || (state == 0) == chose ||
          (state == 0 && (behaviour != kNoBehaviour || next != 0))) {
        return Fail(reason, DropReason::kRange);
      }
      t.patrol = {.state = state, .behaviour = static_cast<int8_t>(behaviour), .next_state = next};
    }
    out->transitions.push_back(t);
  }
  out->episodes.clear();
  for (const proto::EpisodeRecord& r : b.episodes()) {
    if (!std::isfinite(r.reward())) return Fail(reason, DropReason::kNonFinite);
    if (r.steps() < 1 || r.steps() > params.max_steps || r.collisions() < 0 ||
        int64_t{r.collisions()} > 2 * int64_t{r.steps()} || r.targets() < 0 ||
        r.targets() > layout.num_targets) {
      return Fail(reason, DropReason::kRange);
    }
    out->episodes.push_back(FromProto(r));
  }
  return true;
}

std::string EncodeSnapshot(const AgentTables& tables, const SnapshotInfo& info,
                           ValuePrecision precision) {
  proto::TableSnapshot s;
  SetSnapshotInfo(info, &s);
  s.set_num_states(tables.main.states());
  s.set_num_tables(tables.main.tables());
  s.set_num_actions(tables.main.actions());
  s.set_num_risk_states(tables.risk.states());
  AddValues(tables.main.values(), precision, s.mutable_main(), s.mutable_main_f32());
  AddValues(tables.risk.values(), precision, s.mutable_risk(), s.mutable_risk_f32());
  AddValues(tables.risk_by_behaviour.values(), precision, s.mutable_risk_by_behaviour(),
            s.mutable_risk_by_behaviour_f32());
  s.set_num_patrol_states(tables.patrol.states());
  AddValues(tables.patrol.values(), precision, s.mutable_patrol(), s.mutable_patrol_f32());
  return s.SerializeAsString();
}

bool DecodeSnapshot(const std::string& payload, AgentTables* tables, SnapshotInfo* info,
                    DropReason* reason, size_t max_bytes) {
  if (payload.size() > max_bytes) return Fail(reason, DropReason::kDecode);
  proto::TableSnapshot s;
  if (!s.ParseFromString(payload)) return Fail(reason, DropReason::kDecode);
  if (s.schema() != kWireSchema) return Fail(reason, DropReason::kSchema);
  const auto values = Values(s);
  if (s.num_states() != tables->main.states() || s.num_tables() != tables->main.tables() ||
      s.num_actions() != tables->main.actions() || s.num_risk_states() != tables->risk.states() ||
      !values[0].OneField() || values[0].size() != tables->main.values().size() ||
      !values[1].OneField() || values[1].size() != tables->risk.values().size() ||
      !ExtraTableFits(s, *tables) || s.acks_size() > kMaxAcks) {
    return Fail(reason, DropReason::kDims);
  }
  for (const SnapshotValues& v : values) {
    if (!v.Finite()) return Fail(reason, DropReason::kNonFinite);
  }
  std::vector<ActorAck> acks;
  if (!AcksFromProto(s.acks(), &acks)) return Fail(reason, DropReason::kRange);
  values[0].CopyTo(tables->main.values());
  values[1].CopyTo(tables->risk.values());
  CopyExtraTables(s, tables);
  GetSnapshotInfo(s, info);
  info->acks = std::move(acks);
  return true;
}

void AcksToProto(const std::vector<ActorAck>& acks,
                 google::protobuf::RepeatedPtrField<proto::ActorAck>* out) {
  for (const ActorAck& a : acks) {
    proto::ActorAck* p = out->Add();
    p->set_actor_id(a.actor_id);
    p->set_incarnation(a.incarnation);
    p->set_seq(a.seq);
  }
}

bool AcksFromProto(const google::protobuf::RepeatedPtrField<proto::ActorAck>& in,
                   std::vector<ActorAck>* acks) {
  acks->clear();
  for (const proto::ActorAck& a : in) {
    if (a.actor_id() > kMaxActorId) {
      acks->clear();
      return false;
    }
    acks->push_back({.actor_id = a.actor_id(), .incarnation = a.incarnation(), .seq = a.seq()});
  }
  return true;
}

bool PeekSnapshotVersion(const std::string& payload, uint64_t* epoch, uint64_t* version) {
  if (payload.size() > kMaxPayloadBytes) return false;
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const uint8_t*>(payload.data()),
                                            static_cast<int>(payload.size()));
  *epoch = *version = 0;
  while (const uint32_t tag = in.ReadTag()) {
    const int field = google::protobuf::internal::WireFormatLite::GetTagFieldNumber(tag);
    const auto type = google::protobuf::internal::WireFormatLite::GetTagWireType(tag);
    if (type == google::protobuf::internal::WireFormatLite::WIRETYPE_VARINT &&
        (field == proto::TableSnapshot::kVersionFieldNumber ||
         field == proto::TableSnapshot::kEpochFieldNumber)) {
      uint64_t v = 0;
      if (!in.ReadVarint64(&v)) return false;
      *(field == proto::TableSnapshot::kVersionFieldNumber ? version : epoch) = v;
    } else if (!google::protobuf::internal::WireFormatLite::SkipField(&in, tag)) {
      return false;
    }
  }
  return in.ConsumedEntireMessage();
}

bool SnapshotFollows(const SnapshotInfo& held, const SnapshotInfo& incoming, DropReason* reason) {
  if (incoming.epoch < held.epoch ||
      (incoming.epoch == held.epoch && incoming.version <= held.version)) {
    return Fail(reason, DropReason::kStale);
  }
  if (incoming.epoch - held.epoch > kMaxEpochJump ||
      (incoming.epoch == held.epoch && incoming.version - held.version > kMaxVersionJump)) {
    return Fail(reason, DropReason::kSequence);
  }
  return true;
}

std::optional<DropReason> CheckLearnerEnvelope(const Envelope& e, absl::string_view run_id) {
  if (e.run_id != run_id) return DropReason::kRunId;
  if (e.sender != kLearnerSender) return DropReason::kSender;
  return std::nullopt;
}

bool SameRun(const proto::RunConfig& a, const proto::RunConfig& b) {
  auto acted = [](proto::RunConfig c) {
    c.clear_episodes();
    c.clear_eval_episodes();
    c.clear_actors();
    c.clear_transport();
    c.clear_lockstep();
    c.clear_max_seconds();
    c.clear_settings();
    return c.SerializeAsString();
  };
  return acted(a) == acted(b);
}

bool DecodeConfig(const std::string& payload, proto::RunConfig* config, DropReason* reason) {
  if (payload.size() > kMaxPayloadBytes) return Fail(reason, DropReason::kDecode);
  proto::RunConfig c;
  if (!c.ParseFromString(payload)) return Fail(reason, DropReason::kDecode);
  if (c.schema_version() != kWireSchema) return Fail(reason, DropReason::kSchema);
  if (!RunSetup::FromConfig(c).ok()) return Fail(reason, DropReason::kRange);
  *config = std::move(c);
  return true;
}

bool DecodeStats(const std::string& payload, absl::string_view run_id, proto::Stats* stats,
                 DropReason* reason) {
  if (payload.size() > kMaxStatsBytes) return Fail(reason, DropReason::kDecode);
  proto::Stats s;
  if (!s.ParseFromString(payload)) return Fail(reason, DropReason::kDecode);
  if (s.schema() != kWireSchema) return Fail(reason, DropReason::kSchema);
  if (s.run_id() != run_id) return Fail(reason, DropReason::kRunId);
  if (s.actors_size() > kMaxActors || !ReasonsFit(s.dropped())) {
    return Fail(reason, DropReason::kDims);
  }
  for (const proto::ActorStats& a : s.actors()) {
    if (!ReasonsFit(a.dropped())) return Fail(reason, DropReason::kDims);
  }
  for (double v :
       {s.elapsed_s(), s.transitions_per_s(), s.planning_updates_per_s(), s.mean_reward(),
        s.mean_steps(), s.mean_collisions(), s.success_rate(), s.unix_time()}) {
    if (!std::isfinite(v)) return Fail(reason, DropReason::kNonFinite);
  }
  for (const proto::ActorStats& a : s.actors()) {
    if (!std::isfinite(a.last_seen_s()) || !std::isfinite(a.blocked_s())) {
      return Fail(reason, DropReason::kNonFinite);
    }
  }
  uint64_t dropped = 0;
  if (s.elapsed_s() < 0 || s.unix_time() < 0 || s.transitions_per_s() < 0 ||
      s.planning_updates_per_s() < 0 || s.mean_steps() < 0 || s.mean_collisions() < 0 ||
      !InUnit(s.success_rate()) || s.window_episodes() < 0 ||
      static_cast<uint64_t>(s.window_episodes()) > s.episodes_total() ||
      s.actors_alive() > static_cast<uint32_t>(s.actors_size()) ||
      !SumCounts(s.dropped(), &dropped) || dropped != s.dropped_total()) {
    return Fail(reason, DropReason::kRange);
  }
  uint64_t lost = 0;
  for (const proto::ActorStats& a : s.actors()) {
    uint64_t actor_dropped = 0;
    if (a.actor_id() > kMaxActorId || a.last_seen_s() < 0 || a.blocked_s() < 0 ||
        a.blocked_s() > kMaxIncarnations * kMaxBlockedSeconds ||
        !SumCounts(a.dropped(), &actor_dropped) || __builtin_add_overflow(lost, a.lost(), &lost)) {
      return Fail(reason, DropReason::kRange);
    }
  }
  if (lost != s.lost_total()) return Fail(reason, DropReason::kRange);
  if (s.has_eval()) {
    const proto::GreedyEval& g = s.eval();
    for (double v : {g.elapsed_s(), g.success_rate(), g.mean_collisions(), g.mean_steps(),
                     g.mean_reward(), g.eval_seconds()}) {
      if (!std::isfinite(v)) return Fail(reason, DropReason::kNonFinite);
    }
    if (g.elapsed_s() < 0 || g.elapsed_s() > s.elapsed_s() || g.episodes() < 0 ||
        !InUnit(g.success_rate()) || g.mean_collisions() < 0 || g.mean_steps() < 0 ||
        g.eval_seconds() < 0 || g.table_version() > s.table_version()) {
      return Fail(reason, DropReason::kRange);
    }
  }
  *stats = std::move(s);
  return true;
}

}  // namespace mndq
