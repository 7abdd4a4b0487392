// KalmanTracker: one filter step against the textbook equations computed here
// with plain 4x4 matrices, convergence on a constant-velocity target, crossing
// targets keeping their identities, track states and capacity.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "catch_compat.hpp"
#include "rangefuse/tracker.hpp"

using rangefuse::KalmanTracker;
using rangefuse::PositionObservation;
using rangefuse::Status;
using rangefuse::TrackerOptions;
using rangefuse::TrackState;
using rangefuse::TrackView;

namespace {

using M4 = std::array<double, 16>;

M4 mul(const M4& a, const M4& b) {
  M4 c{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) c[i * 4 + j] += a[i * 4 + k] * b[k * 4 + j];
  return c;
}

M4 transpose(const M4& a) {
  M4 t{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) t[i * 4 + j] = a[j * 4 + i];
  return t;
}

template <class Tracker>
std::vector<TrackView<double>> tracks_of(const Tracker& tracker) {
  std::vector<TrackView<double>> out;
  tracker.for_each([&](const TrackView<double>& v) { out.push_back(v); });
  return out;
}

PositionObservation<double> at(double x, double y, double sigma = 0.1) {
  return {x, y, sigma * sigma, 0.0, sigma * sigma};
}

}  // namespace

TEST_CASE("one predict and update step equals the textbook Kalman equations", "[tracker]") {
  TrackerOptions<double> o;
  o.accel_sigma = 0.7, o.initial_speed_sigma = 2.0, o.manoeuvre_sigma = 0.0;  // one model: no IMM
  auto made = KalmanTracker<4, 4, double>::create(o);
  REQUIRE(made.ok());
  auto tracker = made.value;
  const PositionObservation<double> z0{1.0, 2.0, 0.04, 0.01, 0.09}, z1{1.3, 1.8, 0.05, -0.02, 0.08};
  std::int64_t id = -2;
  REQUIRE(tracker.update(&z0, 1, 0.0, &id) == Status::ok);
  CHECK(id == 0);
  REQUIRE(tracker.update(&z1, 1, 0.5, &id) == Status::ok);
  CHECK(id == 0);
  // Reference: x0 = (z0, 0, 0), P0 = diag-blocks(R0, 4 I); F, Q for dt = 0.5; H = [I 0].
  const double dt = 0.5, q = 0.49;
  M4 p0{0.04, 0.01, 0, 0, 0.01, 0.09, 0, 0, 0, 0, 4, 0, 0, 0, 0, 4};
  M4 f{1, 0, dt, 0, 0, 1, 0, dt, 0, 0, 1, 0, 0, 0, 0, 1};
  M4 p = mul(mul(f, p0), transpose(f));
  const double qpp = q * std::pow(dt, 4) / 4, qpv = q * std::pow(dt, 3) / 2, qvv = q * dt * dt;
  p[0] += qpp, p[5] += qpp, p[10] += qvv, p[15] += qvv, p[2] += qpv, p[8] += qpv, p[7] += qpv, p[13] += qpv;
  const double x[4] = {1.0, 2.0, 0.0, 0.0};
  const double sxx = p[0] + 0.05, sxy = p[1] - 0.02, syy = p[5] + 0.08, det = sxx * syy - sxy * sxy;
  const double si[4] = {syy / det, -sxy / det, -sxy / det, sxx / det};
  double k[8];
  for (int r = 0; r < 4; ++r) {
    k[r * 2] = p[r * 4] * si[0] + p[r * 4 + 1] * si[2];
    k[r * 2 + 1] = p[r * 4] * si[1] + p[r * 4 + 1] * si[3];
  }
  const double res[2] = {1.3 - x[0], 1.8 - x[1]};
  const auto tracks = tracks_of(tracker);
  REQUIRE(tracks.size() == 1);
  const double got[4] = {tracks[0].x, tracks[0].y, tracks[0].vx, tracks[0].vy};
  for (int r = 0; r < 4; ++r) CHECK(got[r] == Approx(x[r] + k[r * 2] * res[0] + k[r * 2 + 1] * res[1]).margin(1e-12));
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double expected = p[r * 4 + c] - k[r * 2] * p[c] - k[r * 2 + 1] * p[4 + c];
      CHECK(tracks[0].p[r * 4 + c] == Approx(expected).margin(1e-12));
    }
  }
}

