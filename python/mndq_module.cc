// _mndq: the C++ side of the Python module `mndq` (python/mndq/, docs/python.md). The grid world
// (one, and a vector of them stepped with the GIL released), maps, checkpoints and the greedy
// policy, all as the C++ tools have them: this file converts, it decides nothing of its own.
// The Python package adds the Gymnasium-style faces (spaces, render, read_run).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "common/agent/agent_tables.h"
#include "common/agent/model.h"
#include "common/agent/policy.h"
#include "common/agent/rewards.h"
#include "common/agent/risk_state.h"
#include "common/env/grid_world.h"
#include "common/env/map.h"
#include "common/env/params.h"
#include "common/run/proto_convert.h"
#include "common/run/run_setup.h"
#include "common/util/random.h"
#include "google/protobuf/util/json_util.h"
#include "learner/checkpoint.h"
#include "python/array_pool.h"
#include "python/step_info.h"

namespace py = pybind11;

namespace mndq {
namespace {

// The observation's fields, in order (mndq.OBS_FIELDS).
constexpr int kObsSize = 8;
constexpr const char* kObsFields[kObsSize] = {"cell", "x",    "y",  "collected",
                                              "risk", "seen", "dx", "dy"};

// A ValueError carrying the status's message; the flag-style "--alpha=1.5: ..." of
// ValidateParams reads "alpha=1.5: ..." in Python, where it is a keyword, not a flag.
[[noreturn]] void ThrowValueError(const absl::Status& status) {
  absl::string_view message = status.message();
  if (absl::StartsWith(message, "--")) message.remove_prefix(2);
  throw py::value_error(std::string(message));
}

// One keyword's value as a parameter of type T; a TypeError naming it otherwise.
template <typename T>
T ParamValue(py::handle value, const char* name) {
  // bool is an int in Python: refuse it for numbers, and numbers for bools.
  const bool is_bool = py::isinstance<py::bool_>(value) ||
                       std::string(py::str(py::type::of(value).attr("__name__"))) == "bool_";
  if constexpr (std::is_same_v<T, bool>) {
    if (is_bool) return value.cast<bool>();
  } else if (!is_bool) {
    try {
      return value.cast<T>();
    } catch (const py::cast_error&) {
    }
    if constexpr (std::is_same_v<T, int>) {
      if (py::isinstance<py::int_>(value)) {  // an int, but beyond 32 bits
        throw py::value_error(absl::StrCat(name, "=", std::string(py::repr(value)),
                                           ": must be an int in [-2^31, 2^31)"));
      }
    }
  }
  throw py::type_error(absl::StrCat(name, "=", std::string(py::repr(value)), ": must be ",
                                    std::is_same_v<T, bool>  ? "a bool"
                                    : std::is_same_v<T, int> ? "an int"
                                                             : "a number"));
}

// The task parameters from keyword arguments (any subset; the rest keep their defaults),
// checked and resolved for `map`. Unknown names: mndq/_params.py has already refused them.
Params ParamsFromDict(const py::dict& kwargs, const GridMap& map) {
  Params p;
  for (const auto& [key, value] : kwargs) {
    const std::string name = key.cast<std::string>();
    if (name == "patrolman") {
      if (!py::isinstance<py::str>(value))
        throw py::type_error("patrolman: must be \"learned\" or \"scripted\"");
      if (absl::Status s = ParsePatrolMode(value.cast<std::string>(), &p.patrolman); !s.ok())
        ThrowValueError(s);
      continue;
    }
#define MNDQ_SET_PARAM(type, param, ...)                        \
  if (name == #param) {                                         \
    p.param = ParamValue<MNDQ_PARAM_TYPE(type)>(value, #param); \
    continue;                                                   \
  }
    MNDQ_TASK_PARAMS(MNDQ_SET_PARAM)
#undef MNDQ_SET_PARAM
    throw py::type_error(absl::StrCat("unknown parameter '", name, "'"));
  }
  if (absl::Status s = ValidateParams(p); !s.ok()) ThrowValueError(s);
  return ResolveParams(p, map);
}

// The task parameters as the keywords GridWorld takes.
py::dict ParamsToDict(const Params& p) {
  py::dict d;
#define MNDQ_GET_PARAM(type, param, ...) d[#param] = p.param;
  MNDQ_TASK_PARAMS(MNDQ_GET_PARAM)
#undef MNDQ_GET_PARAM
  d["patrolman"] = PatrolModeName(p.patrolman);
  return d;
}

// (name, type, default, help) of every task parameter, and the patrolman's.
py::list ParameterTable() {
  py::list out;
#define MNDQ_PARAM_ROW(type, param, default_value, help, ...) \
  out.append(py::make_tuple(#param, #type, MNDQ_PARAM_TYPE(type){default_value}, help));
  MNDQ_TASK_PARAMS(MNDQ_PARAM_ROW)
#undef MNDQ_PARAM_ROW
  out.append(py::make_tuple("patrolman", "str", "learned",
                            "learned (greedy on its table Q_p) or scripted (tracks with p_track)"));
  return out;
}

py::tuple CellTuple(Cell c) { return py::make_tuple(c.x, c.y); }

// Copies the table `table` into `values`: an array of real numbers (ints convert) of `shape`
// (or, with flat_too, the same values flat), every one finite; ValueError or TypeError naming
// `name` otherwise.
void CopyTable(const std::string& name, const py::handle& table,
               const std::vector<py::ssize_t>& shape, std::vector<double>& values,
               bool flat_too = false) {
  std::string want;
  py::ssize_t count = 1;
  for (py::ssize_t s : shape) {
    absl::StrAppend(&want, want.empty() ? "" : ", ", s);
    count *= s;
  }
  const py::array any = py::isinstance<py::array>(table) ? py::reinterpret_borrow<py::array>(table)
                                                         : py::array::ensure(table);
  const char kind = any ? any.dtype().kind() : '?';
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error(absl::StrCat(name, ": an array of numbers of shape (", want, "), not ",
                                      std::string(py::str(py::type::of(table).attr("__name__")))));
  }
  bool same = any.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t i = 0; same && i < shape.size(); ++i) same = any.shape(i) == shape[i];
  if (!same && !(flat_too && any.ndim() == 1 && any.shape(0) == count)) {
    throw py::value_error(absl::StrCat(name, ": must have shape (", want, ")",
                                       flat_too ? absl::StrCat(" or (", count, ",)") : "", ", not ",
                                       std::string(py::str(any.attr("shape")))));
  }
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Doubles a = Doubles::ensure(any);
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a.data()[i])) {
      throw py::value_error(
          absl::StrCat(name, ": value ", i, " is ", a.data()[i], ": must be finite"));
    }
  }
  values.assign(a.data(), a.data() + a.size());
}

// What a step or a reset reports, beside the observation (docs/python.md "info").
struct StepReport {
  StepEvents events;
  bool approached = false;
};

