#include "common.hpp"

#include <algorithm>

#include "thread_pool.hpp"

namespace rangefuse::bindings {

using engine::thread_cap;
using engine::thread_setting;
using engine::ThreadEnv;
using engine::ThreadSetting;

std::string shape_text(const py::array& array) { return py::str(array.attr("shape")); }

std::string python_message(Status status) {
  std::string text = status_message(status);
  const std::pair<const char*, const char*> wording[] = {
      {"not given (NaN)", "None"},
      {"leave a limit out, or +-inf, for none", "use None for no limit"},
  };
  for (const auto& [core, python] : wording) {
    const std::size_t at = text.find(core);
    if (at != std::string::npos) text.replace(at, std::string(core).size(), python);
  }
  return text;
}

Rows::Rows(py::handle obj, const char* name, py::ssize_t columns, const char* layout) {
  keep_ = as_float64_array(obj, name);
  if (keep_.size() == 0 && keep_.ndim() == 1) {  // [] is no rows, as np.empty((0, columns)) is
    keep_ = py::array_t<double>(std::vector<py::ssize_t>{0, columns});
  }
  const bool matrix = keep_.ndim() == 2 && keep_.shape(1) == columns;
  const bool vector = keep_.ndim() == 1 && keep_.shape(0) == columns;
  if (!matrix && !vector) {
    throw py::value_error(std::string(name) + " must have shape (N, " + std::to_string(columns) + ") or (" +
                          std::to_string(columns) + ",), one row " + layout + " each; got shape " + shape_text(keep_));
  }
  single_ = vector;
  data_ = static_cast<const char*>(keep_.data());
  count_ = matrix ? keep_.shape(0) : 1;
  row_stride_ = matrix ? keep_.strides(0) : 0;
  column_stride_ = matrix ? keep_.strides(1) : keep_.strides(0);
}

FlatArray as_flat(py::handle obj, const char* name) {
  return FlatArray::ensure(as_float64_array(obj, name).attr("reshape")(-1));
}

FlatArray as_series(py::handle obj, const char* name) {
  const py::array array = as_float64_array(obj, name);
  if (array.ndim() > 1) {
    throw py::value_error(std::string(name) + " must be one-dimensional, got shape " + shape_text(array));
  }
  return FlatArray::ensure(array.attr("reshape")(-1));
}

std::pair<FlatArray, FlatArray> as_same_shape(py::handle a, const char* a_name, py::handle b, const char* b_name) {
  const py::array x = as_float64_array(a, a_name), y = as_float64_array(b, b_name);
  if (!x.attr("shape").equal(y.attr("shape"))) {
    throw py::value_error(std::string(a_name) + " and " + b_name + " must have the same shape, got " + shape_text(x) +
                          " and " + shape_text(y));
  }
  return {FlatArray::ensure(x.attr("reshape")(-1)), FlatArray::ensure(y.attr("reshape")(-1))};
}

std::pair<double, double> as_size(py::handle obj, const char* name, Status error) {
  const Rows size(obj, name, 2, "(width, height)");
  if (!size.single()) throw py::value_error(std::string(name) + " must be one (width, height) pair");
  const double w = size.at(0, 0), h = size.at(0, 1);
  if (check_image_size(w, h) != Status::ok) raise_if_failed(error);
  return {w, h};
}

py::ssize_t Broadcast::size() const {
  py::ssize_t total = 1;
  for (const py::ssize_t extent : shape) total *= extent;
  return total;
}

Broadcast broadcast(const py::handle* inputs, const char* const* names, std::size_t count) {
  Broadcast b;
  b.all_scalars = true;
  py::list arrays, shapes;
  for (std::size_t k = 0; k < count; ++k) {
    py::array array = as_float64_array(inputs[k], names[k]);
    b.all_scalars = b.all_scalars && array.ndim() == 0;
    shapes.append(array.attr("shape"));
    arrays.append(std::move(array));
  }
  py::object shape;
  try {
    shape = numpy().attr("broadcast_shapes")(*shapes);
  } catch (py::error_already_set&) {
    std::string message;
    for (std::size_t k = 0; k < count; ++k) {
      message += std::string(k ? " and " : "") + names[k] + " with shape " + std::string(py::str(shapes[k]));
    }
    throw py::value_error(message + " cannot be broadcast together; give arrays of one shape or scalars");
  }
  for (py::handle extent : shape) b.shape.push_back(extent.cast<py::ssize_t>());
  for (py::handle array : arrays) b.views.push_back(numpy().attr("broadcast_to")(array, shape));
  return b;
}

std::size_t default_threads_warned() {
  const ThreadSetting setting = thread_setting();
  if (setting.env == ThreadEnv::invalid || setting.env == ThreadEnv::capped) {
    static std::string warned;  // once per value (the GIL is held)
    if (warned != setting.text) {
      warned = setting.text;
      const std::string message =
          setting.env == ThreadEnv::invalid
              ? "RANGEFUSE_NUM_THREADS=" + warned +
                    " is not an integer >= 1; ignored (using every core: " + std::to_string(setting.threads) +
                    " threads)"
              : "RANGEFUSE_NUM_THREADS=" + warned + " is more than " + std::to_string(thread_cap()) + " threads (" +
                    std::to_string(engine::oversubscription) + " times this machine's hardware threads); capped at " +
                    std::to_string(thread_cap());
      if (PyErr_WarnEx(PyExc_RuntimeWarning, message.c_str(), 1) != 0) throw py::error_already_set();
    }
  }
  return setting.threads;
}

std::size_t as_threads(py::handle value) {
  if (value.is_none()) return default_threads_warned();
  // Any integer (numpy's too, through __index__), but not a bool or a float.
  if (py::isinstance<py::bool_>(value) || !PyIndex_Check(value.ptr())) {
    throw py::type_error("threads must be an int >= 1 or None (all cores, or RANGEFUSE_NUM_THREADS), got " +
                         std::string(py::str(py::repr(value))));
  }
  const py::object threads = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
  if (!threads) throw py::error_already_set();
  if (threads.attr("__lt__")(1).cast<bool>()) {
    throw py::value_error("threads must be >= 1 (1 runs on the calling thread), got " + std::string(py::str(threads)));
  }
  const auto most = static_cast<long long>(thread_cap());
  if (threads.attr("__gt__")(most).cast<bool>()) return thread_cap();
  return static_cast<std::size_t>(threads.cast<long long>());
}

}  // namespace rangefuse::bindings
