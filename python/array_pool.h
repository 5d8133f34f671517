// Result arrays that numpy need not allocate again: Take() returns an array (of the pool's dtype
// and shape) that nobody else holds. That is one of the pool's own that its caller has dropped
// (the pool's reference its only one, and the array as the pool made it: shape, strides, dtype,
// data, flags, no base, no weak reference), for the caller to rewrite whole; else a new one.
// CPython's zip and enumerate reuse their result tuples the same way. It saves numpy's
// allocation and release, ~100 ns an array: a third of a GridWorld.step from Python, a sixth of
// a VectorEnv(64).step (docs/performance.md "Python"). Only with the GIL held.
#ifndef MNDQ_PYTHON_ARRAY_POOL_H_
#define MNDQ_PYTHON_ARRAY_POOL_H_

#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/ndarraytypes.h>

#include <cstdint>

namespace mndq {

class ArrayPool {
 public:
  // `make` returns a new array of the shape and dtype the pool is for (a new reference,
  // nullptr with the error set).
  using Maker = PyObject* (*)(Py_ssize_t rows, Py_ssize_t columns);
  // Arrays of `rows` (columns == 0) or (rows, columns).
  ArrayPool(Maker make, Py_ssize_t rows, Py_ssize_t columns = 0)
      : make_(make), rows_(rows), columns_(columns) {}
  ~ArrayPool() {
    for (Slot& s : slots_) Py_XDECREF(s.array);
  }
  ArrayPool(const ArrayPool&) = delete;
  ArrayPool& operator=(const ArrayPool&) = delete;

  // A new reference to an array for the caller to fill; nullptr with the error set.
  PyObject* Take() {
    for (Slot& s : slots_) {
      if (s.array != nullptr && Unheld(s)) return Py_NewRef(s.array);
    }
    PyObject* a = make_(rows_, columns_);
    if (a == nullptr) return nullptr;
    Slot& s = slots_[next_];
    next_ = (next_ + 1) % kSlots;
    PyObject* old = s.array;  // its holder keeps it; dropped last (it may run a weak
    const PyArrayObject_fields* f = Fields(a);  // reference's callback, which may step again)
    s = {a, f->data, f->descr, f->flags, {f->strides[0], f->nd > 1 ? f->strides[1] : 0}};
    Py_XDECREF(old);
    return Py_NewRef(a);
  }

  template <typename T>
  static T* Data(PyObject* a) {
    return reinterpret_cast<T*>(Fields(a)->data);
  }

 private:
  // Arrays a loop may hold at once: the last step's, one kept as the previous result, and the
  // one being made.
  static constexpr int kSlots = 4;
  struct Slot {
    PyObject* array = nullptr;
    char* data = nullptr;
    PyArray_Descr* descr = nullptr;
    int flags = 0;
    npy_intp strides[2] = {0, 0};
  };
  static PyArrayObject_fields* Fields(PyObject* a) {
    return reinterpret_cast<PyArrayObject_fields*>(a);
  }
  bool Unheld(const Slot& s) const {
    const PyArrayObject_fields* f = Fields(s.array);
    const int nd = columns_ > 0 ? 2 : 1;
    return Py_REFCNT(s.array) == 1 && f->weakreflist == nullptr && f->base == nullptr &&
           f->data == s.data && f->descr == s.descr && f->flags == s.flags && f->nd == nd &&
           f->dimensions[0] == rows_ && f->strides[0] == s.strides[0] &&
           (nd == 1 || (f->dimensions[1] == columns_ && f->strides[1] == s.strides[1]));
  }

  const Maker make_;
  const Py_ssize_t rows_, columns_;
  Slot slots_[kSlots];
  int next_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_PYTHON_ARRAY_POOL_H_