// The grid worlds of one map and parameters: the terrain, risk states and observer they share.
class WorldKit {
 public:
  WorldKit(const GridMap& map, const Params& resolved)
      : map_(map),
        params_(resolved),
        risk_states_(resolved.sensing_range, resolved.theta_bins),
        observer_(/*risk_enabled=*/true, risk_states_),
        terrain_(MakeTerrain(map_, params_)),
        patrol_values_(static_cast<size_t>(PatrolStates(resolved.observation_radius).count()) *
                           kNumPatrolBehaviours,
                       0.0) {}
  WorldKit(const WorldKit&) = delete;
  WorldKit& operator=(const WorldKit&) = delete;

  const GridMap& map() const { return map_; }
  const Params& params() const { return params_; }
  const RiskStates& risk_states() const { return risk_states_; }
  const Observer& observer() const { return observer_; }
  const std::vector<double>& patrol_values() const { return patrol_values_; }
  int num_patrol_states() const { return PatrolStates(params_.observation_radius).count(); }

  GridWorld MakeWorld(uint64_t seed) const {
    GridWorld w(terrain_, params_, Rng(seed, 0, Stream::kEvaluationEnvironment));
    w.SetPatrolValues(patrol_values_);
    return w;
  }
  // Q_p as (patrol states, 2), or flat in that order; finite numbers.
  void SetPatrolValues(const py::object& values) {
    std::vector<double> q;
    CopyTable("patrol values", values,
              {static_cast<py::ssize_t>(num_patrol_states()), kNumPatrolBehaviours}, q,
              /*flat_too=*/true);
    patrol_values_ = std::move(q);
  }

  // The observation of `w` into out[kObsSize].
  Observation Observe(const GridWorld& w, int32_t* out) const {
    const Observation o = observer_.Observe(w);
    out[0] = o.cell;
    out[1] = o.at.x;
    out[2] = o.at.y;
    out[3] = static_cast<int32_t>(o.mask);
    out[4] = o.risk;
    out[5] = o.seen;
    out[6] = o.seen ? o.offset.dx : 0;
    out[7] = o.seen ? o.offset.dy : 0;
    return o;
  }
  double Reward(const StepEvents& e) const {
    return RewardsFor(e, params_, map_.NumTargets()).task;
  }

 private:
  GridMap map_;
  Params params_;
  RiskStates risk_states_;
  Observer observer_;
  std::shared_ptr<const Terrain> terrain_;
  std::vector<double> patrol_values_;
};

// A new array of T, `rows` long (columns 0) or (rows, columns): numpy's PyArray_NewFromDescr
// with the dtype made once (py::array_t's constructor also allocates shape and stride vectors).
// A new reference; nullptr with the error set. The makers of python/array_pool.h's pools.
template <typename T>
PyObject* NewArray(Py_ssize_t rows, Py_ssize_t columns) {
  static PyObject* const descr = py::dtype::of<T>().release().ptr();  // kept forever
  auto& api = py::detail::npy_api::get();
  Py_intptr_t dims[2] = {rows, columns};
  Py_INCREF(descr);  // PyArray_NewFromDescr takes a reference
  return api.PyArray_NewFromDescr_(api.PyArray_Type_, descr, columns > 0 ? 2 : 1, dims, nullptr,
                                   nullptr, 0, nullptr);
}

uint64_t EntropySeed() {
  std::random_device rd;
  return (uint64_t{rd()} << 32) | rd();
}

// C-API helpers of the step paths, which set Python's error and return nullptr or false
// instead of throwing.
PyObject* SetError(PyObject* type, const char* message) {
  PyErr_SetString(type, message);
  return nullptr;
}

// The T of a pybind11 instance of T's class (or of a Python subclass); nullptr when none was
// made (Cls.__new__(Cls) without __init__). An instance pybind11 made for a reference it
// returned (GridWorld.map) holds the T but no holder: the value is what tells.
template <typename T>
T* InstanceOf(PyObject* self) {
  return reinterpret_cast<py::detail::instance*>(self)->get_value_and_holder().value_ptr<T>();
}

// `self`'s T, or a TypeError when `self` is not of T's class (a binding called through the
// type, mndq._mndq._GridWorld.map.fget(object()), takes any object as a handle) or none was
// made (see InstanceOf).
template <typename T>
T& Made(py::handle self) {
  if (!py::isinstance<T>(self)) {
    throw py::type_error(std::string(Py_TYPE(self.ptr())->tp_name) + ": not an mndq object of " +
                         py::detail::get_type_info(typeid(T))->type->tp_name);
  }
  T* t = InstanceOf<T>(self.ptr());
  if (t == nullptr) {
    throw py::type_error(std::string(Py_TYPE(self.ptr())->tp_name) + ": made without __init__");
  }
  return *t;
}

// A binding of T's method `f` that takes `self` as a handle and checks it (Made): pybind11's
// own would make the T of an object never made from unconstructed memory when called through
// the type (mndq._mndq._VectorEnv.num_envs.fget(VectorEnv.__new__(VectorEnv))), past the
// RefuseUnmade guard of attribute lookups. Every binding of a class of ours is one of these,
// OnMade's, or takes a handle and calls Made itself.
template <typename T, typename R, typename... A>
auto Checked(R (T::*f)(A...)) {
  return [f](py::handle self, A... a) -> R { return (Made<T>(self).*f)(std::forward<A>(a)...); };
}
template <typename T, typename R, typename... A>
auto Checked(R (T::*f)(A...) const) {
  return [f](py::handle self, A... a) -> R { return (Made<T>(self).*f)(std::forward<A>(a)...); };
}

// The same for a lambda whose first parameter is `const T&`.
template <typename T, typename F, typename R, typename... A>
auto OnMadeOf(F f, R (F::*)(const T&, A...) const) {
  return [f](py::handle self, A... a) -> R { return f(Made<T>(self), std::forward<A>(a)...); };
}
template <typename T, typename F>
auto OnMade(F f) {
  return OnMadeOf<T>(f, &F::operator());
}

// The step method of _GridWorld and _VectorEnv, without pybind11's dispatch (several times the
// world's step, docs/performance.md "Python"): one argument, positionally or as T::kStepArg;
// T::Step returns a new reference or nullptr with the error set, or throws. The method
// descriptor has checked self's type.
template <typename T>
PyObject* StepEntry(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  const Py_ssize_t nkw = kwnames == nullptr ? 0 : PyTuple_GET_SIZE(kwnames);
  if (nargs + nkw != 1 ||
      (nkw == 1 && PyUnicode_CompareWithASCIIString(PyTuple_GET_ITEM(kwnames, 0), T::kStepArg))) {
    PyErr_Format(PyExc_TypeError, "step(%s): one argument, the %s", T::kStepArg, T::kStepArg);
    return nullptr;
  }
  T* t = InstanceOf<T>(self);
  if (t == nullptr) {  // made with __new__ and no __init__
    PyErr_Format(PyExc_TypeError, "%s: made without __init__", T::kPythonName);
    return nullptr;
  }
  try {
    return t->Step(args[0]);
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (const py::builtin_exception& e) {
    e.set_error();
  } catch (const std::exception& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
  }
  return nullptr;
}

// Adds StepEntry<T> to T's class as "step".
template <typename T>
void DefineStep(py::class_<T>& c, const char* doc) {
  static PyMethodDef def = {
      "step", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&StepEntry<T>)),
      METH_FASTCALL | METH_KEYWORDS, doc};
  c.attr("step") = py::reinterpret_steal<py::object>(
      PyDescr_NewMethod(reinterpret_cast<PyTypeObject*>(c.ptr()), &def));
}

