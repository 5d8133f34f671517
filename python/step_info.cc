#include "python/step_info.h"

#include <algorithm>
#include <array>
#include <iterator>
#include <utility>
#include <vector>

namespace mndq {
namespace {

struct InfoObject {
  PyDictObject dict;  // the items, once filled
  bool lazy;          // record not yet in the items (tp_alloc zeroes it: Python's Infos are not)
  StepRecord record;
};

// The items' keys and the values shared by every Info, made once and kept (interned).
enum Key {
  kBump,
  kCaught,
  kCollected,
  kExit,
  kSuccess,
  kTimeout,
  kApproached,
  kTarget,
  kSteps,
  kState,
  kRobot,
  kPatrols,
  kPatrolDecision,
  kNumKeys
};
constexpr const char* kKeyNames[kNumKeys] = {
    "bump",   "caught", "collected", "exit",  "success", "timeout",        "approached",
    "target", "steps",  "state",     "robot", "patrols", "patrol_decision"};
PyObject* keys[kNumKeys];
PyObject* letters[26];
PyObject* behaviours[kNumPatrolBehaviours];
PyObject* no_args;  // ()

PyTypeObject info_type;  // zeroes, set by AddStepInfoType

bool IsLazy(PyObject* o) {
  return Py_IS_TYPE(o, &info_type) && reinterpret_cast<InfoObject*>(o)->lazy;
}

// d[key] = value, taking value's reference; false, the error set, if value is nullptr (its
// maker failed) or the set fails.
bool SetNew(PyObject* d, PyObject* key, PyObject* value) {
  if (value == nullptr) return false;
  const int rc = PyDict_SetItem(d, key, value);
  Py_DECREF(value);
  return rc == 0;
}
PyObject* Pair(Cell c) { return Py_BuildValue("(ii)", c.x, c.y); }

PyObject* Target(const StepRecord& r) {  // borrowed
  return r.target != 0 ? letters[r.target - 'a'] : Py_None;
}

PyObject* PatrolList(const StepRecord& r) {
  PyObject* list = PyList_New(r.num_patrols);
  if (list == nullptr) return nullptr;
  for (int i = 0; i < r.num_patrols; ++i) {
    PyObject* xy = Pair(r.patrols[i]);
    if (xy == nullptr) {
      Py_DECREF(list);
      return nullptr;
    }
    PyList_SET_ITEM(list, i, xy);
  }
  return list;
}

// The record as items of `self` (a no-op for an Info that is not lazy); false with the error set,
// the Info then still lazy (the items set again by the next try: they overwrite).
bool Fill(PyObject* self) {
  if (!IsLazy(self)) return true;
  auto* o = reinterpret_cast<InfoObject*>(self);
  const StepRecord& r = o->record;
  const StepEvents& e = r.events;
  const PatrolDecision& d = r.decision;
  PyObject* behaviour = d.behaviour == kNoBehaviour ? Py_None : behaviours[d.behaviour];
  PyObject* state = PyDict_New();  // whole before the info holds it
  if (state == nullptr || !(SetNew(state, keys[kRobot], Pair(r.robot)) &&
                            SetNew(state, keys[kPatrols], PatrolList(r)) &&
                            SetNew(state, keys[kCollected], PyLong_FromUnsignedLong(r.collected)) &&
                            SetNew(state, keys[kPatrolDecision],
                                   Py_BuildValue("(iOi)", d.state, behaviour, d.next_state)))) {
    Py_XDECREF(state);
    return false;
  }
  o->lazy = false;  // from here its own items, as a dict's
  const bool ok =   // steps is in already (NewStepInfo)
      SetNew(self, keys[kBump], PyBool_FromLong(e.bump)) &&
      SetNew(self, keys[kCaught], PyBool_FromLong(e.caught)) &&
      SetNew(self, keys[kCollected], PyBool_FromLong(e.collected)) &&
      SetNew(self, keys[kExit], PyBool_FromLong(e.entered_exit)) &&
      SetNew(self, keys[kSuccess], PyBool_FromLong(e.success)) &&
      SetNew(self, keys[kTimeout], PyBool_FromLong(e.timeout)) &&
      SetNew(self, keys[kApproached], PyBool_FromLong(r.approached)) &&
      SetNew(self, keys[kTarget], Py_NewRef(Target(r))) &&
      SetNew(self, keys[kState], Py_NewRef(state));
  Py_DECREF(state);
  if (!ok) o->lazy = true;
  return ok;
}

// The slots: fill, then dict's own.
PyObject* Repr(PyObject* self) { return Fill(self) ? PyDict_Type.tp_repr(self) : nullptr; }
PyObject* Iter(PyObject* self) { return Fill(self) ? PyDict_Type.tp_iter(self) : nullptr; }
Py_ssize_t Length(PyObject* self) {
  return Fill(self) ? PyDict_Type.tp_as_mapping->mp_length(self) : -1;
}
// An event read as info["caught"] (the key the interned literal of Python code) is answered
// from the record without filling: the event values are shared objects (True, False, None,
// the interned letters), the same whenever made, so nothing tells the two ways apart.
PyObject* Subscript(PyObject* self, PyObject* key) {
  if (IsLazy(self)) {
    const StepRecord& r = reinterpret_cast<InfoObject*>(self)->record;
    const StepEvents& e = r.events;
    if (key == keys[kBump]) return PyBool_FromLong(e.bump);
    if (key == keys[kCaught]) return PyBool_FromLong(e.caught);
    if (key == keys[kCollected]) return PyBool_FromLong(e.collected);
    if (key == keys[kExit]) return PyBool_FromLong(e.entered_exit);
    if (key == keys[kSuccess]) return PyBool_FromLong(e.success);
    if (key == keys[kTimeout]) return PyBool_FromLong(e.timeout);
    if (key == keys[kApproached]) return PyBool_FromLong(r.approached);
    if (key == keys[kTarget]) return Py_NewRef(Target(r));
  }
  return Fill(self) ? PyDict_Type.tp_as_mapping->mp_subscript(self, key) : nullptr;
}
int AssSubscript(PyObject* self, PyObject* key, PyObject* value) {
  return Fill(self) ? PyDict_Type.tp_as_mapping->mp_ass_subscript(self, key, value) : -1;
}
int Contains(PyObject* self, PyObject* key) {
  return Fill(self) ? PyDict_Type.tp_as_sequence->sq_contains(self, key) : -1;
}
// Either operand may be the Info.
PyObject* Compare(PyObject* a, PyObject* b, int op) {
  return Fill(a) && Fill(b) ? PyDict_Type.tp_richcompare(a, b, op) : nullptr;
}
PyObject* Or(PyObject* a, PyObject* b) {
  return Fill(a) && Fill(b) ? PyDict_Type.tp_as_number->nb_or(a, b) : nullptr;
}
PyObject* InplaceOr(PyObject* a, PyObject* b) {
  return Fill(a) && Fill(b) ? PyDict_Type.tp_as_number->nb_inplace_or(a, b) : nullptr;
}

int Init(PyObject* self, PyObject* args, PyObject* kwargs) {  // info.__init__(...) updates it
  return Fill(self) ? PyDict_Type.tp_init(self, args, kwargs) : -1;
}
// pickle (every protocol) and copy: a plain dict of the items, which loads without mndq.
PyObject* Reduce(PyObject* self, PyObject*) {
  if (!Fill(self)) return nullptr;
  PyObject* items = PyDict_Copy(self);
  return items == nullptr
             ? nullptr
             : Py_BuildValue("(O(N))", reinterpret_cast<PyObject*>(&PyDict_Type), items);
}

// dict's methods that read or write the items: fill, then call dict's with the same arguments.
constexpr const char* kMethods[] = {"keys",       "items", "values",       "get",
                                    "setdefault", "pop",   "popitem",      "update",
                                    "copy",       "clear", "__reversed__", "__sizeof__"};
constexpr int kNumMethods = sizeof(kMethods) / sizeof(kMethods[0]);
PyObject* dict_methods[kNumMethods];  // dict's method descriptors

template <int I>
PyObject* Forward(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  if (!Fill(self)) return nullptr;
  const Py_ssize_t n = PyVectorcall_NARGS(nargs);
  const Py_ssize_t total = n + (kwnames == nullptr ? 0 : PyTuple_GET_SIZE(kwnames));
  std::vector<PyObject*> stack(static_cast<size_t>(total) + 1);
  stack[0] = self;
  for (Py_ssize_t i = 0; i < total; ++i) stack[i + 1] = args[i];
  return PyObject_Vectorcall(dict_methods[I], stack.data(), n + 1, kwnames);
}

template <int... I>
constexpr auto MethodTable(std::integer_sequence<int, I...>) {
  return std::array<PyMethodDef, sizeof...(I) + 2>{
      PyMethodDef{kMethods[I],
                  reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&Forward<I>)),
                  METH_FASTCALL | METH_KEYWORDS, nullptr}...,
      PyMethodDef{"__reduce__", Reduce, METH_NOARGS, nullptr},
      PyMethodDef{nullptr, nullptr, 0, nullptr}};
}
auto methods = MethodTable(std::make_integer_sequence<int, kNumMethods>());

