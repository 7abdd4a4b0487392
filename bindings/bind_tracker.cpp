// KalmanTracker (tracker.hpp) for Python: the filter and the association run in
// C++ with the GIL released; rangefuse.tracker.Tracker keeps the histories.
#include <memory>
#include <string>

#include "common.hpp"
#include "rangefuse/tracker.hpp"

namespace rangefuse::bindings {
namespace {

// The core tracker at one of a few fixed capacities (live tracks = observations
// per update), behind one interface; allocated on the heap (its cost matrix is
// capacity^2 doubles).
class AnyTracker {
 public:
  virtual ~AnyTracker() = default;
  virtual Status reset(const TrackerOptions<double>& o) = 0;
  virtual Status update(const PositionObservation<double>* z, std::size_t n, double t, std::int64_t* ids) = 0;
  virtual std::size_t size() const = 0;
  virtual void views(TrackView<double>* out) const = 0;
  virtual double gate() const = 0;
  virtual std::size_t capacity() const = 0;
};

template <std::size_t Capacity>
class SizedTracker final : public AnyTracker {
 public:
  Status reset(const TrackerOptions<double>& o) override { return core_.reset(o); }
  Status update(const PositionObservation<double>* z, std::size_t n, double t, std::int64_t* ids) override {
    return core_.update(z, n, t, ids);
  }
  std::size_t size() const override { return core_.size(); }
  void views(TrackView<double>* out) const override {
    std::size_t k = 0;
    core_.for_each([&](const TrackView<double>& v) { out[k++] = v; });
  }
  double gate() const override { return core_.gate(); }
  std::size_t capacity() const override { return Capacity; }

 private:
  KalmanTracker<Capacity, Capacity, double> core_;
};

std::unique_ptr<AnyTracker> make_tracker(std::size_t capacity) {
  if (capacity <= 64) return std::make_unique<SizedTracker<64>>();
  if (capacity <= 256) return std::make_unique<SizedTracker<256>>();
  if (capacity <= 1024) return std::make_unique<SizedTracker<1024>>();
  throw py::value_error("capacity must be at most 1024 live tracks (and observations per update), got " +
                        std::to_string(capacity));
}

class PyTracker {
 public:
  PyTracker(const TrackerOptions<double>& o, py::ssize_t capacity) {
    if (capacity < 1) throw py::value_error("capacity must be >= 1, got " + std::to_string(capacity));
    core_ = make_tracker(static_cast<std::size_t>(capacity));
    raise_if_failed(core_->reset(o));
  }

  // xy (N, 2) and cov (N, 2, 2), both float64; returns the track id per row (-1: not tracked).
  py::array_t<std::int64_t> update(py::handle xy_obj, py::handle cov_obj, double t) {
    const py::array_t<double, py::array::c_style | py::array::forcecast> xy(as_float64_array(xy_obj, "xy"));
    const py::array_t<double, py::array::c_style | py::array::forcecast> cov(as_float64_array(cov_obj, "cov"));
    if (xy.ndim() != 2 || xy.shape(1) != 2) throw py::value_error("xy must have shape (N, 2), got " + shape_text(xy));
    const py::ssize_t n = xy.shape(0);
    if (cov.ndim() != 3 || cov.shape(0) != n || cov.shape(1) != 2 || cov.shape(2) != 2) {
      throw py::value_error("cov must have shape (N, 2, 2) with N = " + std::to_string(n) + ", got " + shape_text(cov));
    }
    if (static_cast<std::size_t>(n) > core_->capacity()) {
      throw py::value_error(std::to_string(n) + " observations exceed the tracker's capacity of " +
                            std::to_string(core_->capacity()) + " per update; build it with a larger capacity=");
    }
    std::vector<PositionObservation<double>> z(static_cast<std::size_t>(n));
    const double* p = xy.data();
    const double* c = cov.data();
    for (py::ssize_t i = 0; i < n; ++i) {
      z[static_cast<std::size_t>(i)] = {p[2 * i], p[2 * i + 1], c[4 * i], (c[4 * i + 1] + c[4 * i + 2]) / 2,
                                        c[4 * i + 3]};
    }
    py::array_t<std::int64_t> ids(n);
    Status status;
    {
      py::gil_scoped_release release;
      status = core_->update(z.data(), z.size(), t, ids.mutable_data());
    }
    raise_if_failed(status);
    return ids;
  }

  // The live tracks as arrays: id (K,), state (K,) as 0 tentative, 1 confirmed,
  // 2 coasting, x (K, 4) = (x, y, vx, vy) and P (K, 4, 4).
  py::tuple tracks() const {
    std::vector<TrackView<double>> views(core_->size());
    core_->views(views.data());
    const auto k = static_cast<py::ssize_t>(views.size());
    py::array_t<std::int64_t> id(k);
    py::array_t<std::uint8_t> state(k);
    py::array_t<double> x({k, py::ssize_t{4}});
    py::array_t<double> cov({k, py::ssize_t{4}, py::ssize_t{4}});
    for (py::ssize_t i = 0; i < k; ++i) {
      const TrackView<double>& v = views[static_cast<std::size_t>(i)];
      id.mutable_data()[i] = v.id;
      state.mutable_data()[i] = static_cast<std::uint8_t>(v.state);
      double* xi = x.mutable_data() + 4 * i;
      xi[0] = v.x, xi[1] = v.y, xi[2] = v.vx, xi[3] = v.vy;
      std::copy(v.p, v.p + 16, cov.mutable_data() + 16 * i);
    }
    return py::make_tuple(id, state, x, cov);
  }

  double gate() const { return core_->gate(); }
  std::size_t capacity() const { return core_->capacity(); }

 private:
  std::unique_ptr<AnyTracker> core_;
};

}  // namespace

void bind_tracker(py::module_& m) {
  py::class_<PyTracker>(m, "_KalmanTracker",
                        "The C++ constant-velocity Kalman tracker behind rangefuse.Tracker (tracker.hpp).")
      .def(py::init([](double accel_sigma, double gate, double max_distance, int n_init, int max_missed,
                       double initial_speed_sigma, py::ssize_t capacity) {
             TrackerOptions<double> o;
             o.accel_sigma = accel_sigma, o.gate_probability = gate, o.max_distance = max_distance;
             o.n_init = n_init, o.max_missed = max_missed, o.initial_speed_sigma = initial_speed_sigma;
             return PyTracker(o, capacity);
           }),
           py::arg("accel_sigma"), py::arg("gate"), py::arg("max_distance"), py::arg("n_init"), py::arg("max_missed"),
           py::arg("initial_speed_sigma"), py::arg("capacity"))
      .def("update", &PyTracker::update, py::arg("xy"), py::arg("cov"), py::arg("t"))
      .def("tracks", &PyTracker::tracks)
      .def_property_readonly("gate_d2", &PyTracker::gate)
      .def_property_readonly("capacity", &PyTracker::capacity);
}

}  // namespace rangefuse::bindings