// step()'s 5-tuple (obs, reward, terminated, truncated, info). The last one is reused when its
// caller has dropped it (unpacked: the usual loop), as CPython's zip reuses its result; the
// rewards, a few values a task, are kept as floats. ~30 ns of the ~300 a step costs from Python.
class ResultTuple {
 public:
  ResultTuple() = default;
  ResultTuple(const ResultTuple&) = delete;
  ResultTuple& operator=(const ResultTuple&) = delete;
  ~ResultTuple() {
    Clear();
    for (PyObject* f : floats_) Py_XDECREF(f);
  }

  // Takes the references of obs and info; a new reference, nullptr with the error set.
  PyObject* Make(PyObject* obs, double reward, bool terminated, bool truncated, PyObject* info) {
    PyObject* r = Float(reward);
    if (r == nullptr) {
      Py_DECREF(obs);
      Py_DECREF(info);
      return nullptr;
    }
    PyObject* items[5] = {obs, r, PyBool_FromLong(terminated), PyBool_FromLong(truncated), info};
    if (tuple_ != nullptr && Py_REFCNT(tuple_) == 1) {
      // Ours first, then every item set, then the old ones dropped: that can run any code (a
      // __del__, a weakref's callback), which may step again and must find the tuple held.
      PyObject* t = Py_NewRef(tuple_);
      PyObject* old[5];
      for (int i = 0; i < 5; ++i) {
        old[i] = PyTuple_GET_ITEM(t, i);
        PyTuple_SET_ITEM(t, i, items[i]);
      }
      // zip's care: the collector untracks a tuple of untracked items, as it may have been.
      if (!PyObject_GC_IsTracked(t)) PyObject_GC_Track(t);
      for (PyObject* o : old) Py_DECREF(o);
      return t;
    }
    PyObject* t = PyTuple_New(5);
    if (t == nullptr) {
      for (PyObject* item : items) Py_DECREF(item);
      return nullptr;
    }
    for (int i = 0; i < 5; ++i) PyTuple_SET_ITEM(t, i, items[i]);
    PyObject* old = tuple_;
    tuple_ = Py_NewRef(t);
    Py_XDECREF(old);
    return t;
  }

  // For the collector: the kept tuple holds the last info, which may hold anything.
  int Traverse(visitproc visit, void* arg) const {
    Py_VISIT(tuple_);
    return 0;
  }
  void Clear() { Py_CLEAR(tuple_); }

 private:
  // A new reference to `value` as a float, from the last few made.
  PyObject* Float(double value) {
    for (int i = 0; i < kFloats; ++i) {
      if (floats_[i] != nullptr && PyFloat_AS_DOUBLE(floats_[i]) == value &&
          std::signbit(PyFloat_AS_DOUBLE(floats_[i])) == std::signbit(value)) {
        return Py_NewRef(floats_[i]);
      }
    }
    PyObject* f = PyFloat_FromDouble(value);
    if (f == nullptr) return nullptr;
    Py_XDECREF(floats_[next_float_]);
    floats_[next_float_] = Py_NewRef(f);
    next_float_ = (next_float_ + 1) % kFloats;
    return f;
  }

  static constexpr int kFloats = 8;
  PyObject* tuple_ = nullptr;
  PyObject* floats_[kFloats] = {};
  int next_float_ = 0;
};

// mndq.GridWorld's C++ half.
class PyGridWorld {
 public:
  static constexpr const char* kStepArg = "action";
  static constexpr const char* kPythonName = "GridWorld";
  PyGridWorld(const GridMap& map, const py::dict& params)
      : kit_(std::make_unique<WorldKit>(map, ParamsFromDict(params, map))) {}

  py::tuple Reset(std::optional<uint64_t> seed) {
    if (seed || !world_) {
      world_.emplace(kit_->MakeWorld(seed ? *seed : EntropySeed()));
    } else {
      world_->SetPatrolValues(kit_->patrol_values());
    }
    world_->Reset();
    py::object obs = py::reinterpret_steal<py::object>(obs_pool_.Take());
    if (!obs) throw py::error_already_set();
    last_ = kit_->Observe(*world_, ArrayPool::Data<int32_t>(obs.ptr()));
    py::object info = py::reinterpret_steal<py::object>(NewInfo({}));
    if (!info) throw py::error_already_set();
    return py::make_tuple(obs, info);
  }

  // step(action) -> (obs, reward, terminated, truncated, info), with the C API: it is called
  // once a step from Python, where pybind11's dispatch alone would cost several times the
  // world's step (docs/performance.md "Python"). A new reference; nullptr with the error set.
  PyObject* Step(PyObject* action) {
    // What may run Python code (the action's __index__, the pool dropping an array with a
    // weak reference's callback) comes first: the world is checked after it, then stepped.
    const int n = kit_->params().NumActions();
    long a = -1;  // NOLINT(runtime/int): PyLong_AsLongAndOverflow's type
    int overflow = 0;
    if (PyBool_Check(action)) {  // an int to Python, not an action (action_space.contains)
      return SetError(PyExc_TypeError, "step(action): an int, not a bool");
    }
    if (PyLong_Check(action)) {
      a = PyLong_AsLongAndOverflow(action, &overflow);
    } else {  // numpy's integers and anything else with __index__
      PyObject* index = PyNumber_Index(action);
      if (index == nullptr) return nullptr;
      a = PyLong_AsLongAndOverflow(index, &overflow);
      Py_DECREF(index);
    }
    if (a == -1 && PyErr_Occurred()) return nullptr;
    if (overflow != 0 || a < 0 || a >= n) {
      PyObject* r = PyObject_Repr(action);
      if (r == nullptr) return nullptr;
      PyErr_Format(PyExc_ValueError, "action %U: must be in [0, %d)", r, n);
      Py_DECREF(r);
      return nullptr;
    }
    PyObject* obs = obs_pool_.Take();
    if (obs == nullptr) return nullptr;
    if (!world_ || world_->Done()) {
      Py_DECREF(obs);
      return !world_ ? SetError(PyExc_ValueError, "step() before reset(): call reset() first")
                     : SetError(PyExc_RuntimeError, "step() after the episode ended: call reset()");
    }
    StepReport r;
    r.events = world_->Step(static_cast<int>(a));
    const Observation next = kit_->Observe(*world_, ArrayPool::Data<int32_t>(obs));
    r.approached = Observer::Approached(last_, next);
    last_ = next;
    PyObject* info = NewInfo(r);
    if (info == nullptr) {
      Py_DECREF(obs);
      return nullptr;
    }
    return result_.Make(obs, kit_->Reward(r.events), r.events.success, r.events.timeout, info);
  }

