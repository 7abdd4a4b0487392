// Argument conversion and broadcasting shared by every bind_<area>.cpp.
// Arrays come in with their own strides (no copy unless the dtype must change);
// scalars and arrays broadcast as in numpy; loops run with the GIL released.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "py_types.hpp"
#include "rangefuse/box.hpp"
#include "rangefuse/distortion.hpp"
#include "rangefuse/status.hpp"

namespace py = pybind11;

namespace rangefuse::bindings {

// The core's messages are language-neutral; this is the one place that says
// them in Python's words (None for "not given").
std::string python_message(Status status);

inline void raise_if_failed(Status status) {
  if (status != Status::ok) throw py::value_error(python_message(status));
}

template <class V>
V unwrap(const Result<V>& result) {
  raise_if_failed(result.status);
  return result.value;
}

// The GIL released around a C++ loop, as py::gil_scoped_release, but safe in
// a daemon thread at interpreter exit. There, taking the GIL back ends the
// thread with pthread_exit, whose forced unwind through pybind11's noexcept
// destructor calls std::terminate (SIGABRT, "terminate called without an
// active exception"). Once the interpreter is finalizing, this thread parks
// instead (as Python 3.14 does with such threads) and the process exits
// around it; should finalization start while it waits for the GIL, the
// destructor lets the forced unwind through (noexcept(false)) instead of
// terminating.
class ReleaseGil {
 public:
  ReleaseGil() {
    py::detail::get_internals();  // as gil_scoped_release: ready for other threads' gil_scoped_acquire
    state_ = PyEval_SaveThread();
  }
  ReleaseGil(const ReleaseGil&) = delete;
  ReleaseGil& operator=(const ReleaseGil&) = delete;
  ~ReleaseGil() noexcept(false) {
    while (interpreter_finalizing()) std::this_thread::sleep_for(std::chrono::hours(1));
    PyEval_RestoreThread(state_);
  }

 private:
  static bool interpreter_finalizing() {
#if PY_VERSION_HEX >= 0x030D0000
    return Py_IsFinalizing() != 0;
#else
    return _Py_IsFinalizing() != 0;
#endif
  }

  PyThreadState* state_;
};

inline py::module_ numpy() { return py::module_::import("numpy"); }

// obj as a T, or a TypeError naming the argument and what it must be (not pybind's "Unable to cast").
template <class T>
T cast_arg(py::handle obj, const char* name, const char* expected) {
  try {
    return py::cast<T>(obj);
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(name) + " must be " + expected + ", got " +
                         std::string(py::str(py::type::handle_of(obj).attr("__name__"))) + " " +
                         std::string(py::str(py::repr(obj))));
  }
}

inline std::string describe(py::handle obj) {
  std::string text = py::str(py::repr(obj));
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return std::string(py::str(py::type::handle_of(obj).attr("__name__"))) + " " + text;
}

inline bool is_masked_array(py::handle obj) {
  return py::isinstance(obj, py::module_::import("numpy.ma").attr("MaskedArray"));
}

// A masked array's data with masked entries replaced by `fill` (a copy; float64
// unless fill is 0, which keeps the dtype).
inline py::object unmask(py::handle masked, double fill) {
  if (fill == 0.0) return masked.attr("filled")(0);
  return masked.attr("astype")(numpy().attr("float64")).attr("filled")(fill);
}

// obj as a float64 ndarray of any strides; TypeError naming `name` unless it
// holds real numbers (bool, int, uint, float).
// A numpy masked array counts its masked entries as missing: they become NaN,
// which every function reads as an invalid value.
inline py::array as_float64_array(py::handle obj, const char* name) {
  // Fast path: a plain ndarray (not a subclass such as a masked array) of float64.
  if (Py_TYPE(obj.ptr()) == py::detail::npy_api::get().PyArray_Type_) {
    py::array array = py::reinterpret_borrow<py::array>(obj);
    if (array.dtype().kind() == 'f' && array.itemsize() == sizeof(double)) return array;
  }
  py::object converted;
  try {
    if (is_masked_array(obj)) return py::cast<py::array>(unmask(obj, nan_v<double>));
    converted = numpy().attr("asarray")(obj);
  } catch (py::error_already_set& e) {
    if (e.matches(PyExc_ValueError)) {  // numpy's "inhomogeneous shape": rows of different lengths
      throw py::value_error(std::string(name) + " must be a rectangular array of real numbers (rows of equal " +
                            "length); some rows differ in length: " + describe(obj));
    }
    throw py::type_error(std::string(name) + " must be a real number or an array of real numbers, got " +
                         describe(obj));
  }
  const char kind = py::cast<py::array>(converted).dtype().kind();
  if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f') {
    throw py::type_error(std::string(name) + " must be a real number or an array of real numbers, got " +
                         describe(obj));
  }
  auto array = py::cast<py::array>(converted);
  if (kind == 'f' && array.itemsize() == sizeof(double)) return array;
  return py::cast<py::array>(array.attr("astype")(numpy().attr("float64")));
}