TEST_CASE("an observation's bias is left out of the filter and carried by its track", "[tracker]") {
  TrackerOptions<double> o;
  o.accel_sigma = 0.7, o.initial_speed_sigma = 2.0, o.manoeuvre_sigma = 0.0, o.adapt_noise = false;
  auto plain = KalmanTracker<4, 4, double>::create(o).value, biased = plain;
  const PositionObservation<double> z[2] = {{1.0, 2.0, 0.04, 0.01, 0.09}, {1.3, 1.8, 0.05, -0.02, 0.08}};
  const double shared[2][3] = {{0.3, 0.1, 0.2}, {0.5, -0.1, 0.25}};
  for (int k = 0; k < 2; ++k) {
    PositionObservation<double> with = z[k];
    with.xx += shared[k][0], with.xy += shared[k][1], with.yy += shared[k][2];
    with.bias_xx = shared[k][0], with.bias_xy = shared[k][1], with.bias_yy = shared[k][2];
    std::int64_t a = -2, b = -2;
    REQUIRE(plain.update(&z[k], 1, 0.5 * k, &a) == Status::ok);
    REQUIRE(biased.update(&with, 1, 0.5 * k, &b) == Status::ok);
    CHECK(a == b);
  }
  // The textbook step above, on the covariances without their bias; the track reports the last bias.
  const TrackView<double> p = tracks_of(plain).at(0), b = tracks_of(biased).at(0);
  CHECK(b.x == Approx(p.x).margin(1e-14));
  CHECK(b.vy == Approx(p.vy).margin(1e-14));
  for (int k = 0; k < 16; ++k) CHECK(b.p[k] == Approx(p.p[k]).margin(1e-14));
  for (int k = 0; k < 3; ++k) CHECK(b.bias[k] == shared[1][k]);
  for (int k = 0; k < 3; ++k) CHECK(p.bias[k] == 0.0);
  // A bias the covariance cannot hold (nothing left to filter), or not finite: the whole is filtered, no bias kept.
  for (const double bad : {0.05, std::numeric_limits<double>::quiet_NaN()}) {
    auto t = KalmanTracker<4, 4, double>::create(o).value;
    PositionObservation<double> whole = z[0];
    whole.bias_xx = bad, whole.bias_xy = 0.01, whole.bias_yy = 0.09;
    std::int64_t id = -2;
    REQUIRE(t.update(&whole, 1, 0.0, &id) == Status::ok);
    const TrackView<double> v = tracks_of(t).at(0);
    CHECK(id == 0);
    CHECK(v.p[0] == 0.04);
    CHECK(v.bias[0] == 0.0);
  }
}

TEST_CASE("a constant-velocity target: the velocity converges and the track confirms", "[tracker]") {
  TrackerOptions<double> o;
  o.n_init = 3;
  auto tracker = KalmanTracker<8, 8, double>::create(o).value;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::int64_t id = -1;
  for (int k = 0; k < 60; ++k) {
    const double t = 0.1 * k;
    const PositionObservation<double> z = at(2.0 + 1.5 * t + noise(rng), -1.0 - 0.5 * t + noise(rng), 0.05);
    REQUIRE(tracker.update(&z, 1, t, &id) == Status::ok);
    CHECK(id == 0);
    const auto tracks = tracks_of(tracker);
    REQUIRE(tracks.size() == 1);
    CHECK(tracks[0].state == (k < 2 ? TrackState::tentative : TrackState::confirmed));
  }
  const auto v = tracks_of(tracker)[0];
  CHECK(v.vx == Approx(1.5).margin(0.1));
  CHECK(v.vy == Approx(-0.5).margin(0.1));
}

TEST_CASE("two crossing targets keep their identities", "[tracker]") {
  auto tracker = KalmanTracker<8, 8, double>::create(TrackerOptions<double>{}).value;
  std::int64_t ids[2];
  std::int64_t first[2] = {-1, -1};
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.1 * k;
    const PositionObservation<double> z[2] = {at(10.0, -2.0 + t, 0.05), at(10.0, 2.0 - t, 0.05)};  // cross at t = 2
    REQUIRE(tracker.update(z, 2, t, ids) == Status::ok);
    if (k == 0) first[0] = ids[0], first[1] = ids[1];
    CHECK(ids[0] == first[0]);
    CHECK(ids[1] == first[1]);
  }
}

TEST_CASE("states: coasting while missed, deleted after max_missed, tentative tracks survive one miss", "[tracker]") {
  TrackerOptions<double> o;
  o.n_init = 2, o.max_missed = 2;
  auto tracker = KalmanTracker<4, 4, double>::create(o).value;
  std::int64_t id;
  const PositionObservation<double> z = at(5.0, 0.0);
  tracker.update(&z, 1, 0.0, &id);
  tracker.update(&z, 1, 0.1, &id);
  CHECK(tracks_of(tracker)[0].state == TrackState::confirmed);
  tracker.update(nullptr, 0, 0.2, &id);
  CHECK(tracks_of(tracker)[0].state == TrackState::coasting);
  tracker.update(nullptr, 0, 0.3, &id);
  CHECK(tracker.size() == 1);
  tracker.update(nullptr, 0, 0.4, &id);
  CHECK(tracker.size() == 0);  // 3 misses > max_missed
  tracker.update(&z, 1, 0.5, &id);
  CHECK(tracks_of(tracker)[0].state == TrackState::tentative);
  tracker.update(nullptr, 0, 0.6, &id);  // one miss inside the confirmation window: still tentative
  REQUIRE(tracker.size() == 1);
  CHECK(tracks_of(tracker)[0].state == TrackState::tentative);
  tracker.update(nullptr, 0, 0.7, &id);  // a second: deleted
  CHECK(tracker.size() == 0);
  o.tentative_misses = 0;  // DeepSORT's rule: a tentative track dies on its first miss
  auto strict = KalmanTracker<4, 4, double>::create(o).value;
  strict.update(&z, 1, 0.0, &id);
  strict.update(nullptr, 0, 0.1, &id);
  CHECK(strict.size() == 0);
  o.tentative_misses = -1;
  CHECK(KalmanTracker<4, 4, double>::create(o).status == Status::invalid_tracker_options);
}