  void SetPatrolValues(const py::object& q) {
    kit_->SetPatrolValues(q);
    if (world_) world_->SetPatrolValues(kit_->patrol_values());
  }
  const WorldKit& kit() const { return *kit_; }
  bool done() const { return world_ && world_->Done(); }
  // Where everything is, for render(): (robot, patrols, collected).
  py::tuple State() const {
    if (!world_) throw py::value_error("no state before reset()");
    return StateTuple();
  }

 private:
  py::tuple StateTuple() const {
    const GridMap& m = kit_->map();
    py::list patrols;
    for (int c : world_->patrols()) patrols.append(CellTuple(m.CellAt(c)));
    return py::make_tuple(CellTuple(m.CellAt(world_->robot())), patrols, world_->collected());
  }

  // The info of the step (or reset) just made: a lazy mndq.Info (python/step_info.h).
  PyObject* NewInfo(const StepReport& r) {
    const GridMap& m = kit_->map();
    StepRecord record;
    record.events = r.events;
    record.approached = r.approached;
    if (r.events.entered_target >= 0) record.target = m.target_letters[r.events.entered_target];
    record.steps = world_->steps();
    record.collected = world_->collected();
    record.robot = world_->robot_xy();
    const std::vector<int>& patrols = world_->patrols();
    record.num_patrols = static_cast<int>(patrols.size());
    for (int i = 0; i < record.num_patrols; ++i) record.patrols[i] = m.CellAt(patrols[i]);
    record.decision = world_->patrol_decision();
    return infos_.Take(record);
  }

  std::unique_ptr<WorldKit> kit_;
  std::optional<GridWorld> world_;
  Observation last_;
  ArrayPool obs_pool_{&NewArray<int32_t>, kObsSize};
  InfoPool infos_;
  ResultTuple result_;

 public:
  // For the collector (the _GridWorld type has GC support: the kept result and the pool hold
  // infos, which may hold anything once filled).
  int Traverse(visitproc visit, void* arg) const {
    const int rc = result_.Traverse(visit, arg);
    return rc != 0 ? rc : infos_.Traverse(visit, arg);
  }
  void Clear() {
    result_.Clear();
    infos_.Clear();
  }
};

// An instance whose C++ object was never made (Cls.__new__(Cls), no __init__) would have
// pybind11 run its methods on unconstructed memory (a crash): its attributes are refused, its
// dunders (__init__, __class__, ...) kept. For py::custom_type_setup.
template <typename T>
PyObject* GetAttrIfMade(PyObject* self, PyObject* name) {
  if (InstanceOf<T>(self) == nullptr) {
    const Py_ssize_t n = PyUnicode_Check(name) ? PyUnicode_GET_LENGTH(name) : 0;
    const bool dunder =
        n > 4 && PyUnicode_READ_CHAR(name, 0) == '_' && PyUnicode_READ_CHAR(name, 1) == '_' &&
        PyUnicode_READ_CHAR(name, n - 1) == '_' && PyUnicode_READ_CHAR(name, n - 2) == '_';
    if (!dunder) {
      PyErr_Format(PyExc_TypeError, "%s: made without __init__ (%R): make one with %s(...)",
                   Py_TYPE(self)->tp_name, name, Py_TYPE(self)->tp_name);
      return nullptr;
    }
  }
  return PyObject_GenericGetAttr(self, name);
}
template <typename T>
void RefuseUnmade(PyHeapTypeObject* heap_type) {
  heap_type->ht_type.tp_getattro = &GetAttrIfMade<T>;
}

// _GridWorld's GC support, for py::custom_type_setup (pybind11's own dealloc does not untrack).
// No RefuseUnmade guard: a type with its own tp_getattro keeps CPython (3.11) from specialising
// the `env.step` lookup of a loop, ~350 of the ~2,000 instructions of a step from Python
// (docs/performance.md "Python"). Each of its bindings checks `self` instead (Made, StepEntry).
void GridWorldTypeSetup(PyHeapTypeObject* heap_type) {
  PyTypeObject* type = &heap_type->ht_type;
  type->tp_flags |= Py_TPFLAGS_HAVE_GC;
  type->tp_traverse = [](PyObject* self, visitproc visit, void* arg) {
    Py_VISIT(Py_TYPE(self));
    const PyGridWorld* w = InstanceOf<PyGridWorld>(self);
    return w == nullptr ? 0 : w->Traverse(visit, arg);
  };
  type->tp_clear = [](PyObject* self) {
    if (PyGridWorld* w = InstanceOf<PyGridWorld>(self)) w->Clear();
    return 0;
  };
  type->tp_dealloc = [](PyObject* self) {
    PyObject_GC_UnTrack(self);
    py::detail::pybind11_object_dealloc(self);
  };
}

// Holds `busy` for one call; a RuntimeError when another thread holds it.
class Exclusive {
 public:
  explicit Exclusive(std::atomic<bool>& busy) : busy_(busy) {
    if (busy_.exchange(true)) {
      throw std::runtime_error(
          "VectorEnv: used by two threads at once (another call on it is running)");
    }
  }
  ~Exclusive() { busy_ = false; }
  Exclusive(const Exclusive&) = delete;
  Exclusive& operator=(const Exclusive&) = delete;

 private:
  std::atomic<bool>& busy_;
};

constexpr int kMaxEnvs = 1 << 16;

// mndq.VectorEnv's C++ half: num_envs worlds stepped in one call, next-step auto-reset.
class PyVectorEnv {
 public:
  static constexpr const char* kStepArg = "actions";
  static constexpr const char* kPythonName = "VectorEnv";
  PyVectorEnv(const GridMap& map, int64_t num_envs, const py::dict& params) {
    // Each world holds its own search scratch and patrolman table (several kB, more on maps
    // with a large r_o): 65,536 of them take about 1 GB.
    if (num_envs < 1 || num_envs > kMaxEnvs) {
      throw py::value_error(
          absl::StrCat("num_envs=", num_envs, ": must be in [1, ", kMaxEnvs, "]"));
    }
    kit_ = std::make_unique<WorldKit>(map, ParamsFromDict(params, map));
    num_envs_ = static_cast<int>(num_envs);
    pools_ = std::make_unique<Pools>(num_envs_);
  }

  int num_envs() const { return num_envs_; }
  const WorldKit& kit() const { return *kit_; }

  py::tuple Reset(std::optional<uint64_t> seed) {
    const Exclusive exclusive(busy_);
    if (seed || worlds_.empty()) {
      const uint64_t base = seed ? *seed : EntropySeed();
      worlds_.clear();
      worlds_.reserve(num_envs_);
      for (int i = 0; i < num_envs_; ++i) worlds_.push_back(kit_->MakeWorld(base + i));
      last_.assign(num_envs_, Observation{});
    }
    py::array_t<int32_t> obs({num_envs_, kObsSize});
    py::array_t<int32_t> steps(num_envs_);
    int32_t* o = obs.mutable_data();
    for (int i = 0; i < num_envs_; ++i) {
      worlds_[i].SetPatrolValues(kit_->patrol_values());
      worlds_[i].Reset();
      last_[i] = kit_->Observe(worlds_[i], o + i * kObsSize);
      steps.mutable_data()[i] = 0;
    }
    py::dict info;
    info["steps"] = steps;
    return py::make_tuple(obs, info);
  }

