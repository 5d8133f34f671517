// GridWorld's observation arrays, numpy int32[n]. Take() returns one that nobody else holds: one
// of the pool's own that its caller has dropped (the pool's reference its only one, and the
// array as the pool made it: shape, strides, dtype, data, flags, no base, no weak reference),
// rewritten by the caller; else a new one. That saves numpy's allocation and release, ~100 ns
// of the ~300 ns a GridWorld.step costs from Python (docs/performance.md "Python"); CPython's
// zip and enumerate reuse their result tuples the same way. Only with the GIL held.
#ifndef MNDQ_PYTHON_OBS_POOL_H_
#define MNDQ_PYTHON_OBS_POOL_H_

#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/ndarraytypes.h>

#include <cstdint>

namespace mndq {

class ObsPool {
 public:
  // `make` returns a new int32[n] array (a new reference, nullptr with the error set).
  ObsPool(int n, PyObject* (*make)()) : n_(n), make_(make) {}
  ~ObsPool() {
    for (Slot& s : slots_) Py_XDECREF(s.array);
  }
  ObsPool(const ObsPool&) = delete;
  ObsPool& operator=(const ObsPool&) = delete;

  // A new reference to an array for the caller to fill; nullptr with the error set.
  PyObject* Take() {
    for (Slot& s : slots_) {
      if (s.array != nullptr && Unheld(s)) return Py_NewRef(s.array);
    }
    PyObject* a = make_();
    if (a == nullptr) return nullptr;
    Slot& s = slots_[next_];
    next_ = (next_ + 1) % kSlots;
    PyObject* old = s.array;    // its holder keeps it; dropped last (it may run a weak
    const auto* f = Fields(a);  // reference's callback, which may step again)
    s = {a, f->data, f->descr, f->flags};
    Py_XDECREF(old);
    return Py_NewRef(a);
  }

  static int32_t* Data(PyObject* a) { return reinterpret_cast<int32_t*>(Fields(a)->data); }

 private:
  // Arrays a loop may hold at once: the last step's, one kept as the previous observation, and
  // the one being made.
  static constexpr int kSlots = 4;
  struct Slot {
    PyObject* array = nullptr;
    char* data = nullptr;
    PyArray_Descr* descr = nullptr;
    int flags = 0;
  };
  static PyArrayObject_fields* Fields(PyObject* a) {
    return reinterpret_cast<PyArrayObject_fields*>(a);
  }
  bool Unheld(const Slot& s) const {
    const PyArrayObject_fields* f = Fields(s.array);
    return Py_REFCNT(s.array) == 1 && f->weakreflist == nullptr && f->base == nullptr &&
           f->data == s.data && f->descr == s.descr && f->flags == s.flags && f->nd == 1 &&
           f->dimensions[0] == n_ && f->strides[0] == sizeof(int32_t);
  }

  const int n_;
  PyObject* (*const make_)();
  Slot slots_[kSlots];
  int next_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_PYTHON_OBS_POOL_H_
