// KalmanTracker (tracker.hpp) for Python: the filter, the association and the
// tracks' histories in C++ with the GIL released; rangefuse.tracker.Tracker
// keeps the finished tracks it was handed and the callback.
#include <string>

#include "tracker_binding.hpp"

namespace rangefuse::bindings {
namespace {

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

PositionObservation<double> observation(const double* xy, const double* cov, double fallback_variance) {
  if (cov) {
    const double xx = cov[0], xy_ = (cov[1] + cov[2]) / 2, yy = cov[3];
    if (xx > 0 && xx * yy - cov[1] * cov[2] > 0) return {xy[0], xy[1], xx, xy_, yy};
  }
  return {xy[0], xy[1], fallback_variance, 0.0, fallback_variance};
}

py::array_t<double> as_array(const std::vector<double>& values, py::ssize_t columns) {
  const auto rows = static_cast<py::ssize_t>(values.size()) / columns;
  py::array_t<double> out = columns == 1 ? py::array_t<double>(rows) : py::array_t<double>({rows, columns});
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

// update(xy (N, 2), cov (N, 2, 2) or None, t, fallback_variance) -> track id per row (-1: not tracked).
py::array_t<std::int64_t> update(PyTracker& tracker, py::handle xy_obj, py::handle cov_obj, double t,
                                 double fallback_variance) {
  using Contiguous = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Contiguous xy(as_float64_array(xy_obj, "xy"));
  if (xy.ndim() != 2 || xy.shape(1) != 2) throw py::value_error("xy must have shape (N, 2), got " + shape_text(xy));
  const py::ssize_t n = xy.shape(0);
  Contiguous cov;
  if (!cov_obj.is_none()) {
    cov = Contiguous(as_float64_array(cov_obj, "cov"));
    if (cov.ndim() != 3 || cov.shape(0) != n || cov.shape(1) != 2 || cov.shape(2) != 2) {
      throw py::value_error("cov must have shape (N, 2, 2) with N = " + std::to_string(n) + ", got " + shape_text(cov));
    }
  }
  if (static_cast<std::size_t>(n) > tracker.capacity()) {
    throw py::value_error(std::to_string(n) + " observations exceed the tracker's capacity of " +
                          std::to_string(tracker.capacity()) + " per update; build it with a larger capacity=");
  }
  py::array_t<std::int64_t> ids(n);
  Status status;
  {
    py::gil_scoped_release release;
    status = tracker.update_rows(xy.data(), cov_obj.is_none() ? nullptr : cov.data(), static_cast<std::size_t>(n), t,
                                 fallback_variance, ids.mutable_data());
  }
  raise_if_failed(status);
  return ids;
}

// The live tracks as arrays: id (K,), state (K,) as 0 tentative, 1 confirmed,
// 2 coasting, x (K, 4) = (x, y, vx, vy) and P (K, 4, 4).
py::tuple tracks(const PyTracker& tracker) {
  const std::vector<TrackView<double>> views = tracker.views();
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

// {id: (t, xy)} of the live tracks with at least min_length observations.
py::dict histories(const PyTracker& tracker, std::size_t min_length) {
  py::dict out;
  for (const auto& [id, h] : tracker.histories()) {
    if (h.t.size() >= min_length) out[py::int_(id)] = py::make_tuple(as_array(h.t, 1), as_array(h.xy, 2));
  }
  return out;
}

// [(id, last state, t, xy)] of the tracks deleted since the last call, oldest first.
py::list take_finished(PyTracker& tracker) {
  py::list out;
  for (const FinishedHistory& f : tracker.take_finished()) {
    out.append(
        py::make_tuple(f.id, static_cast<int>(f.history.state), as_array(f.history.t, 1), as_array(f.history.xy, 2)));
  }
  return out;
}

}  // namespace

PyTracker::PyTracker(const TrackerOptions<double>& o, py::ssize_t capacity) {
  if (capacity < 1) throw py::value_error("capacity must be >= 1, got " + std::to_string(capacity));
  core_ = make_tracker(static_cast<std::size_t>(capacity));
  raise_if_failed(core_->reset(o));
}

std::vector<TrackView<double>> PyTracker::views() const {
  std::vector<TrackView<double>> out(core_->size());
  core_->views(out.data());
  return out;
}

Status PyTracker::update_rows(const double* xy, const double* cov, std::size_t n, double t, double fallback_variance,
                              std::int64_t* ids) {
  observations_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    observations_[i] = observation(xy + 2 * i, cov ? cov + 4 * i : nullptr, fallback_variance);
  }
  const Status status = core_->update(observations_.data(), n, t, ids);
  if (status != Status::ok) return status;
  for (std::size_t i = 0; i < n; ++i) {
    if (ids[i] < 0) continue;
    TrackHistory& h = histories_[ids[i]];
    h.t.push_back(t);
    h.xy.insert(h.xy.end(), xy + 2 * i, xy + 2 * i + 2);
  }
  retire_deleted();
  return Status::ok;
}

// Histories of tracks no longer live become finished, with the state they last had.
void PyTracker::retire_deleted() {
  std::unordered_map<std::int64_t, TrackState> live;
  for (const TrackView<double>& v : views()) live[v.id] = v.state;
  for (auto it = histories_.begin(); it != histories_.end();) {
    const auto found = live.find(it->first);
    if (found != live.end()) {
      it->second.state = found->second;
      ++it;
      continue;
    }
    finished_.push_back({it->first, std::move(it->second)});
    it = histories_.erase(it);
  }
}

void bind_tracker(py::module_& m) {
  py::class_<PyTracker>(m, "_KalmanTracker",
                        "The C++ constant-velocity Kalman tracker behind rangefuse.Tracker (tracker.hpp).")
      .def(py::init([](double accel_sigma, double gate, double max_distance, int n_init, int max_missed,
                       double initial_speed_sigma, py::ssize_t capacity) {
             TrackerOptions<double> o;
             o.accel_sigma = accel_sigma, o.gate_probability = gate, o.max_distance = max_distance;
             o.n_init = n_init, o.max_missed = max_missed, o.initial_speed_sigma = initial_speed_sigma;
             return std::make_unique<PyTracker>(o, capacity);
           }),
           py::arg("accel_sigma"), py::arg("gate"), py::arg("max_distance"), py::arg("n_init"), py::arg("max_missed"),
           py::arg("initial_speed_sigma"), py::arg("capacity"))
      .def("update", &update, py::arg("xy"), py::arg("cov"), py::arg("t"), py::arg("fallback_variance"))
      .def("tracks", &tracks)
      .def("histories", &histories, py::arg("min_length") = 1)
      .def("take_finished", &take_finished)
      .def_property_readonly("gate_d2", &PyTracker::gate)
      .def_property_readonly("capacity", &PyTracker::capacity);
}

}  // namespace rangefuse::bindings
