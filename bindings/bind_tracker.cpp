// KalmanTracker (tracker.hpp) for Python: the filter, the association and the
// tracks' histories in C++ with the GIL released; rangefuse.tracker.Tracker
// keeps the finished tracks it was handed and the callback. The state pickles
// (py::pickle): options, clock, every live track's filter state and history.
#include <algorithm>
#include <cmath>
#include <cstring>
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
  std::vector<KeptUpdate> kept() const override {
    std::vector<KeptUpdate> out;
    core_.for_each_kept(
        [&](double t, const PositionObservation<double>* z, std::size_t n) { out.push_back({t, {z, z + n}}); });
    return out;
  }
  std::optional<SavedFilter> state_before_kept() const override {
    const auto* state = core_.state_before_kept();
    if (state == nullptr) return std::nullopt;
    SavedFilter saved;
    Filter::for_each_record_of(*state, [&](const TrackRecord<double>& r) { saved.records.push_back(r); });
    saved.clock = Filter::clock_of(*state);
    Filter::for_each_noise_source_of(*state, [&](const NoiseSource<double>& n) { saved.noise.push_back(n); });
    return saved;
  }
  Status replay(const PositionObservation<double>* z, std::size_t n, double t) override {
    std::vector<std::int64_t> ids(n);
    return core_.replay(z, n, t, ids.data());
  }

 private:
  using Filter = KalmanTracker<Capacity, Capacity, double>;
  const Filter& filter() const { return core_.tracker(); }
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

// A list of records as arrays, one row per track: (ids, states, hits, missed,
// x (K, 4), p (K, 4, 4), tentative_missed, model_x (K, 2, 4), model_p (K, 2,
// 4, 4), mu (K, 2), height (K, 2) as (height, variance), box (K, 9), bias (K, 3)).
py::tuple record_arrays(const std::vector<TrackRecord<double>>& records) {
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
  return py::make_tuple(ids, states, hits, missed, x, p, tentative_missed, model_x, model_p, mu, height, box, bias);
}

py::tuple clock_tuple(const TrackerClock<double>& clock) {
  return py::make_tuple(clock.time, clock.started, clock.next_id);
}

py::list noise_list(const std::vector<NoiseSource<double>>& sources) {
  py::list out;
  for (const NoiseSource<double>& n : sources) out.append(noise_tuple(n));
  return out;
}

// The values of one kept observation (PositionObservation), kept_values of them.
constexpr py::ssize_t kept_values = 16;

// The kept updates (tracker.hpp, ReorderingTracker::for_each_kept) and the
// filter's state before the oldest: (clock, record arrays, noise, [(t, z (n,
// kept_values))]), or None when none is kept.
py::object kept_state(const AnyTracker& core) {
  const std::optional<SavedFilter> base = core.state_before_kept();
  if (!base) return py::none();
  py::list frames;
  for (const KeptUpdate& u : core.kept()) {
    py::array_t<double> z({static_cast<py::ssize_t>(u.z.size()), kept_values});
    double* out = z.mutable_data();
    for (const PositionObservation<double>& o : u.z) {
      const double values[kept_values] = {
          o.x,       o.y,          o.xx,     o.xy,     o.yy,     double(o.source), double(o.second_pass),
          o.height,  o.height_var, o.box.x1, o.box.y1, o.box.x2, o.box.y2,         o.bias_xx,
          o.bias_xy, o.bias_yy};
      out = std::copy(values, values + kept_values, out);
    }
    frames.append(py::make_tuple(u.t, z));
  }
  return py::make_tuple(clock_tuple(base->clock), record_arrays(base->records), noise_list(base->noise), frames);
}

