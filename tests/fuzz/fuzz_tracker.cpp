// libFuzzer harness for tracker.hpp: random options and a stream of updates
// with random observations (NaN, huge and tiny variances from 1e-12 to 1e300,
// correlated and indefinite covariances) and gaps from 0 to 1e10 s. Checks,
// beyond ASan and UBSan: every update at a non-decreasing time succeeds; the
// ids of one update are distinct and (in sequence) belong to live tracks; live tracks never
// exceed the capacity and their ids are distinct; every live track's
// covariance is finite, symmetric and positive definite; a refused time
// changes nothing. The updates go through a ReorderingTracker: an earlier
// time is re-filtered in (ok) or refused (too_late) by its max_delay.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "rangefuse/tracker.hpp"

using rangefuse::PositionObservation;
using rangefuse::ReorderingTracker;
using rangefuse::Status;
using rangefuse::TrackerOptions;
using rangefuse::TrackView;
using rangefuse::fuzz::Reader;
using rangefuse::fuzz::require;

namespace {

constexpr std::size_t capacity = 8;
using Tracker = ReorderingTracker<capacity, capacity, 4, double>;

// P finite and symmetric, with positive variances and positive LDL^T pivots
// of its correlation matrix (scaled: no product overflows at 1e300).
bool positive_definite(const double* p) {
  double sd[4], l[16]{}, d[4];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      if (!std::isfinite(p[i * 4 + j]) || p[i * 4 + j] != p[j * 4 + i]) return false;
    }
    if (!(p[i * 4 + i] > 0)) return false;
    sd[i] = std::sqrt(p[i * 4 + i]);
  }
  for (int j = 0; j < 4; ++j) {
    double djj = 1.0;
    for (int m = 0; m < j; ++m) djj -= l[j * 4 + m] * l[j * 4 + m] * d[m];
    if (!(djj > 0)) return false;
    d[j] = djj;
    for (int i = j + 1; i < 4; ++i) {
      double lij = p[i * 4 + j] / sd[i] / sd[j];
      for (int m = 0; m < j; ++m) lij -= l[i * 4 + m] * l[j * 4 + m] * d[m];
      l[i * 4 + j] = lij / djj;
    }
  }
  return true;
}