  // step(actions) -> (obs, reward, terminated, truncated, info), with the C API as GridWorld's
  // (StepEntry is its entry). A new reference; nullptr with the error set, or a C++
  // exception for the entry to turn into one.
  PyObject* Step(PyObject* actions) {
    const Exclusive exclusive(busy_);
    if (worlds_.empty())
      return SetError(PyExc_ValueError, "step() before reset(): call reset() first");
    ReadActions(actions);
    py::object arrays[kNumResults];
    for (int i = 0; i < kNumResults; ++i) {
      arrays[i] = py::reinterpret_steal<py::object>(pools_->of[i].Take());
      if (!arrays[i]) return nullptr;
    }
    const Outputs out{
        ArrayPool::Data<int32_t>(arrays[0].ptr()), ArrayPool::Data<double>(arrays[1].ptr()),
        ArrayPool::Data<bool>(arrays[2].ptr()),    ArrayPool::Data<bool>(arrays[3].ptr()),
        ArrayPool::Data<uint8_t>(arrays[4].ptr()), ArrayPool::Data<int8_t>(arrays[5].ptr()),
        ArrayPool::Data<int32_t>(arrays[6].ptr())};
    Py_BEGIN_ALLOW_THREADS;
    StepAll(actions_.data(), out);
    Py_END_ALLOW_THREADS;
    static PyObject* const keys[3] = {PyUnicode_InternFromString("events"),
                                      PyUnicode_InternFromString("target"),
                                      PyUnicode_InternFromString("steps")};  // kept forever
    PyObject* info = PyDict_New();
    if (info == nullptr) return nullptr;
    for (int k = 0; k < 3; ++k) {
      if (keys[k] == nullptr || PyDict_SetItem(info, keys[k], arrays[4 + k].ptr()) != 0) {
        Py_DECREF(info);
        return nullptr;
      }
    }
    PyObject* t = PyTuple_New(5);
    if (t == nullptr) {
      Py_DECREF(info);
      return nullptr;
    }
    for (int i = 0; i < 4; ++i) PyTuple_SET_ITEM(t, i, arrays[i].release().ptr());
    PyTuple_SET_ITEM(t, 4, info);
    return t;
  }