// The whole state as picklable values (see set_state). Version 7 is version
// 6's and, at [22], the kept updates with the state before them (kept_state).
py::tuple get_state(const PyTracker& tracker) {
  const std::lock_guard<ForkSafeMutex> lock(tracker.mutex());
  const AnyTracker& core = tracker.core();
  const TrackerOptions<double>& o = core.options();
  const py::tuple r = record_arrays(core.records());
  py::list histories, finished;
  for (const auto& [id, h] : tracker.histories()) histories.append(finished_tuple({id, h}));
  for (const FinishedHistory& f : tracker.pending_finished()) finished.append(finished_tuple(f));
  const py::tuple options =
      py::make_tuple(o.accel_sigma, o.gate_probability, o.max_distance, o.n_init, o.max_missed, o.initial_speed_sigma,
                     o.tentative_misses, o.adapt_noise, o.noise_window, o.noise_scale_min, o.noise_scale_max,
                     o.manoeuvre_sigma, o.manoeuvre_rate, o.size_cue, o.iou_weight);
  return py::make_tuple(7, options, tracker.capacity(), tracker.keep_history(), clock_tuple(core.clock()), r[0], r[1],
                        r[2], r[3], r[4], r[5], histories, finished, r[6], noise_list(core.noise_sources()), r[7], r[8],
                        r[9], r[10], core.max_delay(), r[11], r[12], kept_state(core));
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

// The arrays of record_arrays, as a state of `version` holds them (absent: None).
struct SavedRecordArrays {
  py::object ids, states, hits, missed, x, p, tentative_missed, model_x, model_p, mu, height, box, bias;
};

SavedRecordArrays record_arrays_of(const py::tuple& state, int version) {
  const auto at = [&](int k, int since) { return version >= since ? py::object(state[k]) : py::object(py::none()); };
  return {state[5],  state[6],  state[7],  state[8],  state[9],  state[10], state[13],
          at(15, 3), at(16, 3), at(17, 3), at(18, 4), at(20, 5), at(21, 6)};
}

SavedRecordArrays record_arrays_of(const py::tuple& r) {
  if (r.size() != 13) throw py::value_error("tracker state: a list of tracks needs 13 arrays");
  return {r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10], r[11], r[12]};
}

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

// arrays[k] as doubles of `per_track` values per track (None: absent, null).
std::optional<Doubles> per_track(const py::object& array, py::ssize_t tracks, py::ssize_t per_track) {
  if (array.is_none()) return std::nullopt;
  Doubles values(array);
  if (values.size() != per_track * tracks) throw py::value_error("tracker state: the track arrays differ in length");
  return values;
}

// The records of saved arrays, of at most `capacity` tracks, each field
// checked before anything of its size is copied (the core checks the values).
// Fields a state's version does not have keep their defaults: older IMM
// states start both models from the estimate (mu zero), and heights, boxes
// and biases are unknown.
std::vector<TrackRecord<double>> records_from(const SavedRecordArrays& a, std::size_t capacity) {
  if (saved_length(a.ids) > capacity) {
    throw py::value_error("tracker state: " + std::to_string(saved_length(a.ids)) +
                          " tracks, more than its capacity of " + std::to_string(capacity));
  }
  using Ints = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  const Ints ids(a.ids), states(a.states), hits(a.hits), missed(a.missed), tentative_missed(a.tentative_missed);
  const py::ssize_t k = ids.size();
  if (states.size() != k || hits.size() != k || missed.size() != k || tentative_missed.size() != k) {
    throw py::value_error("tracker state: the track arrays differ in length");
  }
  const Doubles x = *per_track(a.x, k, 4), p = *per_track(a.p, k, 16);
  const auto model_x = per_track(a.model_x, k, 8), model_p = per_track(a.model_p, k, 32), mu = per_track(a.mu, k, 2);
  const auto height = per_track(a.height, k, 2), box = per_track(a.box, k, box_state_size);
  const auto bias = per_track(a.bias, k, 3);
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
    if (model_x) {
      std::copy(model_x->data() + 8 * i, model_x->data() + 8 * i + 8, &r.model_x[0][0]);
      std::copy(model_p->data() + 32 * i, model_p->data() + 32 * i + 32, &r.model_p[0][0]);
      std::copy(mu->data() + 2 * i, mu->data() + 2 * i + 2, r.mu);
    }
    if (height) r.height = height->data()[2 * i], r.height_var = height->data()[2 * i + 1];
    if (box) box_state_from(box->data() + box_state_size * i, r);
    if (bias) std::copy(bias->data() + 3 * i, bias->data() + 3 * i + 3, r.bias);
  }
  return records;
}

