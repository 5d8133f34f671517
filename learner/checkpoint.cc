#include "learner/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/env/events.h"
#include "common/env/map.h"
#include "common/run/run_files.h"
#include "common/util/files.h"
#include "common/wire/wire.h"

namespace mndq {
namespace {

constexpr char kMagic[] = "MNDQCKPT";
constexpr size_t kHeader = 8 + 4 + 8 + 8;

void PutLe(std::string* out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>(v >> (8 * i)));
}

uint64_t GetLe(absl::string_view in, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t{static_cast<unsigned char>(in[at + i])} << (8 * i);
  return v;
}

}  // namespace

std::string EncodeCheckpointFile(const proto::Checkpoint& checkpoint) {
  const std::string payload = checkpoint.SerializeAsString();
  std::string out(kMagic, 8);
  PutLe(&out, kCheckpointFormat, 4);
  PutLe(&out, payload.size(), 8);
  PutLe(&out, Fnv1a64(payload), 8);
  out += payload;
  return out;
}

absl::StatusOr<proto::Checkpoint> DecodeCheckpointFile(absl::string_view bytes,
                                                       const std::string& path) {
  auto refuse = [&path](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", why));
  };
  if (bytes.size() < 8 || bytes.substr(0, 8) != absl::string_view(kMagic, 8)) {
    return refuse("not an MNDQ checkpoint (no MNDQCKPT header)");
  }
  if (bytes.size() < kHeader) return refuse("truncated checkpoint (header cut short)");
  const uint64_t format = GetLe(bytes, 8, 4);
  if (format != kCheckpointFormat) {
    return refuse(
        absl::StrCat("checkpoint format ", format, ", this build reads ", kCheckpointFormat));
  }
  const uint64_t length = GetLe(bytes, 12, 8);
  if (bytes.size() - kHeader < length) {
    return refuse(absl::StrCat("truncated checkpoint: ", bytes.size() - kHeader, " of ", length,
                               " payload bytes"));
  }
  if (bytes.size() - kHeader > length) return refuse("checkpoint has bytes after its payload");
  const absl::string_view payload = bytes.substr(kHeader);
  if (Fnv1a64(payload) != GetLe(bytes, 20, 8)) {
    return refuse("checkpoint checksum mismatch: the file is damaged");
  }
  proto::Checkpoint c;
  if (!c.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
    return refuse("checkpoint payload does not parse");
  }
  if (c.schema() != kWireSchema) {
    return refuse(
        absl::StrCat("checkpoint schema ", c.schema(), ", this build reads ", kWireSchema));
  }
  return c;
}

absl::StatusOr<proto::Checkpoint> ReadCheckpointFile(const std::string& path) {
  absl::StatusOr<std::string> bytes = ReadFile(path);
  if (!bytes.ok()) return bytes.status();
  return DecodeCheckpointFile(*bytes, path);
}

absl::StatusOr<CheckpointLearningState> DecodeLearningState(const proto::Checkpoint& c,
                                                            const TableLayout& layout) {
  auto refuse = [](absl::string_view why) {
    return absl::InvalidArgumentError(
        absl::StrCat("checkpoint does not fit its configuration: ", why));
  };
  CheckpointLearningState state{.tables = AgentTables(layout), .model = Model(layout)};
  SnapshotInfo info;
  DropReason reason = DropReason::kDecode;
  if (!DecodeSnapshot(c.tables().SerializeAsString(), &state.tables, &info, &reason,
                      kMaxCheckpointTablesBytes)) {
    return refuse(absl::StrCat("tables: ", DropReasonName(reason)));
  }
  state.table_version = info.version;
  std::vector<Model::Entry> entries;
  entries.reserve(c.model_size());
  for (const proto::ModelEntry& m : c.model()) {
    Model::Entry e;
    e.key = m.key();
    e.actions_seen = static_cast<uint8_t>(m.actions_seen());
    e.layer = static_cast<int8_t>(m.layer());
    const int n = std::popcount(m.actions_seen());
    if (m.actions_seen() > 0xFF || m.next_cell_size() != n || m.next_risk_size() != n ||
        m.next_mask_size() != n || m.event_bits_size() != n || m.entered_target_size() != n) {
      return refuse("a model entry's sizes");
    }
    int i = 0;
    for (int a = 0; a < kNumActions; ++a) {
      if (!(m.actions_seen() >> a & 1u)) continue;
      if (m.next_cell(i) < 0 || m.next_cell(i) >= layout.num_cells || m.next_risk(i) < 0 ||
          m.next_risk(i) >= layout.num_risk_states ||
          m.next_mask(i) >= (uint32_t{1} << layout.num_targets) ||
          (m.event_bits(i) & ~kAllEventBits) != 0 || m.entered_target(i) < -1 ||
          m.entered_target(i) >= layout.num_targets) {
        return refuse("a model outcome out of range");
      }
      e.outcomes[a] = {.events = UnpackEvents(m.event_bits(i), m.entered_target(i)),
                       .next_cell = static_cast<uint16_t>(m.next_cell(i)),
                       .next_risk = static_cast<uint16_t>(m.next_risk(i)),
                       .next_mask = m.next_mask(i)};
      ++i;
    }
    entries.push_back(e);
  }
  if (!state.model.Restore(std::move(entries))) return refuse("the model's keys");
  if (c.planning_rng_size() != 4) return refuse("the planning stream");
  state.planning_rng = {c.planning_rng(0), c.planning_rng(1), c.planning_rng(2), c.planning_rng(3)};
  state.planning_updates = c.planning_updates();
  return state;
}

void AddModelEntries(const Model& model, proto::Checkpoint* c) {
  for (const Model::Entry& e : model.entries()) {
    proto::ModelEntry* m = c->add_model();
    m->set_key(e.key);
    m->set_actions_seen(e.actions_seen);
    m->set_layer(e.layer);
    for (int a = 0; a < kNumActions; ++a) {
      if (!(e.actions_seen >> a & 1u)) continue;
      const Model::Outcome& o = e.outcomes[a];
      m->add_next_cell(o.next_cell);
      m->add_next_risk(o.next_risk);
      m->add_next_mask(o.next_mask);
      m->add_event_bits(PackEvents(o.events));
      m->add_entered_target(o.events.entered_target);
    }
  }
}

}  // namespace mndq