  // `steps` steps of every world with uniformly random actions, in C++ alone (no arrays to or
  // from Python): the wall seconds, for tools/python_bench.py's split of the cost.
  double BenchSteps(int steps, uint64_t seed) {
    const Exclusive exclusive(busy_);
    if (worlds_.empty()) throw py::value_error("_bench_steps() before reset()");
    std::vector<int32_t> o(static_cast<size_t>(num_envs_) * kObsSize), st(num_envs_);
    std::vector<double> rw(num_envs_);
    std::vector<uint8_t> term(num_envs_), trunc(num_envs_), ev(num_envs_);
    std::vector<int8_t> tg(num_envs_);
    std::vector<int64_t> a(num_envs_);
    Outputs out{o.data(),
                rw.data(),
                reinterpret_cast<bool*>(term.data()),
                reinterpret_cast<bool*>(trunc.data()),
                ev.data(),
                tg.data(),
                st.data()};
    Rng rng(seed, 0, Stream::kPolicy);
    const int n_actions = kit_->params().NumActions();
    py::gil_scoped_release release;
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) {
      for (int64_t& x : a) x = rng.UniformInt(n_actions);
      StepAll(a.data(), out);
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

 private:
  struct Outputs {
    int32_t* obs;
    double* reward;
    bool* terminated;
    bool* truncated;
    uint8_t* events;
    int8_t* target;
    int32_t* steps;
  };

  // One step of every world (without the GIL: touches no Python object).
  // The caller's actions into actions_, checked: a list (or any sequence) or an array of
  // integers, num_envs of them. Copied, then checked: another thread may write the caller's
  // array once the GIL is released, and the worlds must step on the actions that were checked.
  // Throws pybind11's errors.
  void ReadActions(PyObject* actions_obj) {
    auto& api = py::detail::npy_api::get();
    // numpy's own int64 dtype object, in the machine's byte order (a swapped one is another)
    static PyArray_Descr* const native_int64 =
        reinterpret_cast<PyArray_Descr*>(py::dtype::of<int64_t>().release().ptr());
    const auto* f = reinterpret_cast<const PyArrayObject_fields*>(actions_obj);
    if (Py_TYPE(actions_obj) == api.PyArray_Type_ && f->nd == 1 && f->dimensions[0] == num_envs_ &&
        f->descr == native_int64 && (f->flags & NPY_ARRAY_CARRAY_RO) == NPY_ARRAY_CARRAY_RO) {
      // numpy's default integers: read in place
      const auto* a = reinterpret_cast<const int64_t*>(f->data);
      actions_.assign(a, a + num_envs_);
    } else {
      const py::handle h(actions_obj);
      const py::array in = py::isinstance<py::array>(h) ? py::reinterpret_borrow<py::array>(h)
                                                        : py::array::ensure(h);
      if (!in) throw py::type_error("actions: an array of integers");
      const char kind = in.dtype().kind();
      if (kind != 'i' && kind != 'u') {
        throw py::type_error(absl::StrCat("actions: an array of integers, not of dtype ",
                                          std::string(py::str(in.dtype()))));
      }
      if (in.ndim() != 1 || in.shape(0) != num_envs_) {
        throw py::value_error(absl::StrCat("actions: must have shape (", num_envs_, ",), not ",
                                           std::string(py::str(in.attr("shape")))));
      }
      using Int64s = py::array_t<int64_t, py::array::c_style | py::array::forcecast>;
      const Int64s a = Int64s::ensure(in);
      if (!a) throw py::error_already_set();
      actions_.assign(a.data(), a.data() + num_envs_);
    }
    const int n_actions = kit_->params().NumActions();
    for (int i = 0; i < num_envs_; ++i) {
      if (actions_[i] < 0 || actions_[i] >= n_actions) {
        throw py::value_error(
            absl::StrCat("actions[", i, "]=", actions_[i], ": must be in [0, ", n_actions, ")"));
      }
    }
  }

  // step()'s arrays, in the tuple's order then info's: obs, reward, terminated, truncated,
  // events, target, steps.
  static constexpr int kNumResults = 7;
  struct Pools {
    explicit Pools(Py_ssize_t n)
        : of{{&NewArray<int32_t>, n, kObsSize},
             {&NewArray<double>, n},
             {&NewArray<bool>, n},
             {&NewArray<bool>, n},
             {&NewArray<uint8_t>, n},
             {&NewArray<int8_t>, n},
             {&NewArray<int32_t>, n}} {}
    ArrayPool of[kNumResults];
  };

  void StepAll(const int64_t* a, const Outputs& out) {
    for (int i = 0; i < num_envs_; ++i) {
      GridWorld& w = worlds_[i];
      int32_t* o = out.obs + i * kObsSize;
      if (w.Done()) {  // ended in the previous step: this one resets it, its action unused
        w.SetPatrolValues(kit_->patrol_values());
        w.Reset();
        last_[i] = kit_->Observe(w, o);
        out.reward[i] = 0;
        out.terminated[i] = out.truncated[i] = false;
        out.events[i] = 0;
        out.target[i] = -1;
        out.steps[i] = 0;
        continue;
      }
      const StepEvents e = w.Step(static_cast<int>(a[i]));
      const Observation next = kit_->Observe(w, o);
      const bool approached = Observer::Approached(last_[i], next);
      last_[i] = next;
      out.reward[i] = kit_->Reward(e);
      out.terminated[i] = e.success;
      out.truncated[i] = e.timeout;
      out.events[i] = static_cast<uint8_t>(e.bump | e.caught << 1 | e.collected << 2 |
                                           e.entered_exit << 3 | approached << 4);
      out.target[i] = e.entered_target;
      out.steps[i] = w.steps();
    }
  }

 public:
  void SetPatrolValues(const py::object& q) {
    const Exclusive exclusive(busy_);
    kit_->SetPatrolValues(q);
    for (GridWorld& w : worlds_) w.SetPatrolValues(kit_->patrol_values());
  }

 private:
  std::unique_ptr<WorldKit> kit_;
  int num_envs_ = 0;
  // step() runs without the GIL: a second thread's call on the same VectorEnv meanwhile is
  // refused (RuntimeError), never run on the same worlds at once.
  std::atomic<bool> busy_{false};
  std::vector<GridWorld> worlds_;
  std::vector<int64_t> actions_;  // the last step's, copied from the caller's array
  std::vector<Observation> last_;
  std::unique_ptr<Pools> pools_;
};

// A numpy copy of `values` with `shape`.
py::array_t<double> ArrayOf(const std::vector<double>& values, std::vector<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

py::object CheckpointErrorType() {
  return py::module_::import("mndq._mndq").attr("CheckpointError");
}
[[noreturn]] void ThrowCheckpointError(const std::string& message) {
  PyErr_SetString(CheckpointErrorType().ptr(), message.c_str());
  throw py::error_already_set();
}

struct TableShapes {
  std::vector<py::ssize_t> main, risk, risk_by_behaviour, patrol;
  explicit TableShapes(const TableLayout& l)
      : main{l.NumStates(), l.NumTables(), l.num_actions},
        risk{l.num_risk_states, l.num_actions},
        risk_by_behaviour{l.num_risk_states, kNumPatrolBehaviours, l.num_actions},
        patrol{l.num_patrol_states, kNumPatrolBehaviours} {}
};

py::dict LayoutDict(const TableLayout& l, const GridMap& map) {
  py::dict d;
  d["layered"] = l.layered;
  d["risk"] = l.risk;
  d["num_cells"] = l.num_cells;
  d["num_targets"] = l.num_targets;
  d["num_actions"] = l.num_actions;
  d["num_states"] = l.NumStates();
  d["num_layers"] = l.NumTables();
  d["num_risk_states"] = l.num_risk_states;
  d["num_patrol_states"] = l.num_patrol_states;
  py::list names;
  if (l.layered) {
    for (char c : map.target_letters) names.append(std::string(1, c));
    names.append("exit");
  } else {
    names.append("flat");
  }
  d["layer_names"] = names;
  return d;
}

// The Dyna model, one row per observed (S, S_e, A), in the model's order.
py::dict ModelDict(const Model& model) {
  const char* names[7] = {"state",     "risk",      "action",        "layer",
                          "next_cell", "next_risk", "entered_target"};
  const char* flag_names[7] = {"bump",    "caught",  "collected", "exit",
                               "success", "timeout", "approached"};
  std::vector<int32_t> cols[7];
  std::vector<uint8_t> flags[7];
  std::vector<uint32_t> masks;
  for (const Model::Entry& e : model.entries()) {
    for (int a = 0; a < kNumActions; ++a) {
      const Model::Outcome* o = e.Find(a);
      if (o == nullptr) continue;
      const StepEvents& v = o->events;
      const int32_t row[7] = {model.KeyState(e.key), model.KeyRisk(e.key), a, e.layer, o->next_cell,
                              o->next_risk,          v.entered_target};
      const bool f[7] = {v.bump,    v.caught,  v.collected, v.entered_exit,
                         v.success, v.timeout, v.approached};
      for (int i = 0; i < 7; ++i) {
        cols[i].push_back(row[i]);
        flags[i].push_back(f[i]);
      }
      masks.push_back(o->next_mask);
    }
  }
  py::dict d;
  for (int i = 0; i < 7; ++i) d[names[i]] = py::array_t<int32_t>(cols[i].size(), cols[i].data());
  d["next_mask"] = py::array_t<uint32_t>(masks.size(), masks.data());
  for (int i = 0; i < 7; ++i) {
    py::array_t<bool> b(flags[i].size());
    std::copy(flags[i].begin(), flags[i].end(), b.mutable_data());
    d[flag_names[i]] = b;
  }
  return d;
}

// mndq.load_checkpoint's C++ half: everything as Python values, refusals as CheckpointError.
py::dict LoadCheckpoint(const std::string& path) {
  absl::StatusOr<proto::Checkpoint> c;
  {
    py::gil_scoped_release release;
    c = ReadCheckpointFile(path);
  }
  if (!c.ok()) ThrowCheckpointError(std::string(c.status().message()));
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::FromConfig(c->config());
  if (!setup.ok()) {
    ThrowCheckpointError(absl::StrCat(path, ": its configuration: ", setup.status().message()));
  }
  absl::StatusOr<CheckpointLearningState> state = DecodeLearningState(*c, (*setup)->layout());
  if (!state.ok()) ThrowCheckpointError(absl::StrCat(path, ": ", state.status().message()));
  const TableShapes shapes((*setup)->layout());
  py::dict tables;
  tables["main"] = ArrayOf(state->tables.main.values(), shapes.main);
  tables["risk"] = ArrayOf(state->tables.risk.values(), shapes.risk);
  tables["risk_by_behaviour"] =
      ArrayOf(state->tables.risk_by_behaviour.values(), shapes.risk_by_behaviour);
  tables["patrol"] = ArrayOf(state->tables.patrol.values(), shapes.patrol);

  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string config_json;
  (void)google::protobuf::util::MessageToJsonString(c->config(), &config_json, options);

  py::dict d;
  d["path"] = path;
  d["tables"] = tables;
  d["model"] = ModelDict(state->model);
  d["layout"] = LayoutDict((*setup)->layout(), (*setup)->map());
  d["config_json"] = config_json;
  d["config_bytes"] = py::bytes(c->config().SerializeAsString());
  d["map"] = (*setup)->map();
  d["params"] = ParamsToDict((*setup)->params());
  d["algo"] = c->config().algo();
  d["table_version"] = state->table_version;
  d["planning_updates"] = state->planning_updates;
  d["transitions_total"] = c->transitions_total();
  d["episodes_total"] =
      c->has_episodes_total() ? c->episodes_total() : static_cast<uint64_t>(c->episodes_size());
  d["run_id"] = c->run_id();
  d["epoch"] = c->epoch();
  d["written_unix_ns"] = c->written_unix_ns();
  return d;
}

// mndq.Policy's C++ half: the tables of a checkpoint and the policy of its algorithm.
class PyPolicy {
 public:
  PyPolicy(const py::bytes& config_bytes, const py::dict& tables, double epsilon)
      : epsilon_(CheckEpsilon(epsilon)) {
    proto::RunConfig config;
    if (!config.ParseFromString(std::string(config_bytes)))
      throw py::value_error("policy: the configuration is not a RunConfig");
    absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::FromConfig(config);
    if (!setup.ok()) ThrowValueError(setup.status());
    setup_ = std::move(*setup);
    tables_.emplace(setup_->layout());
    const TableShapes shapes(setup_->layout());
    for (const char* name : {"main", "risk", "risk_by_behaviour", "patrol"}) {
      if (!tables.contains(name))
        throw py::value_error(absl::StrCat("tables: no \"", name, "\" table"));
    }
    CopyTable("tables[\"main\"]", tables["main"], shapes.main, tables_->main.values());
    CopyTable("tables[\"risk\"]", tables["risk"], shapes.risk, tables_->risk.values());
    CopyTable("tables[\"risk_by_behaviour\"]", tables["risk_by_behaviour"],
              shapes.risk_by_behaviour, tables_->risk_by_behaviour.values());
    CopyTable("tables[\"patrol\"]", tables["patrol"], shapes.patrol, tables_->patrol.values());
    Reset(std::nullopt);
  }

  // A new stream with a seed; without, the stream goes on (one from entropy at first).
  void Reset(std::optional<uint64_t> seed) {
    if (seed || !rng_) rng_.emplace(seed ? *seed : EntropySeed(), 0, Stream::kEvaluationPolicy);
    layer_ = -1;
  }

  // An observation of a GridWorld of the checkpoint's map: its fields in range and agreeing
  // with each other (x, y the cell's; the risk state the offset's), else a ValueError.
  int Act(const py::object& obs_in) {
    const py::array any = py::isinstance<py::array>(obs_in)
                              ? py::reinterpret_borrow<py::array>(obs_in)
                              : py::array::ensure(obs_in);
    const char kind = any ? any.dtype().kind() : '?';
    if (kind != 'i' && kind != 'u')
      throw py::type_error("obs: an array of integers (GridWorld's observation)");
    if (any.ndim() != 1 || any.shape(0) != kObsSize)
      throw py::value_error(absl::StrCat("obs: must have shape (", kObsSize, ",)"));
    const auto obs = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(any);
    const int64_t* v = obs.data();
    const TableLayout& l = setup_->layout();
    const GridMap& m = setup_->map();
    const int d_max = setup_->params().sensing_range;
    auto field = [&](int i, int64_t lo, int64_t hi) {
      if (v[i] < lo || v[i] >= hi) {
        throw py::value_error(absl::StrCat("obs[", i, "] (", kObsFields[i], ")=", v[i],
                                           ": must be in [", lo, ", ", hi,
                                           ") on this checkpoint's map"));
      }
      return static_cast<int>(v[i]);
    };
    auto agree = [&](bool ok, const char* what) {
      if (!ok)
        throw py::value_error(absl::StrCat("obs: ", what,
                                           " (not a GridWorld observation "
                                           "of this checkpoint's map)"));
    };
    Observation o;
    o.cell = field(0, 0, l.num_cells);
    agree(v[1] == o.cell % m.width && v[2] == o.cell / m.width, "x, y are not the cell's");
    o.mask = static_cast<uint32_t>(field(3, 0, int64_t{1} << l.num_targets));
    const bool seen = field(5, 0, 2) != 0;
    const int dx = field(6, -d_max, d_max + 1), dy = field(7, -d_max, d_max + 1);
    const int risk = field(4, 0, setup_->risk_states().count());
    if (seen) {
      agree(std::abs(dx) + std::abs(dy) <= d_max, "the offset is beyond the sensing range");
      agree(risk == setup_->risk_states().Encode(dx, dy), "the risk state is not the offset's");
    } else {
      agree(risk == 0 && dx == 0 && dy == 0, "risk, dx, dy must be 0 when nothing is seen");
    }
    if (setup_->variant().risk) {  // as Observer with risk monitoring, else nothing seen
      o.seen = seen;
      o.risk = risk;
      o.offset = {dx, dy};
    }
    const bool layer_done =
        layer_ < 0 || (l.layered && layer_ != l.ExitLayer() && (o.mask >> layer_ & 1u));
    if (layer_done) layer_ = setup_->policy().ChooseLayer(*tables_, o.cell, o.mask, *rng_);
    return setup_->policy().Act(*tables_, o, layer_, epsilon_, *rng_, &tally_);
  }

  py::dict Evaluate(int64_t episodes, uint64_t seed) const {
    if (episodes < 1 || episodes > (int64_t{1} << 30))
      throw py::value_error(absl::StrCat("episodes=", episodes, ": must be in [1, 2^30]"));
    EvalResult r;
    {
      py::gil_scoped_release release;
      r = setup_->Evaluate(*tables_, seed, static_cast<int>(episodes), nullptr);
    }
    py::dict d;
    d["episodes"] = r.episodes;
    d["success_rate"] = r.success_rate;
    d["mean_collisions"] = r.mean_collisions;
    d["mean_steps"] = r.mean_steps;
    d["mean_reward"] = r.mean_reward;
    // eval.json's names (proto EvalSummary).
    d["games"] = r.game.games;
    d["games_mixed"] = r.game.mixed;
    d["games_same_action"] = r.game.same_action;
    d["games_avoid"] = r.game.avoid;
    return d;
  }

  int layer() const { return layer_; }
  double epsilon() const { return epsilon_; }
  void set_epsilon(double e) { epsilon_ = CheckEpsilon(e); }
  const RunSetup& setup() const { return *setup_; }
  py::array_t<double> patrol_values() const {
    return ArrayOf(tables_->patrol.values(),
                   {static_cast<py::ssize_t>(tables_->patrol.values().size())});
  }

 private:
  static double CheckEpsilon(double e) {
    if (!(e >= 0 && e <= 1)) throw py::value_error("epsilon: must be in [0, 1]");
    return e;
  }

  std::unique_ptr<RunSetup> setup_;
  std::optional<AgentTables> tables_;
  std::optional<Rng> rng_;
  double epsilon_;
  int layer_ = -1;
  GameTally tally_;
};

GridMap ParseMapOrThrow(const std::string& text, const std::string& source) {
  absl::StatusOr<GridMap> m = ParseMap(text, source);
  if (!m.ok()) ThrowValueError(m.status());
  return *std::move(m);
}

GridMap LoadMapOrThrow(const std::string& path) {
  absl::StatusOr<GridMap> m = LoadMapFile(path);
  if (!m.ok()) ThrowValueError(m.status());
  return *std::move(m);
}

// What GridWorld and VectorEnv share: reset, the patrolman's table, the map and its sizes.
template <typename World>
void DefineWorldFace(py::class_<World>& c) {
  // Through `self` as a handle, not World&: reached on an object never made (by the type,
  // mndq.GridWorld.reset(obj), super().reset in env.py, or on a GridWorld, which has no
  // RefuseUnmade guard), pybind11 would make the World& from unconstructed memory.
  c.def(
       "reset",
       [](py::handle self, std::optional<uint64_t> seed) { return Made<World>(self).Reset(seed); },
       py::arg("seed") = py::none())
      .def(
          "set_patrol_values",
          [](py::handle self, const py::object& q) { Made<World>(self).SetPatrolValues(q); },
          py::arg("q"))
      .def_property_readonly("map", [](py::handle self) { return Made<World>(self).kit().map(); })
      .def_property_readonly(
          "params", [](py::handle self) { return ParamsToDict(Made<World>(self).kit().params()); })
      .def_property_readonly(
          "num_risk_states",
          [](py::handle self) { return Made<World>(self).kit().risk_states().count(); })
      .def_property_readonly("num_patrol_states", [](py::handle self) {
        return Made<World>(self).kit().num_patrol_states();
      });
}

}  // namespace
}  // namespace mndq