TrackerClock<double> clock_from(py::handle obj) {
  const py::tuple values = obj.cast<py::tuple>();
  if (values.size() != 3) throw py::value_error("tracker state: the clock needs (time, started, next id)");
  return {values[0].cast<double>(), values[1].cast<bool>(), values[2].cast<std::uint32_t>()};
}

std::vector<NoiseSource<double>> noise_from_list(py::handle obj) {
  const py::list sources = obj.cast<py::list>();
  if (sources.size() > max_noise_sources) throw py::value_error("tracker state: too many noise sources");
  std::vector<NoiseSource<double>> noise;
  for (py::handle n : sources) noise.push_back(noise_from(n.cast<py::tuple>()));
  return noise;
}

// The kept updates of a version-7 state (kept_state), checked: at most
// kept_updates of them, each of at most `capacity` observations.
std::optional<KeptState> kept_from(py::handle obj, std::size_t capacity) {
  if (obj.is_none()) return std::nullopt;
  const py::tuple kept = obj.cast<py::tuple>();
  if (kept.size() != 4) throw py::value_error("tracker state: the kept updates need (clock, tracks, noise, updates)");
  KeptState out;
  out.base.clock = clock_from(kept[0]);
  out.base.records = records_from(record_arrays_of(kept[1].cast<py::tuple>()), capacity);
  out.base.noise = noise_from_list(kept[2]);
  const py::list frames = kept[3].cast<py::list>();
  if (frames.size() > kept_updates) throw py::value_error("tracker state: more kept updates than a tracker keeps");
  for (py::handle frame : frames) {
    const py::tuple f = frame.cast<py::tuple>();
    if (f.size() != 2 || saved_length(f[1]) > capacity) {
      throw py::value_error("tracker state: a kept update needs (t, observations) of at most capacity rows");
    }
    const Doubles z(py::reinterpret_borrow<py::object>(f[1]));
    if (z.ndim() != 2 || z.shape(1) != kept_values) {
      throw py::value_error("tracker state: a kept update's observations need shape (n, 16)");
    }
    KeptUpdate u{f[0].cast<double>(), {}};
    for (py::ssize_t i = 0; i < z.shape(0); ++i) {
      const double* v = z.data() + kept_values * i;
      if (!(v[5] >= 0 && v[5] <= 0xffffffff && v[5] == std::floor(v[5]))) {
        throw py::value_error("tracker state: a kept observation's source is not a mask");
      }
      PositionObservation<double> o{v[0], v[1], v[2], v[3], v[4], static_cast<std::uint32_t>(v[5])};
      o.second_pass = v[6] != 0, o.height = v[7], o.height_var = v[8];
      o.box = {v[9], v[10], v[11], v[12]}, o.bias_xx = v[13], o.bias_xy = v[14], o.bias_yy = v[15];
      u.z.push_back(o);
    }
    out.updates.push_back(std::move(u));
  }
  return out;
}

// Finished tracks a saved state may hold for take_finished: those of up to
// kept_updates updates (a late update re-filters that many) of a full tracker.
std::size_t most_pending_finished(const PyTracker& tracker) { return kept_updates * tracker.capacity(); }