TEST_CASE("capacity, bad observations and bad arguments", "[tracker]") {
  auto tracker = KalmanTracker<2, 4, double>::create(TrackerOptions<double>{}).value;
  const PositionObservation<double> z[4] = {at(1, 0), at(5, 0), at(9, 0), {std::nan(""), 0, 1, 0, 1}};
  std::int64_t ids[4];
  REQUIRE(tracker.update(z, 4, 0.0, ids) == Status::ok);
  CHECK(ids[0] == 0);
  CHECK(ids[1] == 1);
  CHECK(ids[2] == -1);  // no room
  CHECK(ids[3] == -1);  // NaN observation
  CHECK(tracker.update(z, 4, -1.0, ids) == Status::invalid_time);
  PositionObservation<double> many[5];
  std::int64_t many_ids[5];
  CHECK(tracker.update(many, 5, 1.0, many_ids) == Status::too_many_observations);
  TrackerOptions<double> bad;
  bad.gate_probability = 1.0;
  CHECK(KalmanTracker<2, 2, double>::create(bad).status == Status::invalid_tracker_options);
  CHECK(KalmanTracker<2, 2, double>::create(TrackerOptions<double>{}).value.gate() == Approx(-2 * std::log(1 - 0.997)));
}

TEST_CASE("a restored tracker continues exactly as the original", "[tracker]") {
  TrackerOptions<double> o;
  auto tracker = KalmanTracker<8, 8, double>::create(o).value;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  auto observations = [&](int k) {
    std::vector<PositionObservation<double>> z;
    for (int j = 0; j < 3; ++j) z.push_back(at(4.0 + 0.1 * k + noise(rng), 2.0 * j + noise(rng)));
    return z;
  };
  std::int64_t ids[8], twin_ids[8];
  for (int k = 0; k < 20; ++k) REQUIRE(tracker.update(observations(k).data(), 3, 0.1 * k, ids) == Status::ok);
  std::vector<rangefuse::TrackRecord<double>> records;
  tracker.for_each_record([&](const rangefuse::TrackRecord<double>& r) { records.push_back(r); });
  auto twin = KalmanTracker<8, 8, double>::create(o).value;
  REQUIRE(twin.restore(records.data(), records.size(), tracker.clock()) == Status::ok);
  for (int k = 20; k < 40; ++k) {
    const auto z = observations(k);
    REQUIRE(tracker.update(z.data(), 3, 0.1 * k, ids) == Status::ok);
    REQUIRE(twin.update(z.data(), 3, 0.1 * k, twin_ids) == Status::ok);
    for (int j = 0; j < 3; ++j) CHECK(ids[j] == twin_ids[j]);
  }
  const auto a = tracks_of(tracker), b = tracks_of(twin);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].id == b[i].id);
    for (int k = 0; k < 16; ++k) CHECK(a[i].p[k] == b[i].p[k]);
  }
  // A state with a duplicate id, or an id not below the clock's next id, is refused.
  records.push_back(records.front());
  CHECK(twin.restore(records.data(), records.size(), tracker.clock()) == Status::invalid_tracker_state);
  auto clock = tracker.clock();
  clock.next_id = 0;
  CHECK(twin.restore(records.data(), 1, clock) == Status::invalid_tracker_state);
}