inline double as_real(py::handle obj, const char* name) {
  if (PyFloat_CheckExact(obj.ptr())) return PyFloat_AS_DOUBLE(obj.ptr());  // the common case, without numpy
  if (PyLong_CheckExact(obj.ptr())) {
    const double value = PyLong_AsDouble(obj.ptr());
    if (value != -1.0 || !PyErr_Occurred()) return value;
    PyErr_Clear();  // too large for a double: numpy's message below
  }
  const py::array array = as_float64_array(obj, name);
  if (array.size() != 1 || array.ndim() > 1) {
    throw py::type_error(std::string(name) + " must be a single real number, got an array of shape " +
                         std::string(py::str(array.attr("shape"))));
  }
  return *static_cast<const double*>(array.data());
}

// None (or NaN) means "not given"; the core reads it as NaN.
inline double as_optional_real(py::handle obj, const char* name) {
  return obj.is_none() ? nan_v<double> : as_real(obj, name);
}

inline py::object none_if_nan(double value) { return std::isnan(value) ? py::object(py::none()) : py::float_(value); }

std::string shape_text(const py::array& array);

using FlatArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// obj as a C-contiguous 1D float64 array: flattened from any shape (as_flat),
// or required to be one-dimensional or a scalar (as_series). Copies only when
// the layout or dtype demands it.
FlatArray as_flat(py::handle obj, const char* name);
FlatArray as_series(py::handle obj, const char* name);

// Two arrays of one shape, both flattened; ValueError naming both otherwise.
std::pair<FlatArray, FlatArray> as_same_shape(py::handle a, const char* a_name, py::handle b, const char* b_name);

// `threads` keyword: None gives default_threads(); otherwise an int >= 1, or
// a ValueError/TypeError naming the argument.
std::size_t as_threads(py::handle threads);

// default_threads(), with a RuntimeWarning naming RANGEFUSE_NUM_THREADS (once per
// value) when it is ignored as not a count, or capped.
std::size_t default_threads_warned();

// One (width, height) pair of finite sizes > 0; `error` names the argument.
std::pair<double, double> as_size(py::handle obj, const char* name, Status error);

// A (N, columns) or (columns,) float64 array read through its strides.
class Rows {
 public:
  Rows(py::handle obj, const char* name, py::ssize_t columns, const char* layout);

  py::ssize_t size() const { return count_; }
  bool single() const { return single_; }
  double at(py::ssize_t row, py::ssize_t column) const {
    return *reinterpret_cast<const double*>(data_ + row * row_stride_ + column * column_stride_);
  }
  Box<double> box(py::ssize_t row) const { return {at(row, 0), at(row, 1), at(row, 2), at(row, 3)}; }
  std::vector<Box<double>> boxes() const {
    std::vector<Box<double>> out(static_cast<std::size_t>(count_));
    for (py::ssize_t i = 0; i < count_; ++i) out[static_cast<std::size_t>(i)] = box(i);
    return out;
  }

  // Output of `width` values per row, shaped like the input's leading axis.
  template <class V>
  py::array_t<V> make_output(py::ssize_t width) const {
    if (single_) return width == 0 ? py::array_t<V>(std::vector<py::ssize_t>{}) : py::array_t<V>({width});
    if (width == 0) return py::array_t<V>({count_});
    return py::array_t<V>({count_, width});
  }

 private:
  py::array keep_;
  const char* data_;
  py::ssize_t count_, row_stride_, column_stride_;
  bool single_;
};

// Lens distortion from coefficients (None: none) and a model name, as PinholeCamera takes them.
Distortion<double> as_distortion(py::handle dist, py::handle model);

inline Rows as_boxes(py::handle obj, const char* name) { return Rows(obj, name, 4, "[x1, y1, x2, y2]"); }

// Scalar per box; a (4,) box gives a Python float.
template <class F>
py::object map_boxes_to_values(const Rows& boxes, F&& f) {
  auto out = boxes.make_output<double>(0);
  double* o = out.mutable_data();
  {
    ReleaseGil release;
    for (py::ssize_t i = 0; i < boxes.size(); ++i) o[i] = f(boxes.box(i));
  }
  if (boxes.single()) return py::float_(o[0]);
  return std::move(out);
}

// Box per box, (N, 4) -> (N, 4).
template <class F>
py::array_t<double> map_boxes_to_boxes(const Rows& boxes, F&& f) {
  auto out = boxes.make_output<double>(4);
  double* o = out.mutable_data();
  ReleaseGil release;
  for (py::ssize_t i = 0; i < boxes.size(); ++i) {
    const Box<double> b = f(boxes.box(i));
    o[4 * i] = b.x1, o[4 * i + 1] = b.y1, o[4 * i + 2] = b.x2, o[4 * i + 3] = b.y2;
  }
  return out;
}

// Inputs broadcast against each other, as numpy ufuncs do.
struct Broadcast {
  std::vector<py::ssize_t> shape;
  std::vector<py::array> views;  // each of `shape`, any strides (0 where broadcast)
  bool all_scalars;
  py::ssize_t size() const;
};

