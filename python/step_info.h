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

// A lazy Info of `record`: a new reference, nullptr with the error set.
PyObject* NewStepInfo(const StepRecord& record);

}  // namespace mndq

#endif  // MNDQ_PYTHON_STEP_INFO_H_