PYBIND11_MODULE(_mndq, m) {
  using namespace mndq;  // NOLINT: the module's body names the project's types
  m.doc() = "The C++ side of mndq (docs/python.md); import mndq, not this.";
  if (!AddStepInfoType(m.ptr())) throw py::error_already_set();
  // CheckpointError: a ValueError, so `except ValueError` catches a refused file too.
  py::object checkpoint_error = py::reinterpret_steal<py::object>(
      PyErr_NewException("mndq._mndq.CheckpointError", PyExc_ValueError, nullptr));
  m.attr("CheckpointError") = checkpoint_error;

  py::list fields;
  for (const char* f : kObsFields) fields.append(f);
  m.attr("OBS_FIELDS") = py::tuple(fields);
  m.attr("ACTION_NAMES") = std::string(kActionNames, kNumActions);
  m.attr("MAX_MAP_CELLS") = kMaxMapCells;
  m.def("parameter_table", &ParameterTable);

  py::class_<GridMap>(m, "Map",
                      "A parsed map (common/env/map.h): load_map(path) or parse_map(text).",
                      py::custom_type_setup(&RefuseUnmade<GridMap>))
      .def_property_readonly("width", OnMade<GridMap>([](const GridMap& g) { return g.width; }))
      .def_property_readonly("height", OnMade<GridMap>([](const GridMap& g) { return g.height; }))
      .def_property_readonly("source", OnMade<GridMap>([](const GridMap& g) { return g.source; }))
      .def_property_readonly("obstacles", OnMade<GridMap>([](const GridMap& g) {
                               py::array_t<bool> a({g.height, g.width});
                               std::copy(g.obstacle.begin(), g.obstacle.end(), a.mutable_data());
                               return a;
                             }))
      .def_property_readonly(
          "robot_start", OnMade<GridMap>([](const GridMap& g) { return CellTuple(g.robot_start); }))
      .def_property_readonly("exit",
                             OnMade<GridMap>([](const GridMap& g) { return CellTuple(g.exit); }))
      .def_property_readonly("patrol_starts", OnMade<GridMap>([](const GridMap& g) {
                               py::list l;
                               for (Cell c : g.patrol_starts) l.append(CellTuple(c));
                               return l;
                             }))
      .def_property_readonly("targets", OnMade<GridMap>([](const GridMap& g) {
                               py::list l;
                               for (Cell c : g.targets) l.append(CellTuple(c));
                               return l;
                             }))
      .def_property_readonly("target_letters", OnMade<GridMap>([](const GridMap& g) {
                               return std::string(g.target_letters.begin(), g.target_letters.end());
                             }))
      .def("render",
           OnMade<GridMap>([](const GridMap& g, std::pair<int, int> robot,
                              std::vector<std::pair<int, int>> patrols, uint32_t collected) {
             std::vector<Cell> p;
             for (auto [x, y] : patrols) p.push_back({x, y});
             return RenderMap(g, {robot.first, robot.second}, p, collected);
           }))
      .def("__repr__", [](py::handle self) {  // a slot: not behind RefuseUnmade
        const GridMap* g = InstanceOf<GridMap>(self.ptr());
        return g == nullptr ? std::string("<mndq.Map, made without a map>")
                            : "<mndq.Map " + DescribeMap(*g) + ">";
      });
  m.def("parse_map", &ParseMapOrThrow, py::arg("text"), py::arg("source") = "<text>");
  m.def("load_map", &LoadMapOrThrow, py::arg("path"));

  py::class_<PyGridWorld> world(m, "_GridWorld", py::custom_type_setup(&GridWorldTypeSetup));
  DefineStep(world, "step(action) -> (obs, reward, terminated, truncated, info)");
  world.def(py::init<const GridMap&, const py::dict&>())
      .def("_state", [](py::handle self) { return Made<PyGridWorld>(self).State(); })
      .def_property_readonly("_done",
                             [](py::handle self) { return Made<PyGridWorld>(self).done(); });
  DefineWorldFace(world);

  py::class_<PyVectorEnv> vector(m, "_VectorEnv",
                                 py::custom_type_setup(&RefuseUnmade<PyVectorEnv>));
  vector.def(py::init<const GridMap&, int64_t, const py::dict&>())
      .def("_bench_steps", Checked(&PyVectorEnv::BenchSteps), py::arg("steps"), py::arg("seed") = 1)
      .def_property_readonly("num_envs", Checked(&PyVectorEnv::num_envs));
  DefineStep(vector, "step(actions) -> (obs, reward, terminated, truncated, info), arrays");
  DefineWorldFace(vector);

  m.def("_load_checkpoint", &LoadCheckpoint, py::arg("path"));

  py::class_<PyPolicy>(m, "_Policy", py::custom_type_setup(&RefuseUnmade<PyPolicy>))
      .def(py::init<const py::bytes&, const py::dict&, double>())
      .def("reset", Checked(&PyPolicy::Reset), py::arg("seed") = py::none())
      .def("act", Checked(&PyPolicy::Act), py::arg("obs"))
      .def("evaluate", Checked(&PyPolicy::Evaluate), py::arg("episodes"), py::arg("seed"))
      .def_property_readonly("layer", Checked(&PyPolicy::layer))
      .def_property("epsilon", Checked(&PyPolicy::epsilon), Checked(&PyPolicy::set_epsilon))
      .def_property_readonly("_patrol_values", Checked(&PyPolicy::patrol_values));
}