PyMappingMethods as_mapping = {Length, Subscript, AssSubscript};
PySequenceMethods as_sequence = {};
PyNumberMethods as_number = {};

}  // namespace

bool AddStepInfoType(PyObject* module) {
  for (int i = 0; i < kNumKeys; ++i) {
    if ((keys[i] = PyUnicode_InternFromString(kKeyNames[i])) == nullptr) return false;
  }
  for (int i = 0; i < 26; ++i) {
    const char letter[2] = {static_cast<char>('a' + i), 0};
    if ((letters[i] = PyUnicode_InternFromString(letter)) == nullptr) return false;
  }
  for (int b = 0; b < kNumPatrolBehaviours; ++b) {
    if ((behaviours[b] = PyUnicode_InternFromString(kPatrolBehaviourNames[b])) == nullptr)
      return false;
  }
  if ((no_args = PyTuple_New(0)) == nullptr) return false;
  for (int i = 0; i < kNumMethods; ++i) {
    dict_methods[i] = PyDict_GetItemString(PyDict_Type.tp_dict, kMethods[i]);  // borrowed
    if (dict_methods[i] == nullptr) {
      PyErr_Format(PyExc_SystemError, "dict has no method %s", kMethods[i]);
      return false;
    }
    Py_INCREF(dict_methods[i]);
    methods[i].ml_doc = reinterpret_cast<PyMethodDescrObject*>(dict_methods[i])->d_method->ml_doc;
  }
  as_sequence.sq_contains = Contains;
  as_number.nb_or = Or;
  as_number.nb_inplace_or = InplaceOr;
  Py_SET_REFCNT(&info_type, 1);  // static: never freed (PyType_Ready sets its type)
  info_type.tp_name = "mndq.Info";
  info_type.tp_basicsize = sizeof(InfoObject);
  info_type.tp_flags = Py_TPFLAGS_DEFAULT;  // dict's GC support is inherited
  info_type.tp_doc = PyDoc_STR(
      "GridWorld's info: a dict whose items are made when it is first used (docs/python.md)");
  info_type.tp_base = &PyDict_Type;
  info_type.tp_repr = Repr;
  info_type.tp_iter = Iter;
  info_type.tp_init = Init;
  info_type.tp_richcompare = Compare;
  info_type.tp_hash = PyObject_HashNotImplemented;
  info_type.tp_as_mapping = &as_mapping;
  info_type.tp_as_sequence = &as_sequence;
  info_type.tp_as_number = &as_number;
  info_type.tp_methods = methods.data();
  if (PyType_Ready(&info_type) < 0) return false;
  Py_INCREF(&info_type);
  if (PyModule_AddObject(module, "Info", reinterpret_cast<PyObject*>(&info_type)) < 0) {
    Py_DECREF(&info_type);
    return false;
  }
  return true;
}