PositionObservation<double> observation(Reader& in) {
  const std::uint8_t kind = in.take<std::uint8_t>();
  const double x = kind < 8 ? std::nan("") : in.in(-50, 50), y = in.in(-50, 50);
  const double xx = in.magnitude(-12, 300), yy = kind < 40 ? xx : in.magnitude(-12, 300);
  const double rho = kind < 120 ? 0.0 : in.in(-1.2, 1.2);  // |rho| > 1: indefinite, must be refused
  const auto source = static_cast<std::uint32_t>(in.take<std::uint8_t>() % 11);  // more masks than adapt
  PositionObservation<double> z{x, y, xx, rho * std::sqrt(xx) * std::sqrt(yy), yy, source};
  const std::uint8_t size = in.take<std::uint8_t>();  // the size cue: none, any height, any variance
  if (size >= 64) z.height = in.in(-5, 5), z.height_var = size < 200 ? in.magnitude(-12, 300) : in.in(-1, 1);
  const std::uint8_t box = in.take<std::uint8_t>();  // the overlap cue: none, any box (inverted, empty, far)
  if (box >= 64) {
    const double x1 = in.in(-1e4, 1e4), y1 = in.in(-1e4, 1e4);
    z.box = {x1, y1, box < 128 ? x1 : x1 + in.in(-10, 1e3), box < 240 ? y1 + in.in(-10, 1e3) : std::nan("")};
  }
  const std::uint8_t shared = in.take<std::uint8_t>();  // a bias: none, a share of the covariance, more, bad
  if (shared >= 96) {
    z.bias_xx = in.in(-0.2, 1.2) * xx, z.bias_yy = in.in(-0.2, 1.2) * yy;
    z.bias_xy = shared < 224 ? in.in(-1.0, 1.0) * std::sqrt(std::fabs(z.bias_xx * z.bias_yy)) : std::nan("");
  }
  return z;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  TrackerOptions<double> o;
  o.accel_sigma = in.magnitude(-3, 2), o.gate_probability = in.in(0.01, 0.999999);
  o.n_init = 1 + in.take<std::uint8_t>() % 4, o.max_missed = in.take<std::uint8_t>() % 6;
  o.initial_speed_sigma = in.magnitude(-2, 2);
  const std::uint8_t adapt = in.take<std::uint8_t>();
  o.adapt_noise = adapt % 2 == 0, o.noise_window = 1 + adapt % 50;
  const std::uint8_t motion = in.take<std::uint8_t>();  // IMM or one model, its noise and switch rate
  o.manoeuvre_sigma = motion < 32 ? 0.0 : in.magnitude(-3, 3), o.manoeuvre_rate = in.magnitude(-3, 2);
  o.size_cue = motion % 2 == 0;
  o.iou_weight = motion % 4 < 2 ? 0.0 : in.magnitude(-3, 5);
  static Tracker reordering;  // large: not on the stack
  const double max_delay = in.take<std::uint8_t>() < 64 ? 0.0 : in.magnitude(-3, 3);
  require(reordering.reset(o, max_delay) == Status::ok);
  const auto& tracker = reordering.tracker();
  double t = 0;
  PositionObservation<double> z[capacity];
  std::int64_t ids[capacity];
  while (in.size > 4) {
    const std::uint8_t gap = in.take<std::uint8_t>();
    const bool late = gap >= 240;  // an earlier time: re-filtered in, or refused and changing nothing
    const double when = late ? t - std::pow(10.0, -4.0 + (gap - 240) / 3.0) : t;
    if (!late) t += gap < 16 ? 0.0 : std::pow(10.0, -6.0 + 16.0 * (gap - 16) / 224.0);
    const std::size_t n = in.take<std::uint8_t>() % (capacity + 1);
    for (std::size_t i = 0; i < n; ++i) z[i] = observation(in);
    const std::size_t before = tracker.size();
    const std::uint32_t refused = reordering.refused();
    const Status status = reordering.update(z, n, late ? when : t, ids);
    require(status == Status::ok || (late && status == Status::too_late));
    if (status == Status::too_late) {
      require(tracker.size() == before && reordering.refused() == refused + 1);
      continue;
    }
    std::uint32_t live[capacity];
    std::size_t count = 0;
    tracker.for_each([&](const TrackView<double>& v) {
      require(count < capacity);
      for (std::size_t j = 0; j < count; ++j) require(live[j] != v.id);
      live[count++] = v.id;
      require(positive_definite(v.p));
      require(std::isfinite(v.bias[0]) && std::isfinite(v.bias[1]) && std::isfinite(v.bias[2]));
      require(v.bias[0] >= 0 && v.bias[2] >= 0);
      require((std::isnan(v.height) && std::isnan(v.height_var)) ||
              (std::isfinite(v.height) && std::isfinite(v.height_var) && v.height_var > 0));
      const rangefuse::Box<double>& b = v.box;
      require((std::isnan(b.x1) && std::isnan(b.y1) && std::isnan(b.x2) && std::isnan(b.y2)) ||
              (b.well_formed() && b.area() > 0));
    });
    require(count == tracker.size());
    std::size_t sources = 0;
    tracker.for_each_noise_source([&](const rangefuse::NoiseSource<double>& a) {
      ++sources;
      for (int k = 0; k < 2; ++k) require(a.scale[k] >= o.noise_scale_min && a.scale[k] <= o.noise_scale_max);
      require(std::isfinite(a.mean_nis) && a.mean_nis >= 0);
    });
    require(sources <= rangefuse::max_noise_sources);
    for (std::size_t i = 0; i < n; ++i) {
      if (ids[i] < 0) continue;
      bool alive = false;  // a late update's track may end in the updates applied after it again
      for (std::size_t j = 0; j < count; ++j) alive = alive || live[j] == ids[i];
      require(alive || late);
      for (std::size_t j = 0; j < i; ++j) require(ids[j] != ids[i]);
    }
  }
  return 0;
}