Broadcast broadcast(const py::handle* inputs, const char* const* names, std::size_t count);

// Calls visit(pointers) for every element in C order, where pointers[k] points
// at the element in views[k]. The last axis runs as a plain strided loop; the
// axes before it step like an odometer.
template <std::size_t N, class Visit>
void for_each_element(const Broadcast& b, Visit&& visit) {
  const std::size_t ndim = b.shape.size();
  std::array<const char*, N> row{};
  for (std::size_t k = 0; k < N; ++k) row[k] = static_cast<const char*>(b.views[k].data());
  if (ndim == 0) return visit(row);
  const py::ssize_t total = b.size();
  const py::ssize_t inner = b.shape[ndim - 1];
  if (total == 0) return;
  std::array<py::ssize_t, N> step{};
  for (std::size_t k = 0; k < N; ++k) step[k] = b.views[k].strides(ndim - 1);
  std::vector<py::ssize_t> index(ndim, 0);
  for (py::ssize_t done = 0; done < total; done += inner) {
    std::array<const char*, N> ptr = row;
    for (py::ssize_t j = 0; j < inner; ++j) {
      visit(ptr);
      for (std::size_t k = 0; k < N; ++k) ptr[k] += step[k];
    }
    for (std::size_t axis = ndim - 1; axis-- > 0;) {  // odometer over the outer axes
      for (std::size_t k = 0; k < N; ++k) row[k] += b.views[k].strides(axis);
      if (++index[axis] < b.shape[axis]) break;
      for (std::size_t k = 0; k < N; ++k) row[k] -= b.views[k].strides(axis) * b.shape[axis];
      index[axis] = 0;
    }
  }
}

// Applies f(const std::array<double, NIn>&) -> std::array<Out, NOut> over the
// broadcast inputs. Separate outputs come back as a tuple (one array each, or
// Python scalars when every input was a scalar); packed outputs as one array of
// shape (..., NOut).
template <class Out, std::size_t NIn, std::size_t NOut, bool Packed, class F>
py::object map_elementwise(const std::array<py::handle, NIn>& inputs, const std::array<const char*, NIn>& names,
                           F&& f) {
  const Broadcast b = broadcast(inputs.data(), names.data(), NIn);
  std::vector<py::ssize_t> out_shape = b.shape;
  if (Packed) out_shape.push_back(static_cast<py::ssize_t>(NOut));
  std::array<py::array_t<Out>, Packed ? 1 : NOut> outs;
  for (auto& out : outs) out = py::array_t<Out>(Packed ? out_shape : b.shape);
  std::array<Out*, Packed ? 1 : NOut> write{};
  for (std::size_t k = 0; k < outs.size(); ++k) write[k] = outs[k].mutable_data();
  {
    ReleaseGil release;
    for_each_element<NIn>(b, [&](const std::array<const char*, NIn>& ptr) {
      std::array<double, NIn> in{};
      for (std::size_t k = 0; k < NIn; ++k) in[k] = *reinterpret_cast<const double*>(ptr[k]);
      const std::array<Out, NOut> result = f(in);
      for (std::size_t k = 0; k < NOut; ++k) *(Packed ? write[0]++ : write[k]++) = result[k];
    });
  }
  if (Packed) return std::move(outs[0]);
  auto scalar_or_array = [&](std::size_t k) -> py::object {
    if (b.all_scalars) return py::cast(outs[k].data()[0]);
    return std::move(outs[k]);
  };
  if (NOut == 1) return scalar_or_array(0);
  py::tuple result(NOut);
  for (std::size_t k = 0; k < NOut; ++k) result[k] = scalar_or_array(k);
  return result;
}

// The common case: NIn real inputs, one float64 output.
template <std::size_t NIn, class F>
py::object map_values(const std::array<py::handle, NIn>& inputs, const std::array<const char*, NIn>& names, F&& f) {
  return map_elementwise<double, NIn, 1, false>(
      inputs, names, [&](const std::array<double, NIn>& in) { return std::array<double, 1>{f(in)}; });
}

void bind_box(py::module_& m);
void bind_frames(py::module_& m);
void bind_camera(py::module_& m);
void bind_ranging(py::module_& m);
void bind_polar(py::module_& m);
void bind_scan(py::module_& m);
void bind_box_depth(py::module_& m);
void bind_fit(py::module_& m);
void bind_trajectory(py::module_& m);
void bind_metrics(py::module_& m);
void bind_assignment(py::module_& m);
void bind_tracker(py::module_& m);
void bind_frame(py::module_& m);

// A static method reading a ROS message through rangefuse.ros.<reader> (reading
// messages is the Python package's job; this binds it as the class's own).
template <class Result>
auto ros_reader(const char* reader) {
  return [reader](Message msg) -> Result { return py::module_::import("rangefuse.ros").attr(reader)(msg); };
}

}  // namespace rangefuse::bindings
