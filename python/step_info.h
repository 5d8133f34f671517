// mndq.Info: GridWorld's info dict (docs/python.md "info"), a dict subclass whose items are made
// only when it is first used. A step from Python costs ~300 ns in all; its info's 14 items and
// the tuples of the state cost ~550 ns more to build, for an RL loop that mostly never reads
// them. A lazy Info holds the step's values (StepRecord) and fills itself, as a dict, the first
// time anything looks at it: an item read or write, len, in, iteration, comparison, repr, copy,
// a method (keys, items, get, update, ...), dict(info), {**info}, pickle, json; an event read
// (info["caught"]) is answered from the record. Made by Python (mndq.Info(...)) it is a plain
// dict from the start; pickled or copied, a plain dict.
#ifndef MNDQ_PYTHON_STEP_INFO_H_
#define MNDQ_PYTHON_STEP_INFO_H_

#include <Python.h>

#include <cstdint>

#include "common/env/events.h"
#include "common/env/map.h"
#include "common/env/patrolman.h"

namespace mndq {

// What one step's (or reset's) info says, as plain values.
struct StepRecord {
  StepEvents events;
  bool approached = false;
  char target = 0;  // the letter of the target cell entered; 0: none
  int32_t steps = 0;
  uint32_t collected = 0;
  Cell robot;
  int num_patrols = 0;
  Cell patrols[kMaxPatrolmen];
  PatrolDecision decision;
};

// Readies the type and adds it to `module` as "Info"; false with Python's error set.
bool AddStepInfoType(PyObject* module);

// Lazy Infos of the steps of one world, each made once: Take(record) reuses one of its own that
// the caller has dropped (the pool's reference its only one) and that was never used (still
// lazy: its one item, steps, and the record), else makes a new one. An RL loop drops each info
// unread, so a step from Python allocates and releases no dict (its object and its keys table,
// ~10% of the instructions of GridWorld.step from Python; docs/performance.md "Python"), as
// ArrayPool does for the arrays. Only with the GIL held.
class InfoPool {
 public:
  InfoPool() = default;
  InfoPool(const InfoPool&) = delete;
  InfoPool& operator=(const InfoPool&) = delete;
  ~InfoPool() { Clear(); }

  // A lazy Info of `record`: a new reference, nullptr with the error set.
  PyObject* Take(const StepRecord& record);
  // For the collector of the pool's owner: an Info held elsewhere may have been filled and hold
  // anything, the owner among it.
  int Traverse(visitproc visit, void* arg) const;
  void Clear();

 private:
  // Infos a loop may hold at once: the last step's (in the kept result tuple and the loop's
  // variable), one more kept by the caller, and the one being made.
  static constexpr int kSlots = 4;
  PyObject* slots_[kSlots] = {};
  int next_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_PYTHON_STEP_INFO_H_