namespace {
// `steps` as an int (a new reference): those below 2^16 made once each and kept (CPython keeps
// only -5..256), which saves an allocation and a release a step.
PyObject* StepCount(int32_t steps) {
  static PyObject* made[1 << 16];  // zeroes
  if (steps < 0 || steps >= (1 << 16)) return PyLong_FromLong(steps);
  if (made[steps] == nullptr) made[steps] = PyLong_FromLong(steps);
  return made[steps] == nullptr ? nullptr : Py_NewRef(made[steps]);
}

// A new lazy Info of `record`: a new reference, nullptr with the error set.
PyObject* NewStepInfo(const StepRecord& record) {
  PyObject* self = info_type.tp_new(&info_type, no_args, nullptr);
  if (self == nullptr) return nullptr;
  auto* o = reinterpret_cast<InfoObject*>(self);
  o->record = record;
  // One item made at once: C code that reads a dict's table without its methods and takes an
  // empty one as {} (json's encoder, for one) then asks the methods, which fill it.
  if (!SetNew(self, keys[kSteps], StepCount(record.steps))) {
    Py_DECREF(self);
    return nullptr;
  }
  o->lazy = true;
  return self;
}

// A lazy Info nobody else holds: nothing has seen it since it was made, so it can be made again.
// Its one item is still steps, an int (dict's own methods called by name, dict.__setitem__(info,
// ...), change the items and not the laziness: such an Info is released, not reused).
bool Reusable(PyObject* info) {
  if (Py_REFCNT(info) != 1 || !IsLazy(info) || PyDict_GET_SIZE(info) != 1) return false;
  Py_ssize_t pos = 0;
  PyObject *key, *value;
  return PyDict_Next(info, &pos, &key, &value) && key == keys[kSteps] && PyLong_CheckExact(value);
}

}  // namespace

