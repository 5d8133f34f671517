// Tables as deltas (DESIGN.md §8, proto/README.md "Messages"): between full snapshots
// (keyframes) the learner broadcasts only the rows of its tables that changed since its
// previous broadcast, and of each row only the values that changed (DeltaRows.sparse_rows; as
// float32, steps from the values the actors hold: steps_f32), as a TableDelta from version V-1
// to V. An actor applies a delta only to the tables of exactly its base version, so it never
// acts on a mix of versions; one that missed a delta (or joined late) keeps its tables until
// the next keyframe.
#ifndef MNDQ_COMMON_WIRE_TABLE_DELTA_H_
#define MNDQ_COMMON_WIRE_TABLE_DELTA_H_

#include <cstdint>
#include <string>

#include "common/agent/agent_tables.h"
#include "common/agent/dirty_states.h"
#include "common/wire/drop_reason.h"
#include "common/wire/wire.h"
#include "mndq.pb.h"

namespace mndq {

// The learner's side: the tables as last broadcast, to tell what changed since.
//
// With a tolerance t > 0 a value goes out only when it moved by more than t times its
// magnitude from what the actors hold (the base): the tables an actor holds at version V
// are then exactly the base of V, each value within a fraction t of the learner's of V, and
// equal to them at each keyframe. t = 0: every value that changed at all (as sent), so that
// the actors hold the learner's tables exactly, or rounded to float32 with kFloat32.
class DeltaEncoder {
 public:
  // With kFloat32 the base holds the values as the actors get them (rounded to float32), and
  // a row counts as changed when its rounded values changed.
  explicit DeltaEncoder(const TableLayout& layout, double tolerance = 0,
                        ValuePrecision precision = ValuePrecision::kFloat64)
      : base_(layout),
        total_rows_(TotalRows(base_)),
        tolerance_(tolerance),
        precision_(precision) {}

  // `tables` went out whole (a keyframe): the base of the next delta.
  void Keyframe(const AgentTables& tables);
  // Whether a keyframe (or a delta since one) was recorded.
  bool has_base() const { return has_base_; }
  // Whether a delta of `rows` rows saves enough over a keyframe to be sent instead: it holds
  // fewer than half of the tables' rows. Judged by the rows, not the bytes: the metadata both
  // carry (up to kMaxAcks acknowledgements, tens of kilobytes) says nothing of what a delta
  // saves, and would turn every broadcast of a small map into a keyframe.
  bool Saves(size_t rows) const { return 2 * rows < total_rows_; }
  // A TableDelta from the last broadcast (of version info.version - 1) to `tables`, which
  // become the base of the next; `rows` is set to the rows it holds. Needs has_base().
  // With `dirty`, only the main-table rows of its marked states are compared (the others
  // must not have changed since the base), and its marks are drained.
  //
  // `exact`: every value that changed at all, whatever the tolerance (and with a tolerance,
  // every row compared, since those it left out may have moved unmarked since): the delta that
  // goes out with a keyframe of its version, after which Keyframe() takes the tables as the
  // base. An actor that follows the deltas then holds exactly the keyframe's tables, as one that
  // takes the keyframe does, and the steps of the next delta are from the values both hold.
  std::string Encode(const AgentTables& tables, const SnapshotInfo& info, size_t* rows,
                     DirtyStates* dirty = nullptr, bool exact = false);

 private:
  static size_t TotalRows(const AgentTables& tables);

  AgentTables base_;
  proto::TableDelta message_;  // Encode's, kept for its arrays' capacity
  size_t total_rows_;          // of the tables a delta may carry
  double tolerance_;
  ValuePrecision precision_;
  bool has_base_ = false;
};

// Parses and checks a delta against tables of `shape`'s layout, touching no table: kDecode
// (not parsable, or above kMaxPayloadBytes), kSchema, kDims (a table unknown or named twice,
// both rows and sparse_rows, rows not ascending or past the table, a sparse row's mask 0,
// values not as many as the masks' bits or the rows times the row width, or in more than one
// of the value fields, more than kMaxAcks acks), kNonFinite (of the values; steps are checked
// by ApplyDelta), kRange (an ack's actor id, a base version not below the
// version). On success `info` holds the delta's metadata and `base_version` its base.
bool DecodeDelta(const std::string& payload, const AgentTables& shape, proto::TableDelta* delta,
                 SnapshotInfo* info, uint64_t* base_version, DropReason* reason);

// Writes a delta that DecodeDelta accepted for `tables`' layout into them. False, and nothing
// written, when a value it gives is not finite: its steps (DeltaRows.steps_f32) were not from
// these tables' values (a delta not of their version, or a hostile one).
[[nodiscard]] bool ApplyDelta(const proto::TableDelta& delta, AgentTables* tables);

// "tables sent: 3 keyframes (1.2 MB), 57 deltas (0.3 MB, 4100 rows): 7.5% of the bytes of full
// snapshots".
std::string DescribeTraffic(const proto::TableTraffic& sent);

}  // namespace mndq

#endif  // MNDQ_COMMON_WIRE_TABLE_DELTA_H_