TEST_CASE("a saved estimate that is not finite or not positive definite is refused, whole", "[tracker]") {
  // The reference is numpy's view of each matrix: eigenvalues of [[1, 2], [2, 1]] are 3 and -1 (indefinite).
  TrackerOptions<double> o;
  auto tracker = KalmanTracker<4, 4, double>::create(o).value;
  std::int64_t ids[2];
  const PositionObservation<double> z[2] = {at(4.0, 1.0), at(7.0, -1.0)};
  for (int k = 0; k < 5; ++k) REQUIRE(tracker.update(z, 2, 0.1 * k, ids) == Status::ok);
  std::vector<rangefuse::TrackRecord<double>> saved;
  tracker.for_each_record([&](const rangefuse::TrackRecord<double>& r) { saved.push_back(r); });
  REQUIRE(saved.size() == 2);
  const auto refused = [&](auto&& spoil) {
    auto records = saved;
    spoil(records[1]);
    auto twin = KalmanTracker<4, 4, double>::create(o).value;
    REQUIRE(twin.update(z, 1, 0.0, ids) == Status::ok);
    const bool refused = twin.restore(records.data(), records.size(), tracker.clock()) == Status::invalid_tracker_state;
    return refused && tracks_of(twin).size() == 1;  // nothing of the bad state was taken
  };
  using Record = rangefuse::TrackRecord<double>;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  CHECK(refused([&](Record& r) { r.x[0] = nan; }));
  CHECK(refused([&](Record& r) { r.x[3] = inf; }));
  CHECK(refused([&](Record& r) { r.p[5] = nan; }));
  CHECK(refused([&](Record& r) { r.p[0] = -1.0; }));
  CHECK(refused([&](Record& r) { r.p[1] += 0.1 * r.p[0]; }));  // not symmetric
  CHECK(refused([&](Record& r) { r.p[0] = 1.0, r.p[5] = 1.0, r.p[1] = r.p[4] = 2.0; }));
  CHECK(refused([&](Record& r) { r.model_x[1][2] = nan; }));
  CHECK(refused([&](Record& r) { r.model_p[0][0] = 0.0; }));
  // A position block singular to rounding, as a track started from a nearly singular observation keeps it
  // (found by fuzz_frame: the tracker's own state refused), loads.
  auto singular = saved;
  const double a = 2.58467e-106, c = 3.90125e-108, b = std::sqrt(a * c) * (1 - 1e-15);
  for (const int k : {2, 3, 6, 7, 8, 9, 12, 13}) singular[1].p[k] = 0.0;  // no position-velocity terms
  singular[1].p[0] = a, singular[1].p[1] = singular[1].p[4] = b, singular[1].p[5] = c;
  singular[1].mu[0] = singular[1].mu[1] = 0.0;
  auto loaded = KalmanTracker<4, 4, double>::create(o).value;
  CHECK(loaded.restore(singular.data(), singular.size(), tracker.clock()) == Status::ok);
  // A record without IMM models (mu all zero) starts both from (x, p): its models are not read.
  auto records = saved;
  records[1].mu[0] = records[1].mu[1] = 0.0, records[1].model_x[1][2] = nan;
  auto twin = KalmanTracker<4, 4, double>::create(o).value;
  CHECK(twin.restore(records.data(), records.size(), tracker.clock()) == Status::ok);
}

TEST_CASE("the Joseph-form update keeps P positive definite after huge gaps, in float too", "[tracker]") {
  for (const double gap : {1e-3, 1.0, 1e4, 1.7e9}) {
    auto tracker = KalmanTracker<2, 2, double>::create(TrackerOptions<double>{}).value;
    const PositionObservation<double> z = at(1.0, 2.0, 0.1);
    std::int64_t id;
    REQUIRE(tracker.update(&z, 1, 0.0, &id) == Status::ok);
    REQUIRE(tracker.update(&z, 1, gap, &id) == Status::ok);
    const auto t = tracks_of(tracker);
    REQUIRE(t.size() == 1);
    // The position variance after a gap whose prediction dwarfs R is R, to rounding (0.01 m^2).
    if (gap >= 1e4) CHECK(t[0].p[0] == Approx(0.01).epsilon(1e-9));
    CHECK(t[0].p[0] > 0);
    CHECK(t[0].p[0] * t[0].p[5] - t[0].p[1] * t[0].p[4] > 0);
    CHECK(t[0].p[10] > 0);
  }
  auto tracker = KalmanTracker<2, 2, float>::create(TrackerOptions<float>{}).value;
  const PositionObservation<float> z{1.0f, 2.0f, 0.01f, 0.0f, 0.01f};
  std::int64_t id;
  REQUIRE(tracker.update(&z, 1, 0.0f, &id) == Status::ok);
  REQUIRE(tracker.update(&z, 1, 1e4f, &id) == Status::ok);
  tracker.for_each([](const TrackView<float>& v) {
    CHECK(v.p[0] == Approx(0.01f).epsilon(1e-5));
    CHECK(v.p[10] > 0.0f);
  });
}

// One target at 1 m/s seen with noise sigma_true while the ranger claims sigma_claimed;
// returns the tracker's report of the ranger's source (mask 4).
template <class T>
rangefuse::NoiseSource<T> adapted_noise(T sigma_true, T sigma_claimed, bool adapt, int frames) {
  TrackerOptions<T> o;
  o.adapt_noise = adapt, o.gate_probability = T(0.999999), o.n_init = 1;
  auto tracker = KalmanTracker<2, 2, T>::create(o).value;
  std::mt19937 rng(42);
  std::normal_distribution<T> noise(T(0), sigma_true);
  for (int k = 0; k < frames; ++k) {
    const T t = T(0.1) * static_cast<T>(k), v = sigma_claimed * sigma_claimed;
    const PositionObservation<T> z{T(5) + t + noise(rng), T(1) + noise(rng), v, T(0), v, 4u};
    std::int64_t id;
    REQUIRE(tracker.update(&z, 1, t, &id) == Status::ok);  // gated out early on: a new track
  }
  rangefuse::NoiseSource<T> out{};
  tracker.for_each_noise_source([&](const rangefuse::NoiseSource<T>& n) { out = n; });
  return out;
}

