#include "common/wire/table_delta.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

#include "absl/strings/str_format.h"

namespace mndq {
namespace {

constexpr int kNumDeltaTables = 4;  // DeltaRows.table: main, risk, risk_by_behaviour, patrol
// ApplyDelta keeps the buffer of the values a delta overwrote up to this size (values), so
// that deltas of a big map's broadcasts (about 400,000 values on 256x256) allocate nothing.
constexpr size_t kKeptOverwritten = size_t{1} << 20;
// A row's mask has a bit per value (DeltaRows.sparse_rows), and `1 << width` stays defined.
static_assert(kNumActions < 32 && kNumPatrolBehaviours < 32);
// A row's distance, shifted past its mask, fits a sparse_rows entry (uint32).
static_assert((kMaxTableValues << kNumActions) <= (int64_t{1} << 32));

std::array<const QTable*, kNumDeltaTables> Tables(const AgentTables& t) {
  return {&t.main, &t.risk, &t.risk_by_behaviour, &t.patrol};
}

std::array<QTable*, kNumDeltaTables> Tables(AgentTables* t) {
  return {&t->main, &t->risk, &t->risk_by_behaviour, &t->patrol};
}

// The bits of the values of a row that differ from the base's by more than `tolerance` times
// the base's magnitude (0: at all). Relative, because discounted values shrink with the
// distance to a target (0.95^300 ~ 2e-7 on a big map): an absolute bound would flatten the far
// field. `now` is compared as it would be sent (`precision`).
uint32_t Moved(const double* now, const double* base, size_t width, double tolerance,
               ValuePrecision precision) {
  uint32_t moved = 0;
  for (size_t i = 0; i < width; ++i) {
    const double v = AsSent(now[i], precision);
    // Without a tolerance, by their bits: -0 and +0 are equal, but a step from one is not a
    // step from the other (it flips the sign of the value it gives).
    if (tolerance == 0 ? std::bit_cast<uint64_t>(v) != std::bit_cast<uint64_t>(base[i])
                       : std::abs(v - base[i]) > tolerance * std::abs(base[i])) {
      moved |= uint32_t{1} << i;
    }
  }
  return moved;
}

// fn(row, mask) for each row of `t` in order, rows of `width` values (`rows` or `sparse_rows`,
// see proto/mndq.proto). Stops and returns false when fn does, or at a row past `num_rows`, not
// past the previous row, or with a mask of no values.
template <typename Fn>
bool ForEachRow(const proto::DeltaRows& t, size_t width, size_t num_rows, Fn fn) {
  const uint32_t all = (uint32_t{1} << width) - 1;
  uint64_t row = 0;
  for (int i = 0; i < t.rows_size(); ++i) {
    if (t.rows(i) >= num_rows || (i > 0 && t.rows(i) <= row)) return false;
    row = t.rows(i);
    if (!fn(static_cast<size_t>(row), all)) return false;
  }
  uint64_t next = 0;  // the row after the previous one
  for (uint32_t entry : t.sparse_rows()) {
    row = next + (entry >> width);
    const uint32_t mask = entry & all;
    if (row >= num_rows || mask == 0 || !fn(static_cast<size_t>(row), mask)) return false;
    next = row + 1;
  }
  return true;
}

// A delta table's values as one of the three fields (DeltaRows.values, values_f32, steps_f32).
size_t ValueCount(const proto::DeltaRows& t) {
  return static_cast<size_t>(t.values_size()) + t.values_f32_size() + t.steps_f32_size();
}

// How many of the three value fields hold values: a delta table may use one.
int ValueFields(const proto::DeltaRows& t) {
  return (t.values_size() != 0) + (t.values_f32_size() != 0) + (t.steps_f32_size() != 0);
}

// steps_f32: the float32 bit patterns' difference, modulo 2^32 (proto/mndq.proto).
int32_t StepF32(double held, double now) {
  return static_cast<int32_t>(std::bit_cast<uint32_t>(ToFloat(now)) -
                              std::bit_cast<uint32_t>(ToFloat(held)));
}

double AfterStep(double held, int32_t step) {
  return std::bit_cast<float>(std::bit_cast<uint32_t>(ToFloat(held)) + static_cast<uint32_t>(step));
}

// fn(index, value) for each value a delta table that DecodeDelta accepted gives `values` (of
// `width` actions a row), in order: the value itself, or the held one after its step. Stops and
// returns false when fn does.
template <typename Fn>
bool ForEachValue(const proto::DeltaRows& t, const std::vector<double>& values, size_t width,
                  Fn fn) {
  int next = 0;  // the next value of the delta's
  return ForEachRow(t, width, values.size() / width, [&](size_t row, uint32_t mask) {
    for (size_t a = 0; a < width; ++a) {
      if ((mask >> a & 1) == 0) continue;
      const size_t at = row * width + a;
      const int i = next++;
      const double v = t.values_size() != 0       ? t.values(i)
                       : t.values_f32_size() != 0 ? t.values_f32(i)
                                                  : AfterStep(values[at], t.steps_f32(i));
      if (!fn(at, v)) return false;
    }
    return true;
  });
}

size_t Rows(const QTable& table) { return table.values().size() / table.actions(); }

bool Fail(DropReason* reason, DropReason why) {
  *reason = why;
  return false;
}

}  // namespace

size_t DeltaEncoder::TotalRows(const AgentTables& tables) {
  size_t n = 0;
  for (const QTable* t : Tables(tables)) n += Rows(*t);
  return n;
}

void DeltaEncoder::Keyframe(const AgentTables& tables) {
  const auto from = Tables(tables);
  const auto to = Tables(&base_);
  for (int i = 0; i < kNumDeltaTables; ++i) {
    std::vector<double>& b = to[i]->values();
    b = from[i]->values();
    if (precision_ == ValuePrecision::kFloat32) {
      for (double& v : b) v = AsSent(v, precision_);
    }
  }
  has_base_ = true;
}

std::string DeltaEncoder::Encode(const AgentTables& tables, const SnapshotInfo& info, size_t* rows,
                                 DirtyStates* dirty, bool exact) {
  const double tolerance = exact ? 0 : tolerance_;
  // Values a tolerance kept out may differ from the base in rows no longer marked.
  if (exact && tolerance_ > 0 && dirty != nullptr) dirty->MarkAll();
  // The message of the previous delta, cleared: its arrays keep their capacity, so that a
  // delta of a big map (megabytes) allocates and page-faults nothing.
  proto::TableDelta& d = message_;
  d.Clear();
  SetSnapshotInfo(info, &d);
  d.set_base_version(info.version - 1);
  *rows = 0;
  const auto now = Tables(tables);
  const auto base = Tables(&base_);
  for (int i = 0; i < kNumDeltaTables; ++i) {
    const std::vector<double>& v = now[i]->values();
    std::vector<double>& b = base[i]->values();
    const size_t width = now[i]->actions();
    proto::DeltaRows* out = nullptr;
    size_t next_row = 0;  // the row after the last one sent
    auto consider = [&](size_t row) {
      const size_t at = row * width;
      const uint32_t moved = Moved(&v[at], &b[at], width, tolerance, precision_);
      if (moved == 0) return;
      if (out == nullptr) {
        out = d.add_tables();
        out->set_table(i);
      }
      out->add_sparse_rows(static_cast<uint32_t>(row - next_row) << width | moved);
      next_row = row + 1;
      for (size_t k = at; k < at + width; ++k) {
        if ((moved >> (k - at) & 1) == 0) continue;
        if (precision_ == ValuePrecision::kFloat32) {
          out->add_steps_f32(StepF32(b[k], v[k]));
        } else {
          out->add_values(v[k]);
        }
        b[k] = AsSent(v[k], precision_);
      }
      ++*rows;
    };
    if (i == 0 && dirty != nullptr && !dirty->all()) {
      // Rows ascend: states in order, and a state's tables (layers) are consecutive rows.
      const size_t per_state = now[0]->tables();
      dirty->Drain([&](int state) {
        for (size_t t = 0; t < per_state; ++t) consider(state * per_state + t);
      });
      continue;
    }
    if (i == 0 && dirty != nullptr) dirty->Clear();
    for (size_t row = 0; row * width < v.size(); ++row) consider(row);
  }
  return d.SerializeAsString();
}

bool DecodeDelta(const std::string& payload, const AgentTables& shape, proto::TableDelta* d,
                 SnapshotInfo* info, uint64_t* base_version, DropReason* reason) {
  if (payload.size() > kMaxPayloadBytes) return Fail(reason, DropReason::kDecode);
  if (!d->ParseFromString(payload)) return Fail(reason, DropReason::kDecode);
  if (d->schema() != kWireSchema) return Fail(reason, DropReason::kSchema);
  if (d->tables_size() > kNumDeltaTables || d->acks_size() > kMaxAcks) {
    return Fail(reason, DropReason::kDims);
  }
  const auto tables = Tables(shape);
  bool seen[kNumDeltaTables] = {};
  for (const proto::DeltaRows& t : d->tables()) {
    if (t.table() >= kNumDeltaTables || seen[t.table()]) return Fail(reason, DropReason::kDims);
    seen[t.table()] = true;
    const QTable& table = *tables[t.table()];
    const size_t rows = Rows(table);
    const size_t width = table.actions();
    if (ValueFields(t) > 1 || (t.rows_size() != 0 && t.sparse_rows_size() != 0)) {
      return Fail(reason, DropReason::kDims);
    }
    size_t values = 0;
    if (!ForEachRow(t, width, rows,
                    [&](size_t, uint32_t mask) {
                      values += static_cast<size_t>(std::popcount(mask));
                      return true;
                    }) ||
        ValueCount(t) != values) {
      return Fail(reason, DropReason::kDims);
    }
    for (double v : t.values()) {
      if (!std::isfinite(v)) return Fail(reason, DropReason::kNonFinite);
    }
    for (float v : t.values_f32()) {
      if (!std::isfinite(v)) return Fail(reason, DropReason::kNonFinite);
    }
  }
  if (d->base_version() >= d->version()) return Fail(reason, DropReason::kRange);
  if (!AcksFromProto(d->acks(), &info->acks)) return Fail(reason, DropReason::kRange);
  GetSnapshotInfo(*d, info);
  *base_version = d->base_version();
  return true;
}

bool ApplyDelta(const proto::TableDelta& d, AgentTables* tables) {
  const auto to = Tables(tables);
  // Steps give their values only with the tables they are applied to. One pass writes them
  // (one cache miss a row: a check before writing would take two), keeping what it overwrites
  // until the last value is known to be finite; a value that is not undoes what was written.
  thread_local std::vector<double> overwritten;
  overwritten.clear();
  size_t values = 0;
  for (const proto::DeltaRows& t : d.tables()) values += ValueCount(t);
  overwritten.reserve(values);  // before any value is written
  bool finite = true;
  for (const proto::DeltaRows& t : d.tables()) {
    std::vector<double>& values = to[t.table()]->values();
    finite = ForEachValue(t, values, to[t.table()]->actions(), [&](size_t at, double v) {
      if (!std::isfinite(v)) return false;
      overwritten.push_back(values[at]);
      values[at] = v;
      return true;
    });
    if (!finite) break;
  }
  if (!finite) {
    // The same walk, in the same order, as far as it wrote.
    size_t next = 0;
    for (const proto::DeltaRows& t : d.tables()) {
      std::vector<double>& values = to[t.table()]->values();
      if (!ForEachValue(t, values, to[t.table()]->actions(), [&](size_t at, double) {
            if (next == overwritten.size()) return false;
            values[at] = overwritten[next++];
            return true;
          })) {
        break;
      }
    }
  }
  // A delta holds at most the tables' values; what a large one needed is not kept.
  if (overwritten.capacity() > kKeptOverwritten) {
    overwritten.clear();
    overwritten.shrink_to_fit();
  }
  return finite;
}

std::string DescribeTraffic(const proto::TableTraffic& t) {
  const double sent = static_cast<double>(t.keyframe_bytes() + t.delta_bytes());
  return absl::StrFormat(
      "tables sent: %d keyframes (%.2f MB), %d deltas (%.2f MB, %d rows): %.1f%% of the bytes of "
      "full snapshots",
      t.keyframes(), t.keyframe_bytes() / 1e6, t.deltas(), t.delta_bytes() / 1e6, t.delta_rows(),
      t.full_bytes() > 0 ? 100 * sent / t.full_bytes() : 100.0);
}

}  // namespace mndq
