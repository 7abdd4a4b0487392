// KalmanTracker (tracker.hpp) for Python: the filter, the association and the
// tracks' histories in C++ with the GIL released; rangefuse.tracker.Tracker
// keeps the finished tracks it was handed and the callback. The state pickles
// (py::pickle): options, clock, every live track's filter state and history.
#include <algorithm>
#include <iterator>
#include <limits>
#include <string>
#include <tuple>

#include "rangefuse/frame.hpp"
#include "tracker_binding.hpp"

namespace rangefuse::bindings {
namespace {

template <std::size_t Capacity>
class SizedTracker final : public AnyTracker {
 public:
  Status reset(const TrackerOptions<double>& o, double max_delay) override { return core_.reset(o, max_delay); }
  Status update(const PositionObservation<double>* z, std::size_t n, double t, std::int64_t* ids) override {
    return core_.update(z, n, t, ids);
  }
  std::size_t size() const override { return filter().size(); }
  void views(TrackView<double>* out) const override {
    std::size_t k = 0;
    filter().for_each([&](const TrackView<double>& v) { out[k++] = v; });
  }
  std::vector<TrackRecord<double>> records() const override {
    std::vector<TrackRecord<double>> out;
    filter().for_each_record([&](const TrackRecord<double>& r) { out.push_back(r); });
    return out;
  }
  Status restore(const std::vector<TrackRecord<double>>& records, const TrackerClock<double>& clock) override {
    return core_.restore(records.data(), records.size(), clock);
  }
  TrackerClock<double> clock() const override { return filter().clock(); }
  std::vector<NoiseSource<double>> noise_sources() const override {
    std::vector<NoiseSource<double>> out;
    filter().for_each_noise_source([&](const NoiseSource<double>& n) { out.push_back(n); });
    return out;
  }
  Status restore_noise(const std::vector<NoiseSource<double>>& sources) override {
    return core_.restore_noise(sources.data(), sources.size());
  }
  void live_states(std::vector<LiveTrack>* out) const override {
    filter().for_each_state([out](std::uint32_t id, TrackState state) { out->push_back({id, state}); });
  }
  const TrackerOptions<double>& options() const override { return filter().options(); }
  double gate() const override { return filter().gate(); }
  std::size_t capacity() const override { return Capacity; }
  double max_delay() const override { return core_.max_delay(); }
  std::uint32_t late() const override { return core_.late(); }
  std::uint32_t refused() const override { return core_.refused(); }