TEST_CASE("measurement noise 9x too small is learnt per source, in float too", "[tracker]") {
  // The scale is the true variance over the claimed one: 9 here, 1 when honest.
  const auto learnt = adapted_noise<double>(0.3, 0.1, true, 600);
  CHECK(learnt.source == 4u);
  CHECK(learnt.count >= 550u);
  CHECK(learnt.scale[0] > 6.0);
  CHECK(learnt.scale[1] > 6.0);
  CHECK(learnt.scale[0] < 12.0);
  CHECK(learnt.scale[1] < 12.0);
  CHECK(learnt.mean_nis < 2.8);
  const auto fixed = adapted_noise<double>(0.3, 0.1, false, 600);
  CHECK(fixed.scale[0] == 1.0);
  CHECK(fixed.mean_nis > 6.0);  // 18 but for the gate, which cuts the largest
  const auto honest = adapted_noise<double>(0.1, 0.1, true, 600);
  CHECK(honest.scale[0] < 1.3);
  CHECK(honest.scale[1] < 1.3);
  const auto in_float = adapted_noise<float>(0.3f, 0.1f, true, 600);
  for (const float s : in_float.scale) {  // float draws its own noise: the same bounds
    CHECK(s > 6.0f);
    CHECK(s < 12.0f);
  }
}