std::unique_ptr<PyTracker> state_to_tracker(const py::tuple& state) {
  const int version = state.size() ? state[0].cast<int>() : 0;
  if (!((version == 1 && state.size() == 14) || (version == 2 && state.size() == 15) ||
        (version == 3 && state.size() == 18) || (version == 4 && state.size() == 20) ||
        (version == 5 && state.size() == 21) || (version == 6 && state.size() == 22) ||
        (version == 7 && state.size() == 23))) {
    throw py::value_error("tracker state: not a state saved by this version of rangefuse");
  }
  const double max_delay = version >= 4 ? state[19].cast<double>() : 0.0;  // older: no late updates
  auto tracker = std::make_unique<PyTracker>(options_from(state[1].cast<py::tuple>()), state[2].cast<py::ssize_t>(),
                                             state[3].cast<std::size_t>(), max_delay);
  const TrackerClock<double> clock = clock_from(state[4]);
  const std::vector<TrackRecord<double>> records = records_from(record_arrays_of(state, version), tracker->capacity());
  const std::size_t keep = tracker->keep_history();
  std::vector<FinishedHistory> finished =
      histories_from(state[12].cast<py::list>(), most_pending_finished(*tracker), keep);
  const std::vector<NoiseSource<double>> noise =
      version >= 2 ? noise_from_list(state[14]) : std::vector<NoiseSource<double>>{};
  Histories live = live_histories_from(state[11].cast<py::list>(), records, *tracker);
  const std::optional<KeptState> kept = version >= 7 ? kept_from(state[22], tracker->capacity()) : std::nullopt;
  const SavedFilter now{records, clock, noise};
  if (!tracker->restore(now, kept, std::move(live), std::move(finished)) &&
      PyErr_WarnEx(PyExc_RuntimeWarning,
                   "Tracker: the kept updates of this saved tracker did not replay to its saved state; it re-filters "
                   "late updates from its saved state on only",
                   1) != 0) {
    throw py::error_already_set();
  }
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

namespace {

bool same_bits(const double* a, const double* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }

bool same_record(const TrackRecord<double>& a, const TrackRecord<double>& b) {
  const double ha[] = {a.height,      a.height_var,  a.box.x1,      a.box.y1,      a.box.x2, a.box.y2,
                       a.box_rate.x1, a.box_rate.y1, a.box_rate.x2, a.box_rate.y2, a.box_age};
  const double hb[] = {b.height,      b.height_var,  b.box.x1,      b.box.y1,      b.box.x2, b.box.y2,
                       b.box_rate.x1, b.box_rate.y1, b.box_rate.x2, b.box_rate.y2, b.box_age};
  return a.id == b.id && a.state == b.state && a.hits == b.hits && a.missed == b.missed &&
         a.tentative_missed == b.tentative_missed && same_bits(a.x, b.x, 4) && same_bits(a.p, b.p, 16) &&
         same_bits(&a.model_x[0][0], &b.model_x[0][0], 8) && same_bits(&a.model_p[0][0], &b.model_p[0][0], 32) &&
         same_bits(a.mu, b.mu, 2) && same_bits(a.bias, b.bias, 3) && same_bits(ha, hb, 11);
}

// Whether the core's tracks and clock are `saved`'s, bit for bit (in id order).
bool holds(const AnyTracker& core, const SavedFilter& saved) {
  std::vector<TrackRecord<double>> a = core.records(), b = saved.records;
  const auto by_id = [](const TrackRecord<double>& x, const TrackRecord<double>& y) { return x.id < y.id; };
  std::sort(a.begin(), a.end(), by_id), std::sort(b.begin(), b.end(), by_id);
  const TrackerClock<double> c = core.clock();
  bool same = a.size() == b.size() && c.started == saved.clock.started && c.next_id == saved.clock.next_id &&
              same_bits(&c.time, &saved.clock.time, 1);
  for (std::size_t i = 0; same && i < a.size(); ++i) same = same_record(a[i], b[i]);
  return same;
}

}  // namespace

bool PyTracker::replay(const KeptState& kept) {
  raise_if_failed(core_->restore(kept.base.records, kept.base.clock));
  raise_if_failed(core_->restore_noise(kept.base.noise));
  for (const KeptUpdate& u : kept.updates) {
    if (core_->replay(u.z.data(), u.z.size(), u.t) != Status::ok) return false;
  }
  return true;
}

bool PyTracker::restore(const SavedFilter& now, const std::optional<KeptState>& kept, Histories histories,
                        std::vector<FinishedHistory> finished) {
  const std::lock_guard<ForkSafeMutex> lock(mutex_);
  const bool replayed = kept && replay(*kept) && holds(*core_, now);
  if (!replayed) {
    raise_if_failed(core_->restore(now.records, now.clock));
    raise_if_failed(core_->restore_noise(now.noise));
  }
  histories_ = std::move(histories);
  finished_ = std::move(finished);
  return replayed || !kept;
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