PyObject* InfoPool::Take(const StepRecord& record) {
  PyObject* info = nullptr;
  // Infos to release, last (that may run any code, a step among it, which must find the pool
  // whole): the filled (or altered) ones their holders dropped (an info's items, the user's
  // objects among them, go when it is dropped, as a dict's would), and one a new info replaces.
  PyObject* released[kSlots + 1];
  int num_released = 0;
  for (PyObject*& slot : slots_) {
    if (slot == nullptr || Py_REFCNT(slot) != 1) continue;
    if (info == nullptr && Reusable(slot)) {
      info = Py_NewRef(slot);
    } else if (!Reusable(slot)) {
      released[num_released++] = std::exchange(slot, nullptr);
    }
  }
  if (info != nullptr) {  // its steps item replaced (an int: nothing runs), then the record
    if (SetNew(info, keys[kSteps], StepCount(record.steps))) {
      reinterpret_cast<InfoObject*>(info)->record = record;
    } else {
      Py_CLEAR(info);
    }
  } else if ((info = NewStepInfo(record)) != nullptr) {
    PyObject** slot = std::find(std::begin(slots_), std::end(slots_), nullptr);
    if (slot == std::end(slots_)) {
      slot = &slots_[next_];
      next_ = (next_ + 1) % kSlots;
      released[num_released++] = *slot;
    }
    *slot = Py_NewRef(info);
  }
  for (int i = 0; i < num_released; ++i) Py_DECREF(released[i]);
  return info;
}

int InfoPool::Traverse(visitproc visit, void* arg) const {
  for (PyObject* info : slots_) Py_VISIT(info);
  return 0;
}

void InfoPool::Clear() {
  for (PyObject*& info : slots_) Py_CLEAR(info);
}

}  // namespace mndq