TEST_CASE("repairing a nearly singular P changes its variances by rounding, not by a factor", "[tracker]") {
  // x and y correlated to 1 - 1e-13: the prediction's pivot falls below the floor and is raised.
  // Before, the repair escalated its floor to 1.07 and doubled a variance.
  auto tracker = KalmanTracker<2, 2, double>::create(TrackerOptions<double>{}).value;
  rangefuse::TrackRecord<double> r{0, TrackState::confirmed, 5, 0, 0, {1, 2, 0, 0}, {}, {}, {}, {}};
  const double p[16] = {1, 1 - 1e-13, 0, 0, 1 - 1e-13, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  for (int k = 0; k < 16; ++k) r.p[k] = p[k];
  REQUIRE(tracker.restore(&r, 1, {0.0, true, 1}) == Status::ok);
  std::int64_t id;
  REQUIRE(tracker.update(nullptr, 0, 1e-9, &id) == Status::ok);  // dt 1e-9: F P F^T + Q is P to 1e-9
  const auto t = tracks_of(tracker);
  REQUIRE(t.size() == 1);
  for (int k : {0, 5, 10, 15}) CHECK(t[0].p[k] == Approx(1.0).epsilon(1e-8));
  CHECK(t[0].p[0] * t[0].p[5] - t[0].p[1] * t[0].p[4] > 0);
}

namespace {

// One constant-velocity model's predict and Joseph-free update, in plain 4x4
// matrices, for the IMM reference below.
struct Model {
  std::array<double, 4> x;
  M4 p;
};

Model predicted(const Model& m, double dt, double accel) {
  const M4 f{1, 0, dt, 0, 0, 1, 0, dt, 0, 0, 1, 0, 0, 0, 0, 1};
  Model out{{m.x[0] + dt * m.x[2], m.x[1] + dt * m.x[3], m.x[2], m.x[3]}, mul(mul(f, m.p), transpose(f))};
  const double q = accel * accel, qpp = q * std::pow(dt, 4) / 4, qpv = q * std::pow(dt, 3) / 2, qvv = q * dt * dt;
  for (int a = 0; a < 2; ++a) {
    out.p[a * 5] += qpp, out.p[(a + 2) * 5] += qvv, out.p[a * 4 + a + 2] += qpv, out.p[(a + 2) * 4 + a] += qpv;
  }
  return out;
}

// The corrected model and the likelihood N(r; 0, S) of the observation.
double corrected(Model& m, const PositionObservation<double>& z) {
  const double sxx = m.p[0] + z.xx, sxy = m.p[1] + z.xy, syy = m.p[5] + z.yy, det = sxx * syy - sxy * sxy;
  const double si[4] = {syy / det, -sxy / det, -sxy / det, sxx / det}, r[2] = {z.x - m.x[0], z.y - m.x[1]};
  double k[8];
  for (int row = 0; row < 4; ++row) {
    k[row * 2] = m.p[row * 4] * si[0] + m.p[row * 4 + 1] * si[2];
    k[row * 2 + 1] = m.p[row * 4] * si[1] + m.p[row * 4 + 1] * si[3];
  }
  M4 p = m.p;
  for (int row = 0; row < 4; ++row) {
    m.x[row] += k[row * 2] * r[0] + k[row * 2 + 1] * r[1];
    for (int c = 0; c < 4; ++c) p[row * 4 + c] = m.p[row * 4 + c] - k[row * 2] * m.p[c] - k[row * 2 + 1] * m.p[4 + c];
  }
  m.p = p;
  const double d2 = r[0] * (si[0] * r[0] + si[1] * r[1]) + r[1] * (si[2] * r[0] + si[3] * r[1]);
  return std::exp(-d2 / 2) / (2 * M_PI * std::sqrt(det));
}

// sum_m w_m (P_m + d_m d_m^T) around the weighted mean.
Model mixed(const Model (&m)[2], const double w[2]) {
  Model out{};
  for (int k = 0; k < 4; ++k) out.x[k] = w[0] * m[0].x[k] + w[1] * m[1].x[k];
  for (int j = 0; j < 2; ++j)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        out.p[r * 4 + c] += w[j] * (m[j].p[r * 4 + c] + (m[j].x[r] - out.x[r]) * (m[j].x[c] - out.x[c]));
  return out;
}

// The textbook IMM's mixing and prediction over dt (switch rate 1.5/s, models of 0.5 and 6 m/s^2):
// m becomes each model mixed and predicted, mu the predicted mode probabilities c.
void imm_predict(Model (&m)[2], double (&mu)[2], double dt) {
  const double sw = (1 - std::exp(-2 * 1.5 * dt)) / 2;
  const double pi[2][2] = {{1 - sw, sw}, {sw, 1 - sw}};
  const double c[2] = {pi[0][0] * mu[0] + pi[1][0] * mu[1], pi[0][1] * mu[0] + pi[1][1] * mu[1]};
  Model next[2];
  for (int j = 0; j < 2; ++j) {
    const double w[2] = {pi[0][j] * mu[0] / c[j], pi[1][j] * mu[1] / c[j]};
    next[j] = predicted(mixed(m, w), dt, j == 0 ? 0.5 : 6.0);
  }
  m[0] = next[0], m[1] = next[1], mu[0] = c[0], mu[1] = c[1];
}

// The tracker's one track against the mixture of m at mu.
void check_track(const KalmanTracker<4, 4, double>& tracker, const Model (&m)[2], const double (&mu)[2]) {
  const Model combined = mixed(m, mu);
  const auto v = tracks_of(tracker);
  REQUIRE(v.size() == 1);
  CHECK(v[0].manoeuvre_probability == Approx(mu[1]).margin(1e-12));
  const double got[4] = {v[0].x, v[0].y, v[0].vx, v[0].vy};
  for (int k = 0; k < 4; ++k) CHECK(got[k] == Approx(combined.x[k]).margin(1e-12));
  for (int k = 0; k < 16; ++k) CHECK(v[0].p[k] == Approx(combined.p[k]).margin(1e-12));
}

}  // namespace

TEST_CASE("IMM steps, matched and coasting, equal the textbook IMM equations (Bar-Shalom et al. 11.6.6)",
          "[tracker][imm]") {
  TrackerOptions<double> o;
  o.accel_sigma = 0.5, o.manoeuvre_sigma = 6.0, o.manoeuvre_rate = 1.5, o.initial_speed_sigma = 2.0;
  auto tracker = KalmanTracker<4, 4, double>::create(o).value;
  const PositionObservation<double> z[4] = {{1.0, 2.0, 0.04, 0.01, 0.09},
                                            {1.2, 2.1, 0.05, -0.02, 0.08},
                                            {1.3, 2.5, 0.04, 0.0, 0.04},
                                            {1.2, 3.1, 0.06, 0.01, 0.05}};
  const double t[4] = {0.0, 0.1, 0.25, 0.3};
  std::int64_t id;
  Model m[2];
  m[0] = m[1] = {{1.0, 2.0, 0.0, 0.0}, {0.04, 0.01, 0, 0, 0.01, 0.09, 0, 0, 0, 0, 4, 0, 0, 0, 0, 4}};
  double mu[2] = {0.5, 0.5};
  REQUIRE(tracker.update(&z[0], 1, t[0], &id) == Status::ok);
  for (int step = 1; step < 4; ++step) {
    REQUIRE(tracker.update(&z[step], 1, t[step], &id) == Status::ok);
    REQUIRE(id == 0);
    imm_predict(m, mu, t[step] - t[step - 1]);
    double likelihood[2];
    for (int j = 0; j < 2; ++j) likelihood[j] = corrected(m[j], z[step]);
    const double total = mu[0] * likelihood[0] + mu[1] * likelihood[1];
    mu[0] = mu[0] * likelihood[0] / total, mu[1] = mu[1] * likelihood[1] / total;
    check_track(tracker, m, mu);
  }
  // A missed detection: the coasting track reports the mixture of both models predicted (mu = c).
  REQUIRE(tracker.update(nullptr, 0, 0.45, &id) == Status::ok);
  imm_predict(m, mu, 0.15);
  CHECK(tracks_of(tracker)[0].state == TrackState::coasting);
  check_track(tracker, m, mu);
}

TEST_CASE("an IMM of two equal models is the constant-velocity filter, and a turn raises mu", "[tracker][imm]") {
  TrackerOptions<double> cv, same;
  cv.manoeuvre_sigma = 0.0, same.manoeuvre_sigma = same.accel_sigma;
  auto a = KalmanTracker<4, 4, double>::create(cv).value, b = KalmanTracker<4, 4, double>::create(same).value;
  auto turning = KalmanTracker<4, 4, double>::create(TrackerOptions<double>{}).value;
  std::int64_t id;
  double mu_straight = 0, mu_turn = 0;
  for (int k = 0; k < 60; ++k) {
    const double t = 0.1 * k, heading = k < 30 ? 0.0 : 1.5 * (t - 3.0);  // a 1.5 rad/s turn after 3 s
    const double x = k < 30 ? 1.4 * t : 4.2 + std::sin(heading) / 1.5 * 1.4;
    const double y = k < 30 ? 0.0 : (1 - std::cos(heading)) / 1.5 * 1.4;
    const PositionObservation<double> z = at(x, y, 0.05);
    REQUIRE(a.update(&z, 1, t, &id) == Status::ok);
    REQUIRE(b.update(&z, 1, t, &id) == Status::ok);
    REQUIRE(turning.update(&z, 1, t, &id) == Status::ok);
    CHECK(id == 0);
    const auto va = tracks_of(a)[0], vb = tracks_of(b)[0];
    CHECK(va.x == Approx(vb.x).margin(1e-12));
    CHECK(va.vy == Approx(vb.vy).margin(1e-12));
    for (int j = 0; j < 16; ++j) CHECK(va.p[j] == Approx(vb.p[j]).margin(1e-12));
    if (k == 29) mu_straight = tracks_of(turning)[0].manoeuvre_probability;
    if (k >= 30) mu_turn = std::max(mu_turn, tracks_of(turning)[0].manoeuvre_probability);
  }
  CHECK(mu_straight < 0.15);
  INFO("mu before the turn " << mu_straight << ", most within it " << mu_turn);
  CHECK(mu_turn > 3 * mu_straight);
  CHECK(tracks_of(a)[0].manoeuvre_probability == 0.0);
}

TEST_CASE("the size cue follows heights where positions cannot tell, and its height is a scalar Kalman filter",
          "[tracker]") {
  // Two people standing 4 cm apart across a 0.3 m range spread, 1.50 and 1.90 m tall. Then the
  // observations' positions swap by a hair while their heights stay: the cue follows the heights.
  const auto observe = [](double y_first, double y_second, double h_first, double h_second) {
    std::array<PositionObservation<double>, 2> z{};
    z[0] = {10.0, y_first, 0.09, 0.0, 0.0004}, z[1] = {10.0, y_second, 0.09, 0.0, 0.0004};
    z[0].height = h_first, z[1].height = h_second;
    z[0].height_var = z[1].height_var = 0.01;
    return z;
  };
  for (const bool cue : {false, true}) {
    TrackerOptions<double> o;
    o.size_cue = cue;
    auto tracker = KalmanTracker<4, 4, double>::create(o).value;
    std::int64_t ids[2];
    for (int k = 0; k < 3; ++k) {
      const auto z = observe(0.0, 0.04, 1.5, 1.9);
      REQUIRE(tracker.update(z.data(), 2, 0.1 * k, ids) == Status::ok);
    }
    REQUIRE(ids[0] == 0);
    REQUIRE(ids[1] == 1);
    const auto z = observe(0.035, 0.005, 1.5, 1.9);  // the 1.5 m person is now at y = 0.035
    REQUIRE(tracker.update(z.data(), 2, 0.3, ids) == Status::ok);
    CHECK(ids[0] == (cue ? 0 : 1));
    const auto views = tracks_of(tracker);
    REQUIRE(views.size() == 2);
    // Three observations of 1.5 m, variance 0.01 each, and the random walk between them:
    // the scalar filter's posterior, computed here.
    double h = 1.5, var = 0.01;
    for (int k = 1; k < 4; ++k) {
      var += rangefuse::height_drift<double> * rangefuse::height_drift<double> * 0.1;
      const double gain = var / (var + 0.01);
      h += gain * (1.5 - h), var *= 1 - gain;
    }
    const TrackView<double>& first = views[0].id == 0 ? views[0] : views[1];
    if (cue) {
      CHECK(first.height == Approx(h).epsilon(1e-12));
      CHECK(first.height_var == Approx(var).epsilon(1e-12));
    }
  }
}

TEST_CASE("the overlap cue follows boxes where positions cannot tell, and predicts each edge alpha-beta", "[tracker]") {
  // Two people 4 cm apart in the ground estimate, whose boxes do not overlap (a size prior
  // cannot place them, their boxes can). The positions then swap by a hair, the boxes stay.
  using Box = rangefuse::Box<double>;
  const auto observe = [](double y_first, double y_second, double shift) {
    std::array<PositionObservation<double>, 2> z{};
    z[0] = {10.0, y_first, 0.09, 0.0, 0.0004}, z[1] = {10.0, y_second, 0.09, 0.0, 0.0004};
    z[0].box = Box{100.0 + shift, 50.0, 160.0, 230.0}, z[1].box = Box{400.0, 60.0, 450.0, 210.0};
    return z;
  };
  for (const double weight : {0.0, 4.0}) {
    TrackerOptions<double> o;
    o.iou_weight = weight;
    auto tracker = KalmanTracker<4, 4, double>::create(o).value;
    std::int64_t ids[2];
    for (int k = 0; k < 3; ++k) {
      const auto z = observe(0.0, 0.04, 10.0 * k);  // the first box's left edge moves 100 px/s
      REQUIRE(tracker.update(z.data(), 2, 0.1 * k, ids) == Status::ok);
    }
    REQUIRE(ids[0] == 0);
    REQUIRE(ids[1] == 1);
    // Edge x1 at 100, 110, 120 px (0.1 s apart): rate 0.5 * 10 / 0.1 = 50 px/s, then
    // 50 + 0.5 * (120 - (110 + 5)) / 0.1 = 75 px/s; predicted 0.1 s on: 120 + 7.5.
    auto z = observe(0.035, 0.005, 30.0);
    REQUIRE(tracker.update(z.data(), 0, 0.3, ids) == Status::ok);  // predict only
    const auto views = tracks_of(tracker);
    REQUIRE(views.size() == 2);
    const TrackView<double>& first = views[0].id == 0 ? views[0] : views[1];
    CHECK(first.box.x1 == Approx(127.5).epsilon(1e-12));
    CHECK(first.box.x2 == Approx(160.0).epsilon(1e-12));
    REQUIRE(tracker.update(z.data(), 2, 0.4, ids) == Status::ok);
    CHECK(ids[0] == (weight > 0 ? 0 : 1));
  }
  TrackerOptions<double> bad;
  bad.iou_weight = -1.0;
  CHECK(KalmanTracker<4, 4, double>::check_options(bad) == Status::invalid_tracker_options);
  bad.iou_weight = std::nan("");
  CHECK(KalmanTracker<4, 4, double>::check_options(bad) == Status::invalid_tracker_options);
}

TEST_CASE("late updates re-filter to exactly the in-order result, and too late ones are refused", "[tracker]") {
  // Two sensors at 10 Hz, 50 ms apart: the second's updates arrive after the first's next one.
  using Reordering = rangefuse::ReorderingTracker<16, 16, 8, double>;
  static Reordering in_order, late;  // large: not on the stack
  TrackerOptions<double> o;
  REQUIRE(in_order.reset(o, 0.5) == Status::ok);
  REQUIRE(late.reset(o, 0.5) == Status::ok);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  const auto frame = [&](double t) {
    std::vector<PositionObservation<double>> z;
    for (int person = 0; person < 4; ++person) {
      z.push_back(at(3.0 + person + 0.8 * t + noise(rng), -2.0 + 1.3 * person - 0.4 * t + noise(rng), 0.05));
    }
    return z;
  };
  std::int64_t ids[16], late_ids[16];
  std::vector<PositionObservation<double>> held;
  double held_t = 0.0;
  for (int k = 0; k < 40; ++k) {
    const double camera_t = 0.1 * k, scan_t = camera_t + 0.05;
    const auto camera = frame(camera_t), scan = frame(scan_t);
    REQUIRE(in_order.update(camera.data(), camera.size(), camera_t, ids) == Status::ok);
    REQUIRE(in_order.update(scan.data(), scan.size(), scan_t, ids) == Status::ok);
    REQUIRE(late.update(camera.data(), camera.size(), camera_t, late_ids) == Status::ok);
    if (!held.empty()) REQUIRE(late.update(held.data(), held.size(), held_t, late_ids) == Status::ok);
    held = scan, held_t = scan_t;  // delivered after the next camera frame
  }
  REQUIRE(late.update(held.data(), held.size(), held_t, late_ids) == Status::ok);
  CHECK(late.late() == 39);
  const auto a = tracks_of(in_order.tracker()), b = tracks_of(late.tracker());
  REQUIRE(a.size() == 4);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].id == b[i].id);
    for (int j = 0; j < 16; ++j) CHECK(a[i].p[j] == b[i].p[j]);
    CHECK(a[i].x == b[i].x);
    CHECK(a[i].vy == b[i].vy);
  }
  // More than max_delay late, or before the oldest kept update: refused, counted, nothing changed.
  const auto z = frame(3.0);
  CHECK(late.update(z.data(), z.size(), 3.9 - 0.6, late_ids) == Status::too_late);
  CHECK(late.update(z.data(), z.size(), 3.9 - 0.45, late_ids) == Status::too_late);  // 8 updates kept: 3.55 on
  CHECK(late.refused() == 2);
  const auto c = tracks_of(late.tracker());
  for (std::size_t i = 0; i < a.size(); ++i) CHECK(c[i].x == b[i].x);
  CHECK(late.update(z.data(), z.size(), 3.62, late_ids) == Status::ok);  // within the kept updates
  CHECK(late.late() == 40);
}