 private:
  const KalmanTracker<Capacity, Capacity, double>& filter() const { return core_.tracker(); }
  ReorderingTracker<Capacity, Capacity, kept_updates, double> core_;
};

std::unique_ptr<AnyTracker> make_tracker(std::size_t capacity) {
  if (capacity <= 64) return std::make_unique<SizedTracker<64>>();
  if (capacity <= 256) return std::make_unique<SizedTracker<256>>();
  if (capacity <= 1024) return std::make_unique<SizedTracker<1024>>();
  throw py::value_error("capacity must be at most 1024 live tracks (and observations per update), got " +
                        std::to_string(capacity));
}

// A (N,) float column from Python, or None.
using Column = py::array_t<double, py::array::c_style | py::array::forcecast>;
Column optional_column(py::handle obj, const char* name, py::ssize_t n) {
  if (obj.is_none()) return Column();
  Column column(as_float64_array(obj, name));
  if (column.ndim() != 1 || column.shape(0) != n) {
    throw py::value_error(std::string(name) + " must have shape (N,) with N = " + std::to_string(n) + ", got " +
                          shape_text(column));
  }
  return column;
}

// (times (K,), positions (K, 2)) of a track's history.
py::tuple history_arrays(const TrackHistory& h) {
  const auto k = static_cast<py::ssize_t>(h.points.size());
  py::array_t<double> t(k), xy({k, py::ssize_t{2}});
  double* tp = t.mutable_data();
  double* xp = xy.mutable_data();
  for (const HistoryPoint& point : h.points) *tp++ = point.t, *xp++ = point.x, *xp++ = point.y;
  return py::make_tuple(t, xy);
}

// The length of a saved sequence, read before it is converted (and so before
// anything of that length is allocated).
std::size_t saved_length(py::handle obj) {
  const py::ssize_t n = PyObject_Length(obj.ptr());
  if (n < 0) {
    PyErr_Clear();
    throw py::value_error("tracker state: a value that should be a sequence has no length");
  }
  return static_cast<std::size_t>(n);
}

// A saved history of at most keep_history points, its length checked before
// anything is copied: finite times in order and finite positions.
TrackHistory history_from(py::handle state, py::handle t_obj, py::handle xy_obj, std::size_t keep_history) {
  using Contiguous = py::array_t<double, py::array::c_style | py::array::forcecast>;
  if (saved_length(t_obj) > keep_history || saved_length(xy_obj) > keep_history) {
    throw py::value_error("tracker state: a history holds more than keep_history=" + std::to_string(keep_history) +
                          " points");
  }
  const Contiguous t(py::reinterpret_borrow<py::object>(t_obj)), xy(py::reinterpret_borrow<py::object>(xy_obj));
  if (t.ndim() != 1 || xy.ndim() != 2 || xy.shape(1) != 2 || xy.shape(0) != t.shape(0)) {
    throw py::value_error("tracker state: a history needs times (K,) and positions (K, 2)");
  }
  const int code = state.cast<int>();
  if (code < 0 || code > 2) throw py::value_error("tracker state: a history's track state is not 0, 1 or 2");
  TrackHistory h;
  h.state = static_cast<TrackState>(code);
  for (py::ssize_t i = 0; i < t.shape(0); ++i) {
    const HistoryPoint point{t.data()[i], xy.data()[2 * i], xy.data()[2 * i + 1]};
    const bool ordered = h.points.empty() || h.points.back().t <= point.t;
    if (!std::isfinite(point.t) || !std::isfinite(point.x) || !std::isfinite(point.y) || !ordered) {
      throw py::value_error("tracker state: a history's times and positions must be finite, the times in order");
    }
    h.points.push_back(point);
  }
  return h;
}

// update(xy (N, 2), cov (N, 2, 2) or None, t, fallback_variance, sources (N,) or None,
// second_pass (N,) bool or None, height and height_sigma (N,) or None, boxes (N, 4) or None,
// bias (N, 2, 2) or None: the part of cov repeated every frame) -> track id per row (-1: not tracked).
py::array_t<std::int64_t> update(PyTracker& tracker, ArrayLike xy_obj, OptionalArrayLike cov_obj, double t,
                                 double fallback_variance, OptionalArrayLike sources_obj,
                                 OptionalArrayLike second_pass_obj, OptionalArrayLike height_obj,
                                 OptionalArrayLike height_sigma_obj, OptionalArrayLike boxes_obj,
                                 OptionalArrayLike bias_obj) {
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
  Contiguous bias;
  if (!bias_obj.is_none()) {
    bias = Contiguous(as_float64_array(bias_obj, "bias"));
    if (bias.ndim() != 3 || bias.shape(0) != n || bias.shape(1) != 2 || bias.shape(2) != 2) {
      throw py::value_error("bias must have shape (N, 2, 2) with N = " + std::to_string(n) + ", got " +
                            shape_text(bias));
    }
  }
  using Ints = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  Ints sources;
  if (!sources_obj.is_none()) {
    sources = Ints(py::reinterpret_borrow<py::object>(sources_obj));
    if (sources.ndim() != 1 || sources.shape(0) != n) {
      throw py::value_error("sources must have shape (N,) with N = " + std::to_string(n) + ", got " +
                            shape_text(sources));
    }
  }
  const SecondPass second_pass(second_pass_obj, n);
  const Column height = optional_column(height_obj, "height", n);
  const Column height_sigma = optional_column(height_sigma_obj, "height_sigma", n);
  if (height_obj.is_none() != height_sigma_obj.is_none()) {
    throw py::value_error("height and height_sigma go together: pass both or neither");
  }
  Contiguous boxes;
  if (!boxes_obj.is_none()) {
    boxes = Contiguous(as_float64_array(boxes_obj, "boxes"));
    if (boxes.ndim() != 2 || boxes.shape(0) != n || boxes.shape(1) != 4) {
      throw py::value_error("boxes must have shape (N, 4) with N = " + std::to_string(n) +
                            " ([x1, y1, x2, y2] pixels per row), got " + shape_text(boxes));
    }
  }
  if (static_cast<std::size_t>(n) > tracker.capacity()) {
    throw py::value_error(std::to_string(n) + " observations exceed the tracker's capacity of " +
                          std::to_string(tracker.capacity()) + " per update; build it with a larger capacity=");
  }
  py::array_t<std::int64_t> ids(n);
  Status status = Status::ok;
  {
    ReleaseGil release;
    const auto given = [](py::handle obj, const auto& array) { return obj.is_none() ? nullptr : array.data(); };
    const TrackerRows rows{xy.data(),
                           given(cov_obj, cov),
                           given(sources_obj, sources),
                           second_pass.data(),
                           given(height_obj, height),
                           given(height_sigma_obj, height_sigma),
                           given(boxes_obj, boxes),
                           given(bias_obj, bias)};
    status = tracker.update_rows(rows, static_cast<std::size_t>(n), t, fallback_variance, ids.mutable_data());
  }
  if (status != Status::too_late) raise_if_failed(status);  // refused late: ids -1, counted in refused
  return ids;
}

// The live tracks as arrays, oldest (lowest id) first: id (K,), state (K,) as
// 0 tentative, 1 confirmed, 2 coasting, x (K, 4) = (x, y, vx, vy), P (K, 4, 4)
// the manoeuvring model's probability (K,), the height (m) and its sigma (K,),
// the predicted box (K, 4) (pixels), NaN unknown, and the last observation's bias (K, 2, 2).
TrackArrays tracks(const PyTracker& tracker) {
  std::vector<TrackView<double>> views;
  {
    ReleaseGil release;
    const std::lock_guard<ForkSafeMutex> lock(tracker.mutex());
    views = tracker.views();
  }
  std::sort(views.begin(), views.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  const auto k = static_cast<py::ssize_t>(views.size());
  py::array_t<std::int64_t> id(k);
  py::array_t<std::uint8_t> state(k);
  py::array_t<double> x({k, py::ssize_t{4}});
  py::array_t<double> cov({k, py::ssize_t{4}, py::ssize_t{4}});
  py::array_t<double> manoeuvre(k), height(k), height_sigma(k), box({k, py::ssize_t{4}});
  py::array_t<double> bias({k, py::ssize_t{2}, py::ssize_t{2}});
  for (py::ssize_t i = 0; i < k; ++i) {
    const TrackView<double>& v = views[static_cast<std::size_t>(i)];
    id.mutable_data()[i] = v.id;
    state.mutable_data()[i] = static_cast<std::uint8_t>(v.state);
    double* xi = x.mutable_data() + 4 * i;
    xi[0] = v.x, xi[1] = v.y, xi[2] = v.vx, xi[3] = v.vy;
    std::copy(v.p, v.p + 16, cov.mutable_data() + 16 * i);
    manoeuvre.mutable_data()[i] = v.manoeuvre_probability;
    height.mutable_data()[i] = v.height, height_sigma.mutable_data()[i] = std::sqrt(v.height_var);
    double* b = box.mutable_data() + 4 * i;
    b[0] = v.box.x1, b[1] = v.box.y1, b[2] = v.box.x2, b[3] = v.box.y2;
    double* s = bias.mutable_data() + 4 * i;
    s[0] = v.bias[0], s[1] = s[2] = v.bias[1], s[3] = v.bias[2];
  }
  return py::make_tuple(id, state, x, cov, manoeuvre, height, height_sigma, box, bias);
}

// {id: (t, xy)} of the live tracks with at least min_length observations kept, oldest track first.
HistoryDict histories(const PyTracker& tracker, std::size_t min_length) {
  const std::lock_guard<ForkSafeMutex> lock(tracker.mutex());
  py::dict out;
  for (const auto& [id, h] : tracker.histories()) {
    if (h.points.size() >= min_length) out[py::int_(id)] = history_arrays(h);
  }
  return out;
}

// Each row's track state after the last update, for track ids (N,): 0
// tentative, 1 confirmed, 2 coasting, 3 none (-1, or a track no longer live).
py::array_t<std::uint8_t> row_states(const PyTracker& tracker, ArrayLike ids_obj) {
  using Ints = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  const Ints ids(py::reinterpret_borrow<py::object>(ids_obj));
  py::array_t<std::uint8_t> out(ids.size());
  std::uint8_t* state = out.mutable_data();
  const std::lock_guard<ForkSafeMutex> lock(tracker.mutex());
  for (py::ssize_t i = 0; i < ids.size(); ++i) {
    const TrackHistory* h = find_history(tracker.histories(), ids.data()[i]);
    state[i] = h ? static_cast<std::uint8_t>(h->state) : std::uint8_t{3};
  }
  return out;
}

py::tuple finished_tuple(const FinishedHistory& f) {
  const py::tuple arrays = history_arrays(f.history);
  return py::make_tuple(f.id, static_cast<int>(f.history.state), arrays[0], arrays[1]);
}

// [(id, last state, t, xy)] of the tracks deleted since the last call, oldest first.
FinishedList take_finished(PyTracker& tracker) {
  const std::lock_guard<ForkSafeMutex> lock(tracker.mutex());
  py::list out;
  for (const FinishedHistory& f : tracker.take_finished()) out.append(finished_tuple(f));
  return out;
}

// [(source mask, pairs seen, mean NIS, (scale along the major axis, across it))]
// of the sources whose noise adapts, in the order first seen.
ConsistencyList consistency(const PyTracker& tracker) {
  const std::lock_guard<ForkSafeMutex> lock(tracker.mutex());
  py::list out;
  for (const NoiseSource<double>& n : tracker.core().noise_sources()) {
    const double nis = n.count ? n.mean_nis : nan_v<double>;
    out.append(py::make_tuple(n.source, n.count, nis, py::make_tuple(n.scale[0], n.scale[1])));
  }
  return out;
}

py::tuple noise_tuple(const NoiseSource<double>& n) {
  return py::make_tuple(n.source, n.count, n.mean_q[0], n.mean_q[1], n.mean_t[0], n.mean_t[1], n.mean_nis, n.scale[0],
                        n.scale[1]);
}

NoiseSource<double> noise_from(const py::tuple& v) {
  if (v.size() != 9) throw py::value_error("tracker state: a noise source needs 9 values");
  return {v[0].cast<std::uint32_t>(),
          v[1].cast<std::uint32_t>(),
          {v[2].cast<double>(), v[3].cast<double>()},
          {v[4].cast<double>(), v[5].cast<double>()},
          v[6].cast<double>(),
          {v[7].cast<double>(), v[8].cast<double>()}};
}

// A record's box state as box_state_size values: the box, its edges' rates and its age.
constexpr py::ssize_t box_state_size = 9;
void box_state_to(const TrackRecord<double>& r, double* out) {
  const Box<double>& b = r.box;
  const Box<double>& v = r.box_rate;
  const double values[box_state_size] = {b.x1, b.y1, b.x2, b.y2, v.x1, v.y1, v.x2, v.y2, r.box_age};
  std::copy(values, values + box_state_size, out);
}
void box_state_from(const double* in, TrackRecord<double>& r) {
  r.box = {in[0], in[1], in[2], in[3]}, r.box_rate = {in[4], in[5], in[6], in[7]}, r.box_age = in[8];
}

// The whole state as picklable values (see set_state).
py::tuple get_state(const PyTracker& tracker) {
  const std::lock_guard<ForkSafeMutex> lock(tracker.mutex());
  const AnyTracker& core = tracker.core();
  const TrackerOptions<double>& o = core.options();
  const TrackerClock<double> clock = core.clock();
  const std::vector<TrackRecord<double>> records = core.records();
  const auto k = static_cast<py::ssize_t>(records.size());
  py::array_t<std::int64_t> ids(k), states(k), hits(k), missed(k), tentative_missed(k);
  py::array_t<double> x({k, py::ssize_t{4}}), p({k, py::ssize_t{4}, py::ssize_t{4}});
  py::array_t<double> model_x({k, py::ssize_t{2}, py::ssize_t{4}});
  py::array_t<double> model_p({k, py::ssize_t{2}, py::ssize_t{4}, py::ssize_t{4}}), mu({k, py::ssize_t{2}});
  py::array_t<double> height({k, py::ssize_t{2}}), box({k, py::ssize_t{box_state_size}}), bias({k, py::ssize_t{3}});
  for (py::ssize_t i = 0; i < k; ++i) {
    const TrackRecord<double>& r = records[static_cast<std::size_t>(i)];
    height.mutable_data()[2 * i] = r.height, height.mutable_data()[2 * i + 1] = r.height_var;
    std::copy(r.bias, r.bias + 3, bias.mutable_data() + 3 * i);
    box_state_to(r, box.mutable_data() + box_state_size * i);
    std::copy(&r.model_x[0][0], &r.model_x[0][0] + 8, model_x.mutable_data() + 8 * i);
    std::copy(&r.model_p[0][0], &r.model_p[0][0] + 32, model_p.mutable_data() + 32 * i);
    std::copy(r.mu, r.mu + 2, mu.mutable_data() + 2 * i);
    ids.mutable_data()[i] = r.id, states.mutable_data()[i] = static_cast<int>(r.state);
    hits.mutable_data()[i] = r.hits, missed.mutable_data()[i] = r.missed;
    tentative_missed.mutable_data()[i] = r.tentative_missed;
    std::copy(r.x, r.x + 4, x.mutable_data() + 4 * i);
    std::copy(r.p, r.p + 16, p.mutable_data() + 16 * i);
  }
  py::list histories, finished;
  for (const auto& [id, h] : tracker.histories()) histories.append(finished_tuple({id, h}));
  for (const FinishedHistory& f : tracker.pending_finished()) finished.append(finished_tuple(f));
  py::list noise;
  for (const NoiseSource<double>& n : core.noise_sources()) noise.append(noise_tuple(n));
  const py::tuple options =
      py::make_tuple(o.accel_sigma, o.gate_probability, o.max_distance, o.n_init, o.max_missed, o.initial_speed_sigma,
                     o.tentative_misses, o.adapt_noise, o.noise_window, o.noise_scale_min, o.noise_scale_max,
                     o.manoeuvre_sigma, o.manoeuvre_rate, o.size_cue, o.iou_weight);
  return py::make_tuple(6, options, tracker.capacity(), tracker.keep_history(),
                        py::make_tuple(clock.time, clock.started, clock.next_id), ids, states, hits, missed, x, p,
                        histories, finished, tentative_missed, noise, model_x, model_p, mu, height, core.max_delay(),
                        box, bias);
}

TrackerOptions<double> options_from(const py::tuple& o) {
  TrackerOptions<double> options;
  options.accel_sigma = o[0].cast<double>(), options.gate_probability = o[1].cast<double>();
  options.max_distance = o[2].cast<double>(), options.n_init = o[3].cast<int>();
  options.max_missed = o[4].cast<int>(), options.initial_speed_sigma = o[5].cast<double>();
  options.tentative_misses = o[6].cast<int>();
  if (o.size() > 7) {
    options.adapt_noise = o[7].cast<bool>(), options.noise_window = o[8].cast<int>();
    options.noise_scale_min = o[9].cast<double>(), options.noise_scale_max = o[10].cast<double>();
  } else {
    options.adapt_noise = false;  // saved before adaptation existed: continue as it ran
  }
  if (o.size() > 11) {
    options.manoeuvre_sigma = o[11].cast<double>(), options.manoeuvre_rate = o[12].cast<double>();
  } else {
    options.manoeuvre_sigma = 0.0;  // saved before the IMM existed: one model, as it ran
  }
  options.size_cue = o.size() > 13 && o[13].cast<bool>();           // saved before the size cue: without it, as it ran
  options.iou_weight = o.size() > 14 ? o[14].cast<double>() : 0.0;  // saved before the overlap cue: off
  return options;
}

// Saved (id, state, t, xy) rows, in the order saved (oldest track first): at
// most `most` rows of at most keep_history points each, checked before copying.
std::vector<FinishedHistory> histories_from(const py::list& rows, std::size_t most, std::size_t keep_history) {
  if (rows.size() > most) {
    throw py::value_error("tracker state: " + std::to_string(rows.size()) + " histories, more than the " +
                          std::to_string(most) + " this tracker can hold");
  }
  std::vector<FinishedHistory> out;
  for (py::handle row : rows) {
    const py::tuple r = row.cast<py::tuple>();
    if (r.size() != 4) throw py::value_error("tracker state: a history needs (id, state, t, xy)");
    out.push_back({r[0].cast<std::int64_t>(), history_from(r[1], r[2], r[3], keep_history)});
  }
  return out;
}

// Live histories by id (at most capacity, each of a live track); a repeated id is a corrupt state.
Histories live_histories_from(const py::list& rows, const std::vector<TrackRecord<double>>& records,
                              const PyTracker& tracker) {
  Histories out;
  for (FinishedHistory& f : histories_from(rows, tracker.capacity(), tracker.keep_history())) {
    const auto live = [&](const TrackRecord<double>& r) { return static_cast<std::int64_t>(r.id) == f.id; };
    if (std::none_of(records.begin(), records.end(), live)) {
      throw py::value_error("tracker state: a history is saved for track " + std::to_string(f.id) +
                            ", which is not among the live tracks");
    }
    out.emplace_back(f.id, std::move(f.history));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const auto same_id = [](const auto& a, const auto& b) { return a.first == b.first; };
  if (std::adjacent_find(out.begin(), out.end(), same_id) != out.end()) {
    throw py::value_error("tracker state: a live track's history is saved twice");
  }
  return out;
}

// The IMM models and probabilities of a version-3 state into its records
// (older states leave mu zero: both models start from the track's estimate).
void restore_models(const py::tuple& state, std::vector<TrackRecord<double>>& records) {
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Doubles model_x(state[15]), model_p(state[16]), mu(state[17]);
  const auto k = static_cast<py::ssize_t>(records.size());
  if (model_x.size() != 8 * k || model_p.size() != 32 * k || mu.size() != 2 * k) {
    throw py::value_error("tracker state: the track arrays differ in length");
  }
  for (py::ssize_t i = 0; i < k; ++i) {
    TrackRecord<double>& r = records[static_cast<std::size_t>(i)];
    std::copy(model_x.data() + 8 * i, model_x.data() + 8 * i + 8, &r.model_x[0][0]);
    std::copy(model_p.data() + 32 * i, model_p.data() + 32 * i + 32, &r.model_p[0][0]);
    std::copy(mu.data() + 2 * i, mu.data() + 2 * i + 2, r.mu);
  }
}

// The heights (height, variance) of a version-4 state into its records (older: unknown).
void restore_heights(const py::tuple& state, std::vector<TrackRecord<double>>& records) {
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Doubles height(state[18]);
  if (height.size() != 2 * static_cast<py::ssize_t>(records.size())) {
    throw py::value_error("tracker state: the track arrays differ in length");
  }
  for (std::size_t i = 0; i < records.size(); ++i) {
    records[i].height = height.data()[2 * i], records[i].height_var = height.data()[2 * i + 1];
  }
}

// The biases (xx, xy, yy) of a version-6 state into its records (older: none).
void restore_biases(const py::tuple& state, std::vector<TrackRecord<double>>& records) {
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Doubles bias(state[21]);
  if (bias.size() != 3 * static_cast<py::ssize_t>(records.size())) {
    throw py::value_error("tracker state: the track arrays differ in length");
  }
  for (std::size_t i = 0; i < records.size(); ++i)
    std::copy(bias.data() + 3 * i, bias.data() + 3 * i + 3, records[i].bias);
}

// The box state of a version-5 state into its records (older: unknown).
void restore_boxes(const py::tuple& state, std::vector<TrackRecord<double>>& records) {
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Doubles box(state[20]);
  if (box.size() != box_state_size * static_cast<py::ssize_t>(records.size())) {
    throw py::value_error("tracker state: the track arrays differ in length");
  }
  for (std::size_t i = 0; i < records.size(); ++i) box_state_from(box.data() + box_state_size * i, records[i]);
}

// Finished tracks a saved state may hold for take_finished: those of up to
// kept_updates updates (a late update re-filters that many) of a full tracker.
std::size_t most_pending_finished(const PyTracker& tracker) { return kept_updates * tracker.capacity(); }

std::unique_ptr<PyTracker> state_to_tracker(const py::tuple& state) {
  const int version = state.size() ? state[0].cast<int>() : 0;
  if (!((version == 1 && state.size() == 14) || (version == 2 && state.size() == 15) ||
        (version == 3 && state.size() == 18) || (version == 4 && state.size() == 20) ||
        (version == 5 && state.size() == 21) || (version == 6 && state.size() == 22))) {
    throw py::value_error("tracker state: not a state saved by this version of rangefuse");
  }
  const double max_delay = version >= 4 ? state[19].cast<double>() : 0.0;  // older: no late updates
  auto tracker = std::make_unique<PyTracker>(options_from(state[1].cast<py::tuple>()), state[2].cast<py::ssize_t>(),
                                             state[3].cast<std::size_t>(), max_delay);
  const py::tuple clock_values = state[4].cast<py::tuple>();
  if (clock_values.size() != 3) throw py::value_error("tracker state: the clock needs (time, started, next id)");
  const TrackerClock<double> clock{clock_values[0].cast<double>(), clock_values[1].cast<bool>(),
                                   clock_values[2].cast<std::uint32_t>()};
  using Ints = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  if (saved_length(state[5]) > tracker->capacity()) {
    throw py::value_error("tracker state: " + std::to_string(saved_length(state[5])) +
                          " tracks, more than its capacity of " + std::to_string(tracker->capacity()));
  }
  const Ints ids(state[5]), states(state[6]), hits(state[7]), missed(state[8]), tentative_missed(state[13]);
  const Doubles x(state[9]), p(state[10]);
  const py::ssize_t k = ids.size();
  if (states.size() != k || hits.size() != k || missed.size() != k || tentative_missed.size() != k ||
      x.size() != 4 * k || p.size() != 16 * k) {
    throw py::value_error("tracker state: the track arrays differ in length");
  }
  std::vector<TrackRecord<double>> records(static_cast<std::size_t>(k));
  for (py::ssize_t i = 0; i < k; ++i) {
    TrackRecord<double>& r = records[static_cast<std::size_t>(i)];
    const auto in_range = [](std::int64_t v, std::int64_t most) { return v >= 0 && v <= most; };
    const std::int64_t counts_most = std::numeric_limits<int>::max();
    if (!in_range(ids.data()[i], 0xffffffffLL) || !in_range(states.data()[i], 2) ||
        !in_range(hits.data()[i], counts_most) || !in_range(missed.data()[i], counts_most) ||
        !in_range(tentative_missed.data()[i], counts_most)) {
      throw py::value_error("tracker state: a track's id, state (0, 1 or 2) or counts are out of range");
    }
    r.id = static_cast<std::uint32_t>(ids.data()[i]);
    r.state = static_cast<TrackState>(states.data()[i]);
    r.hits = static_cast<int>(hits.data()[i]), r.missed = static_cast<int>(missed.data()[i]);
    r.tentative_missed = static_cast<int>(tentative_missed.data()[i]);
    std::copy(x.data() + 4 * i, x.data() + 4 * i + 4, r.x);
    std::copy(p.data() + 16 * i, p.data() + 16 * i + 16, r.p);
  }
  if (version >= 3) restore_models(state, records);
  if (version >= 4) restore_heights(state, records);
  if (version >= 5) restore_boxes(state, records);
  if (version >= 6) restore_biases(state, records);
  const std::size_t keep = tracker->keep_history();
  std::vector<FinishedHistory> finished =
      histories_from(state[12].cast<py::list>(), most_pending_finished(*tracker), keep);
  std::vector<NoiseSource<double>> noise;
  if (version >= 2) {
    const py::list sources = state[14].cast<py::list>();
    if (sources.size() > max_noise_sources) throw py::value_error("tracker state: too many noise sources");
    for (py::handle n : sources) noise.push_back(noise_from(n.cast<py::tuple>()));
  }
  Histories live = live_histories_from(state[11].cast<py::list>(), records, *tracker);
  tracker->restore(records, clock, noise, std::move(live), std::move(finished));
  return tracker;
}

// A tracker from a saved state, or a ValueError saying what in it is wrong:
// every field is checked, and every size before anything of that size is
// allocated (a state's values of the wrong type are a ValueError too, not
// pybind11's RuntimeError).
std::unique_ptr<PyTracker> set_state(const py::tuple& state) {
  try {
    return state_to_tracker(state);
  } catch (const py::cast_error& e) {
    throw py::value_error(std::string("tracker state: a value of the wrong type (") + e.what() + ")");
  } catch (py::error_already_set& e) {  // numpy's conversions: a value that is no number, or of no length
    if (!e.matches(PyExc_ValueError) && !e.matches(PyExc_TypeError)) throw;
    const std::string message = e.what();
    if (message.rfind("tracker state", 0) == 0) throw;
    throw py::value_error("tracker state: a value of the wrong type (" + message + ")");
  }
}

}  // namespace

SecondPass::SecondPass(py::handle obj, py::ssize_t n) : obj_(obj) {
  if (obj.is_none()) return;
  const py::array array = py::array::ensure(obj);
  if (!array || array.dtype().kind() != 'b' || array.ndim() != 1 || array.shape(0) != n) {
    throw py::value_error("second_pass must be a boolean array of shape (N,) with N = " + std::to_string(n) +
                          " (True: a low-score row), or None");
  }
  mask_ = py::array_t < std::uint8_t, py::array::c_style | py::array::forcecast > (array);
}

PyTracker::PyTracker(const TrackerOptions<double>& o, py::ssize_t capacity, std::size_t keep_history, double max_delay)
    : keep_history_(keep_history) {
  if (capacity < 1) throw py::value_error("capacity must be >= 1, got " + std::to_string(capacity));
  core_ = make_tracker(static_cast<std::size_t>(capacity));
  raise_if_failed(core_->reset(o, max_delay));
}

void PyTracker::restore(const std::vector<TrackRecord<double>>& records, const TrackerClock<double>& clock,
                        const std::vector<NoiseSource<double>>& noise, Histories histories,
                        std::vector<FinishedHistory> finished) {
  const std::lock_guard<ForkSafeMutex> lock(mutex_);
  raise_if_failed(core_->restore(records, clock));
  raise_if_failed(core_->restore_noise(noise));
  histories_ = std::move(histories);
  finished_ = std::move(finished);
}

std::vector<TrackView<double>> PyTracker::views() const {
  std::vector<TrackView<double>> out(core_->size());
  core_->views(out.data());
  return out;
}

Status PyTracker::update_rows(const TrackerRows& rows, std::size_t n, double t, double fallback_variance,
                              std::int64_t* ids) {
  const std::lock_guard<ForkSafeMutex> lock(mutex_);
  observations_.resize(n);
  const double* xy = rows.xy;
  for (std::size_t i = 0; i < n; ++i) {
    const auto source = static_cast<std::uint32_t>(rows.sources ? rows.sources[i] : 0);
    const double* row_cov = rows.cov ? rows.cov + 4 * i : nullptr;
    const double* row_bias = rows.bias ? rows.bias + 4 * i : nullptr;
    PositionObservation<double>& z = observations_[i];
    z = tracker_observation(xy[2 * i], xy[2 * i + 1], row_cov, row_bias, source, fallback_variance);
    z.second_pass = rows.second_pass && rows.second_pass[i];
    if (rows.height && rows.height_sigma) {
      z.height = rows.height[i], z.height_var = rows.height_sigma[i] * rows.height_sigma[i];
    }
    if (rows.boxes) z.box = {rows.boxes[4 * i], rows.boxes[4 * i + 1], rows.boxes[4 * i + 2], rows.boxes[4 * i + 3]};
  }
  const Status status = core_->update(observations_.data(), n, t, ids);
  if (status == Status::too_late) std::fill(ids, ids + n, std::int64_t{-1});
  if (status != Status::ok) return status;
  for (std::size_t i = 0; i < n; ++i) {
    if (ids[i] < 0) continue;
    TrackHistory& h = history_of(ids[i]);
    if (keep_history_ == 0) continue;
    if (h.points.size() == keep_history_) h.points.pop_front();
    auto at = h.points.end();  // a late update's point goes where its time puts it
    while (at != h.points.begin() && std::prev(at)->t > t) --at;
    h.points.insert(at, {t, xy[2 * i], xy[2 * i + 1]});
  }
  retire_deleted();
  return Status::ok;
}

const TrackHistory* find_history(const Histories& h, std::int64_t id) {
  const auto it = std::lower_bound(h.begin(), h.end(), id, [](const auto& e, std::int64_t v) { return e.first < v; });
  return it != h.end() && it->first == id ? &it->second : nullptr;
}

// Track id's history, made empty where it has none; a new track's id is
// above every other, so it joins at the end. The entry after the last one
// found is tried first: rows often come in the order of their tracks' ids.
TrackHistory& PyTracker::history_of(std::int64_t id) {
  if (history_hint_ < histories_.size() && histories_[history_hint_].first == id) {
    return histories_[history_hint_++].second;
  }
  if (histories_.empty() || histories_.back().first < id) {
    history_hint_ = histories_.size() + 1;
    return histories_.emplace_back(id, TrackHistory{}).second;
  }
  const auto below = [](const auto& e, std::int64_t v) { return e.first < v; };
  auto it = std::lower_bound(histories_.begin(), histories_.end(), id, below);
  if (it == histories_.end() || it->first != id) it = histories_.emplace(it, id, TrackHistory{});  // re-issued id
  history_hint_ = static_cast<std::size_t>(it - histories_.begin()) + 1;
  return it->second;
}

// Histories of tracks no longer live become finished (oldest track first), with the state they last had.
// A merge of the live tracks, sorted by id, with the histories, kept by id.
void PyTracker::retire_deleted() {
  live_.clear();
  core_->live_states(&live_);
  const auto by_id = [](const LiveTrack& a, const LiveTrack& b) { return a.id < b.id; };
  if (!std::is_sorted(live_.begin(), live_.end(), by_id)) std::sort(live_.begin(), live_.end(), by_id);
  auto live = live_.begin();
  auto kept = histories_.begin();
  for (auto& entry : histories_) {
    while (live != live_.end() && live->id < entry.first) ++live;
    if (live != live_.end() && live->id == entry.first) {
      entry.second.state = live->state;
      if (&*kept != &entry) *kept = std::move(entry);
      ++kept;
      continue;
    }
    finished_.push_back({entry.first, std::move(entry.second)});
  }
  histories_.erase(kept, histories_.end());
}

// Late updates re-filtered in (or refused), under the tracker's lock.
std::uint32_t late_count(const PyTracker& tracker, bool refused) {
  const std::lock_guard<ForkSafeMutex> lock(tracker.mutex());
  return refused ? tracker.core().refused() : tracker.core().late();
}

void bind_tracker(py::module_& m) {
  py::class_<PyTracker>(m, "_KalmanTracker", "The C++ IMM Kalman tracker behind rangefuse.Tracker (tracker.hpp).")
      .def(py::init([](double accel_sigma, double gate, double max_distance, int n_init, int max_missed,
                       double initial_speed_sigma, py::ssize_t capacity, std::size_t keep_history, int tentative_misses,
                       bool adapt_noise, int noise_window, double manoeuvre_sigma, double manoeuvre_rate, bool size_cue,
                       double max_delay, double iou_weight) {
             TrackerOptions<double> o;
             o.accel_sigma = accel_sigma, o.gate_probability = gate, o.max_distance = max_distance;
             o.n_init = n_init, o.max_missed = max_missed, o.initial_speed_sigma = initial_speed_sigma;
             o.tentative_misses = tentative_misses, o.adapt_noise = adapt_noise, o.noise_window = noise_window;
             o.manoeuvre_sigma = manoeuvre_sigma, o.manoeuvre_rate = manoeuvre_rate, o.size_cue = size_cue;
             o.iou_weight = iou_weight;
             return std::make_unique<PyTracker>(o, capacity, keep_history, max_delay);
           }),
           py::arg("accel_sigma"), py::arg("gate"), py::arg("max_distance"), py::arg("n_init"), py::arg("max_missed"),
           py::arg("initial_speed_sigma"), py::arg("capacity"), py::arg("keep_history"), py::arg("tentative_misses"),
           py::arg("adapt_noise"), py::arg("noise_window"), py::arg("manoeuvre_sigma"), py::arg("manoeuvre_rate"),
           py::arg("size_cue") = true, py::arg("max_delay") = 0.0, py::arg("iou_weight") = 0.0)
      .def("update", &update, py::arg("xy"), py::arg("cov"), py::arg("t"), py::arg("fallback_variance"),
           py::arg("sources") = py::none(), py::arg("second_pass") = py::none(), py::arg("height") = py::none(),
           py::arg("height_sigma") = py::none(), py::arg("boxes") = py::none(), py::arg("bias") = py::none())
      .def("consistency", &consistency)
      .def("tracks", &tracks)
      .def("histories", &histories, py::arg("min_length") = 1)
      .def("take_finished", &take_finished)
      .def("row_states", &row_states, py::arg("ids"))
      .def_property_readonly("gate_d2", &PyTracker::gate)
      .def_property_readonly("max_delay", [](const PyTracker& t) { return t.core().max_delay(); })
      .def_property_readonly("late", [](const PyTracker& t) { return late_count(t, false); })
      .def_property_readonly("refused", [](const PyTracker& t) { return late_count(t, true); })
      .def_property_readonly("capacity", &PyTracker::capacity)
      .def_property_readonly("keep_history", &PyTracker::keep_history)
      .def(py::pickle(&get_state, &set_state));
}

}  // namespace rangefuse::bindings
