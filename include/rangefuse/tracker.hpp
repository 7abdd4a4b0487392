// Multi-target tracking in the ground frame: a constant-velocity Kalman filter
// per track, Mahalanobis gating and optimal assignment (detail/assignment.hpp).
// Heap-free: at most Capacity live tracks and MaxObservations observations per
// update, all storage inside the object; templated on the scalar (float on a
// Cortex-M4F).
//
// State (x, y, vx, vy), ground units and seconds. Prediction over dt with white
// acceleration noise of density accel_sigma^2 (the discrete white-noise
// acceleration model): F = [[I, dt I], [0, I]],
// Q = accel_sigma^2 [[dt^4/4 I, dt^3/2 I], [dt^3/2 I, dt^2 I]].
// An observation is a position with its 2x2 covariance R (the ranger's).
// Association cost: the squared Mahalanobis distance d^2 = r^T S^-1 r of the
// innovation r with S = H P H^T + R; a pair is allowed when d^2 <= gate (the
// chi-square quantile of the gate probability for 2 degrees of freedom,
// -2 ln(1 - p)) and the Euclidean distance <= max_distance.
// The update is the Joseph form P <- A P A^T + K R K^T with A = I - K H, whose
// position block I - P S^-1 is computed as R S^-1 (exact after a long gap,
// where P dwarfs R); P is then symmetrised and its LDL^T pivots floored, so it
// stays positive definite for any gap and any finite variances.
// States as ZED's and DeepSORT's: tentative until n_init hits, confirmed while
// matched, coasting while unmatched (predicted, covariance growing), deleted
// after more than max_missed misses in a row, or, while tentative, after more
// than tentative_misses misses in all (its confirmation window: a missed
// detection does not end a track about to be confirmed).
//
// Measurement-noise adaptation (covariance matching, adapt_noise): per source
// (an observation's `source` mask) the tracker learns two scales s_1, s_2 of
// the ranger's covariance R = l_1 u_1 u_1^T + l_2 u_2 u_2^T along its
// principal axes (u_1 the major one: the line of sight for a camera ranger)
// and uses s_1 l_1 u_1 u_1^T + s_2 l_2 u_2 u_2^T instead of R. For the
// innovation r of a track matched after at least two hits, with predicted
// position covariance P, E[(u_k^T r)^2] = u_k^T P u_k + s_k l_k when the
// source's true noise is the scaled R; so s_k is the difference of the means,
// over about noise_window such pairs, of q_k = (u_k^T r)^2 / l_k and
// t_k = u_k^T P u_k / l_k, clamped to [noise_scale_min, noise_scale_max] and
// used once noise_min_pairs pairs were seen (1 before). The scales only grow
// by default (noise_scale_min = 1): innovations see the noise that changes from
// frame to frame, not a bias that stays with an object (a person's height
// against a size prior), which R rightly holds. Up to max_noise_sources
// distinct masks adapt; others keep R as it is.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "rangefuse/detail/assignment.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {

enum class TrackState : std::uint8_t { tentative, confirmed, coasting };

template <class T>
struct TrackerOptions {
  T accel_sigma{T(1)};                                 // m/s^2, process noise
  T gate_probability{T(0.997)};                        // chi-square gate, 2 dof
  T max_distance{std::numeric_limits<T>::infinity()};  // extra Euclidean gate, ground units
  int n_init{3};                                       // hits to confirm
  int max_missed{5};                                   // misses a confirmed track survives
  int tentative_misses{1};                             // misses a tentative track survives, in all
  T initial_speed_sigma{T(2)};                         // m/s, prior velocity spread of a new track
  bool adapt_noise{true};                              // learn each source's noise scale (above)
  int noise_window{200};                               // pairs: the effective window of the means
  T noise_scale_min{T(1)}, noise_scale_max{T(1e4)};    // bounds of a learnt variance scale
};

// Pairs a source is seen in before its learnt scale is used.
constexpr int noise_min_pairs = 30;
// Distinct source masks whose noise adapts.
constexpr std::size_t max_noise_sources = 8;

// One source's noise adaptation: the means of the terms above, the scales in
// use (major, minor axis of its covariance) and the mean normalised innovation
// squared r^T S^-1 r of its matched pairs (2 when the scaled noise is honest).
template <class T>
struct NoiseSource {
  std::uint32_t source;
  std::uint32_t count;  // pairs seen
  T mean_q[2], mean_t[2];
  T mean_nis;
  T scale[2];
};

// A position observation with its covariance [[xx, xy], [xy, yy]] and the
// mask of the sources that measured it (its noise adapts per mask).
template <class T>
struct PositionObservation {
  T x, y;
  T xx, xy, yy;
  std::uint32_t source{0};
};

template <class T>
struct TrackView {
  std::uint32_t id;
  TrackState state;
  T x, y, vx, vy;
  T p[16];  // row-major 4x4 state covariance
};

// A live track's whole filter state, for saving and restoring a tracker.
template <class T>
struct TrackRecord {
  std::uint32_t id;
  TrackState state;
  int hits, missed, tentative_missed;
  T x[4];
  T p[16];
};

// The tracker's clock and id counter, for saving and restoring it.
template <class T>
struct TrackerClock {
  T time;
  bool started;
  std::uint32_t next_id;
};

template <std::size_t Capacity, std::size_t MaxObservations, class T>
class KalmanTracker {
 public:
  static Status check_options(const TrackerOptions<T>& o) noexcept {
    const bool ok = is_positive_finite(o.accel_sigma) && o.gate_probability > T(0) && o.gate_probability < T(1) &&
                    !std::isnan(o.max_distance) && o.max_distance > T(0) && o.n_init >= 1 && o.max_missed >= 0 &&
                    o.tentative_misses >= 0 && is_positive_finite(o.initial_speed_sigma) && o.noise_window >= 1 &&
                    is_positive_finite(o.noise_scale_min) && is_positive_finite(o.noise_scale_max) &&
                    o.noise_scale_min <= T(1) && o.noise_scale_max >= T(1);
    return ok ? Status::ok : Status::invalid_tracker_options;
  }

  static Result<KalmanTracker> create(const TrackerOptions<T>& o) noexcept {
    KalmanTracker tracker;
    const Status status = tracker.reset(o);
    return {tracker, status};
  }

  // Sets the options and drops every track, in place: for a tracker too large
  // for the stack (its cost matrix is Capacity x MaxObservations).
  Status reset(const TrackerOptions<T>& o) noexcept {
    const Status status = check_options(o);
    if (status != Status::ok) return status;
    options_ = o;
    gate_ = -T(2) * std::log(T(1) - o.gate_probability);
    time_ = T(0), started_ = false, next_id_ = 0;
    for (Slot& slot : slots_) slot = Slot{};
    noise_count_ = 0;
    return Status::ok;
  }

  // Predicts every track to time t, assigns the observations, updates, starts
  // tracks for unmatched observations (while capacity lasts) and ages the rest.
  // ids[i] gets observation i's track id, or -1 (invalid observation, or no room).
  Status update(const PositionObservation<T>* z, std::size_t n, T t, std::int64_t* ids) noexcept {
    if (n > MaxObservations) return Status::too_many_observations;
    if (!std::isfinite(t) || (started_ && t < time_)) return Status::invalid_time;
    const T dt = started_ ? t - time_ : T(0);
    time_ = t, started_ = true;
    for (Slot& s : slots_) {
      if (s.alive) predict(s, dt);
    }
    for (std::size_t i = 0; i < n; ++i) ids[i] = -1, scaled_[i] = scaled(z[i], i);
    associate(scaled_.data(), n, ids);
    for (std::size_t i = 0; i < n; ++i) {
      if (ids[i] < 0 && usable(scaled_[i])) ids[i] = start(scaled_[i]);
    }
    age();
    fold_pairs(n);
    refresh_noise_scales();
    return Status::ok;
  }

  // The sources whose noise adapts, in the order first seen: f(NoiseSource).
  template <class F>
  void for_each_noise_source(F&& f) const noexcept {
    for (std::size_t k = 0; k < noise_count_; ++k) f(noise_[k]);
  }

  // Replaces the noise adaptation by `sources` (at most max_noise_sources,
  // distinct masks, finite positive scales): what for_each_noise_source gave.
  Status restore_noise(const NoiseSource<T>* sources, std::size_t n) noexcept {
    if (n > max_noise_sources) return Status::invalid_tracker_state;
    for (std::size_t i = 0; i < n; ++i) {
      const NoiseSource<T>& a = sources[i];
      bool ok = is_positive_finite(a.scale[0]) && is_positive_finite(a.scale[1]) && std::isfinite(a.mean_nis);
      for (int k = 0; k < 2; ++k) ok = ok && std::isfinite(a.mean_q[k]) && std::isfinite(a.mean_t[k]);
      for (std::size_t j = 0; j < i; ++j) ok = ok && sources[j].source != a.source;
      if (!ok) return Status::invalid_tracker_state;
    }
    for (std::size_t i = 0; i < n; ++i) noise_[i] = sources[i];
    noise_count_ = n;
    return Status::ok;
  }

  std::size_t size() const noexcept {
    std::size_t live = 0;
    for (const Slot& s : slots_) live += s.alive;
    return live;
  }

  // Calls f(TrackView) for every live track.
  template <class F>
  void for_each(F&& f) const noexcept {
    for (const Slot& s : slots_) {
      if (!s.alive) continue;
      TrackView<T> v{s.id, s.state, s.x[0], s.x[1], s.x[2], s.x[3], {}};
      for (int k = 0; k < 16; ++k) v.p[k] = s.p[k];
      f(v);
    }
  }

  // The chi-square gate on d^2 (from gate_probability).
  T gate() const noexcept { return gate_; }

  const TrackerOptions<T>& options() const noexcept { return options_; }
  TrackerClock<T> clock() const noexcept { return {time_, started_, next_id_}; }

  // Calls f(TrackRecord) for every live track, in slot order.
  template <class F>
  void for_each_record(F&& f) const noexcept {
    for (const Slot& s : slots_) {
      if (!s.alive) continue;
      TrackRecord<T> r{s.id, s.state, s.hits, s.missed, s.tentative_missed, {}, {}};
      for (int k = 0; k < 4; ++k) r.x[k] = s.x[k];
      for (int k = 0; k < 16; ++k) r.p[k] = s.p[k];
      f(r);
    }
  }

  // Replaces every track by `records` (at most Capacity, ids below clock.next_id
  // and distinct) and sets the clock: the state for_each_record and clock() saved.
  Status restore(const TrackRecord<T>* records, std::size_t n, const TrackerClock<T>& clock) noexcept {
    if (n > Capacity || !std::isfinite(clock.time)) return Status::invalid_tracker_state;
    for (std::size_t i = 0; i < n; ++i) {
      const TrackRecord<T>& r = records[i];
      if (r.id >= clock.next_id || static_cast<int>(r.state) > 2 || r.hits < 0 || r.missed < 0 ||
          r.tentative_missed < 0) {
        return Status::invalid_tracker_state;
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (records[j].id == r.id) return Status::invalid_tracker_state;
      }
    }
    for (Slot& slot : slots_) slot = Slot{};
    for (std::size_t i = 0; i < n; ++i) {
      Slot& slot = slots_[i];
      const TrackRecord<T>& r = records[i];
      slot.alive = true, slot.id = r.id, slot.state = r.state, slot.hits = r.hits, slot.missed = r.missed;
      slot.tentative_missed = r.tentative_missed;
      for (int k = 0; k < 4; ++k) slot.x[k] = r.x[k];
      for (int k = 0; k < 16; ++k) slot.p[k] = r.p[k];
    }
    time_ = clock.time, started_ = clock.started, next_id_ = clock.next_id;
    return Status::ok;
  }

 private:
  struct Slot {
    bool alive{false}, matched{false};
    std::uint32_t id{0};
    TrackState state{TrackState::tentative};
    int hits{0}, missed{0}, tentative_missed{0};
    T x[4]{};
    T p[16]{};
  };

  // An observation's covariance on its principal axes: l_1 >= l_2 and the
  // major axis u_1 = (ux, uy); u_2 = (-uy, ux). The axis of an isotropic one is x.
  struct Axes {
    T ux, uy, l1, l2;
  };

  static Axes principal_axes(const PositionObservation<T>& z) noexcept {
    const T half_diff = (z.xx - z.yy) / T(2);
    const T d = std::hypot(half_diff, z.xy), l1 = (z.xx + z.yy) / T(2) + d;
    const T l2 = z.xx * (z.yy / l1) - z.xy * (z.xy / l1);  // det / l1: no cancellation, no overflow
    T ux = T(1), uy = T(0);
    if (d > T(0)) {
      // (l1 - yy, xy) and (xy, l1 - xx) both span u_1; the first is well
      // conditioned when xx >= yy (its x-part is then >= d), the second otherwise.
      ux = half_diff >= T(0) ? l1 - z.yy : z.xy;
      uy = half_diff >= T(0) ? z.xy : l1 - z.xx;
      const T norm = std::hypot(ux, uy);
      ux /= norm, uy /= norm;
    }
    return {ux, uy, l1, l2};
  }

  // The index of the adaptation of `source`, registering it while there is
  // room; max_noise_sources when it has none.
  std::size_t noise_slot(std::uint32_t source) noexcept {
    for (std::size_t k = 0; k < noise_count_; ++k) {
      if (noise_[k].source == source) return k;
    }
    if (noise_count_ == max_noise_sources) return max_noise_sources;
    noise_[noise_count_] = NoiseSource<T>{source, 0, {T(0), T(0)}, {T(0), T(0)}, T(0), {T(1), T(1)}};
    return noise_count_++;
  }

  // Observation i with its source's scales applied (the axes are kept for the
  // pair statistics, which are kept with adaptation off too); as given when
  // adaptation is off or its covariance unusable.
  PositionObservation<T> scaled(const PositionObservation<T>& z, std::size_t i) noexcept {
    noise_of_[i] = max_noise_sources;
    if (!usable(z)) return z;
    const Axes a = principal_axes(z);
    if (!(a.l2 > T(0)) || !std::isfinite(a.ux + a.uy)) return z;
    axes_[i] = a;
    noise_of_[i] = noise_slot(z.source);
    if (noise_of_[i] == max_noise_sources || !options_.adapt_noise) return z;
    const NoiseSource<T>& n = noise_[noise_of_[i]];
    if (n.scale[0] == T(1) && n.scale[1] == T(1)) return z;  // exactly as given
    const T m1 = n.scale[0] * a.l1, m2 = n.scale[1] * a.l2;
    PositionObservation<T> out = z;
    out.xx = m1 * a.ux * a.ux + m2 * a.uy * a.uy;
    out.yy = m1 * a.uy * a.uy + m2 * a.ux * a.ux;
    out.xy = (m1 - m2) * a.ux * a.uy;
    return usable(out) ? out : z;  // beyond the scalar's range, or too thin to rebuild: as given
  }

  // Keeps the terms of the pair (track s, observation c), before the update corrects s.
  void record_innovation(const Slot& s, const PositionObservation<T>& z, std::size_t c) noexcept {
    if (noise_of_[c] == max_noise_sources || s.hits < 2) return;
    T res[2], s_inv[3];
    if (!innovation(s, z, res, s_inv)) return;
    PairTerms& pair = pairs_[c];
    const Axes& a = axes_[c];
    const T u[2][2] = {{a.ux, a.uy}, {-a.uy, a.ux}};
    const T l[2] = {a.l1, a.l2};
    for (int axis = 0; axis < 2; ++axis) {
      const T ux = u[axis][0], uy = u[axis][1], along = ux * res[0] + uy * res[1];
      const T spread = ux * (s.p[0] * ux + s.p[1] * uy) + uy * (s.p[4] * ux + s.p[5] * uy);
      pair.q[axis] = along * along / l[axis], pair.t[axis] = spread / l[axis];
    }
    pair.nis = res[0] * (s_inv[0] * res[0] + s_inv[1] * res[1]) + res[1] * (s_inv[1] * res[0] + s_inv[2] * res[1]);
    pair.kept = true;
  }

  // Folds this update's pairs into each source's means, in observation order
  // (so the result does not depend on where tracks sit): the m pairs of a
  // source move its means by m / min(count, noise_window) of the way to their
  // own mean, an exact running mean until noise_window pairs were seen.
  void fold_pairs(std::size_t observations) noexcept {
    NoiseSource<T> sums[max_noise_sources]{};  // the sums of each source's terms, and their count
    for (std::size_t c = 0; c < observations; ++c) {
      if (!pairs_[c].kept) continue;
      pairs_[c].kept = false;
      NoiseSource<T>& sum = sums[noise_of_[c]];
      ++sum.count;
      for (int axis = 0; axis < 2; ++axis) sum.mean_q[axis] += pairs_[c].q[axis], sum.mean_t[axis] += pairs_[c].t[axis];
      sum.mean_nis += pairs_[c].nis;
    }
    const auto window = static_cast<std::uint32_t>(options_.noise_window);
    for (std::size_t k = 0; k < noise_count_; ++k) {
      const NoiseSource<T>& sum = sums[k];
      if (sum.count == 0) continue;
      NoiseSource<T>& n = noise_[k];
      n.count += sum.count;
      const T m = static_cast<T>(sum.count), weight = std::min(T(1), m / static_cast<T>(std::min(n.count, window)));
      for (int axis = 0; axis < 2; ++axis) {
        n.mean_q[axis] += weight * (sum.mean_q[axis] / m - n.mean_q[axis]);
        n.mean_t[axis] += weight * (sum.mean_t[axis] / m - n.mean_t[axis]);
      }
      n.mean_nis += weight * (sum.mean_nis / m - n.mean_nis);
    }
  }

  void refresh_noise_scales() noexcept {
    if (!options_.adapt_noise) return;
    for (std::size_t k = 0; k < noise_count_; ++k) {
      NoiseSource<T>& n = noise_[k];
      if (n.count < static_cast<std::uint32_t>(noise_min_pairs)) continue;
      for (int axis = 0; axis < 2; ++axis) {
        const T s = n.mean_q[axis] - n.mean_t[axis];
        n.scale[axis] = s > options_.noise_scale_min ? (s < options_.noise_scale_max ? s : options_.noise_scale_max)
                                                     : options_.noise_scale_min;
      }
    }
  }

  static bool usable(const PositionObservation<T>& z) noexcept {
    const bool finite =
        std::isfinite(z.x) && std::isfinite(z.y) && std::isfinite(z.xx) && std::isfinite(z.xy) && std::isfinite(z.yy);
    T inv[3];
    return finite && inverse2(z.xx, z.xy, z.yy, inv);
  }

  // The inverse [[a, b], [b, c]]^-1 of a positive-definite 2x2 matrix, scaled
  // by its largest entry so that neither det nor the result overflows; false
  // when it is not positive definite.
  static bool inverse2(T a, T b, T c, T out[3]) noexcept {
    if (!(a > T(0) && c > T(0))) return false;
    const T scale = a > c ? a : c;
    const T as = a / scale, bs = b / scale, cs = c / scale;
    const T det = as * cs - bs * bs;  // in (0, 1] when positive definite
    if (!(det > T(0))) return false;
    const T inv = T(1) / (det * scale);
    out[0] = cs * inv, out[1] = -bs * inv, out[2] = as * inv;
    return std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]);
  }

  // x <- F x, P <- F P F^T + Q (rows and columns in the order x, y, vx, vy).
  void predict(Slot& s, T dt) const noexcept {
    if (dt == T(0)) return;
    s.x[0] += dt * s.x[2], s.x[1] += dt * s.x[3];
    T fp[16];
    for (int c = 0; c < 4; ++c) {
      fp[0 * 4 + c] = s.p[0 * 4 + c] + dt * s.p[2 * 4 + c];
      fp[1 * 4 + c] = s.p[1 * 4 + c] + dt * s.p[3 * 4 + c];
      fp[2 * 4 + c] = s.p[2 * 4 + c];
      fp[3 * 4 + c] = s.p[3 * 4 + c];
    }
    for (int r = 0; r < 4; ++r) {
      s.p[r * 4 + 0] = fp[r * 4 + 0] + dt * fp[r * 4 + 2];
      s.p[r * 4 + 1] = fp[r * 4 + 1] + dt * fp[r * 4 + 3];
      s.p[r * 4 + 2] = fp[r * 4 + 2];
      s.p[r * 4 + 3] = fp[r * 4 + 3];
    }
    const T q = options_.accel_sigma * options_.accel_sigma, dt2 = dt * dt;
    const T qpp = q * dt2 * dt2 / T(4), qpv = q * dt2 * dt / T(2), qvv = q * dt2;
    for (int a = 0; a < 2; ++a) {
      s.p[a * 4 + a] += qpp, s.p[(a + 2) * 4 + (a + 2)] += qvv;
      s.p[a * 4 + (a + 2)] += qpv, s.p[(a + 2) * 4 + a] += qpv;
    }
    for (int r = 0; r < 4; ++r) {  // F P F^T in two passes: symmetric only to rounding
      for (int c = r + 1; c < 4; ++c) s.p[c * 4 + r] = s.p[r * 4 + c] = (s.p[r * 4 + c] + s.p[c * 4 + r]) / T(2);
    }
    make_positive_definite(s.p);  // after a long gap Q's rank-one block dwarfs the rest
  }

  // Innovation r = z - H x and S^-1 for S = H P H^T + R; false when S is not positive definite.
  static bool innovation(const Slot& s, const PositionObservation<T>& z, T r[2], T s_inv[3]) noexcept {
    r[0] = z.x - s.x[0], r[1] = z.y - s.x[1];
    return inverse2(s.p[0] + z.xx, s.p[1] + z.xy, s.p[5] + z.yy, s_inv);
  }

  // Gates every (track, observation) pair, then assigns optimally within each
  // connected component of the allowed pairs (their assignments are
  // independent): tracks far apart cost O(size^3) per cluster, not for all.
  void associate(const PositionObservation<T>* z, std::size_t n, std::int64_t* ids) noexcept {
    std::size_t rows = 0;
    for (std::size_t k = 0; k < Capacity; ++k) {
      slots_[k].matched = false;
      if (slots_[k].alive) live_[rows++] = k;
    }
    if (rows == 0 || n == 0) return;
    // Gated-out pairs cost more than any allowed assignment: they are refused afterwards.
    const T forbidden = gate_ * T(4) * static_cast<T>(rows + n) + T(1);
    for (std::size_t k = 0; k < rows + n; ++k) parent_[k] = k;
    for (std::size_t c = 0; c < n; ++c) usable_[c] = usable(z[c]);
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t c = 0; c < n; ++c) {
        const T cost = usable_[c] ? pair_cost(slots_[live_[r]], z[c], forbidden) : forbidden;
        cost_[r * MaxObservations + c] = cost;
        if (cost < forbidden) unite(r, rows + c);
      }
    }
    const std::size_t clusters = group_by_cluster(rows, n);
    gather_clusters(rows, col_start_[clusters]);
    for (std::size_t k = 0; k < clusters; ++k) {
      const std::size_t r0 = row_start_[k], c0 = col_start_[k];
      const std::size_t nr = row_start_[k + 1] - r0, nc = col_start_[k + 1] - c0;
      T* block = cost_.data() + r0 * MaxObservations + c0;
      if (nr == 1 && nc == 1) {
        col_for_row_[r0] = 0;
      } else if (detail::linear_sum_assignment<T>(block, nr, nc, static_cast<std::ptrdiff_t>(MaxObservations), 1, false,
                                                  {values_.data(), values_.size(), indices_.data(), indices_.size()},
                                                  col_for_row_.data() + r0) != Status::ok) {
        continue;
      }
      for (std::size_t i = 0; i < nr; ++i) {
        const std::ptrdiff_t j = col_for_row_[r0 + i];
        if (j < 0 || !(block[i * MaxObservations + static_cast<std::size_t>(j)] < forbidden)) continue;
        Slot& s = slots_[live_[row_order_[r0 + i]]];
        const std::size_t c = col_order_[c0 + static_cast<std::size_t>(j)];
        record_innovation(s, z[c], c);
        correct(s, z[c]);
        s.matched = true;
        ids[c] = s.id;
      }
    }
  }

  // The squared Mahalanobis distance of the innovation, or `forbidden` outside
  // the gates. Most pairs are refused before S is inverted: d^2 >= |r|^2 /
  // lambda_max(S) >= |r|^2 / trace(S).
  T pair_cost(const Slot& s, const PositionObservation<T>& z, T forbidden) const noexcept {
    const T dx = z.x - s.x[0], dy = z.y - s.x[1], e2 = dx * dx + dy * dy;
    const T trace = s.p[0] + s.p[5] + z.xx + z.yy;
    if (!(e2 <= options_.max_distance * options_.max_distance) || e2 > gate_ * trace) return forbidden;
    T res[2], s_inv[3];
    if (!innovation(s, z, res, s_inv)) return forbidden;
    const T d2 = res[0] * (s_inv[0] * res[0] + s_inv[1] * res[1]) + res[1] * (s_inv[1] * res[0] + s_inv[2] * res[1]);
    return d2 <= gate_ ? d2 : forbidden;
  }

  // Union-find over tracks (0, rows) and observations (rows, rows + n), with path halving.
  std::size_t find(std::size_t k) noexcept {
    while (parent_[k] != k) k = parent_[k] = parent_[parent_[k]];
    return k;
  }
  void unite(std::size_t a, std::size_t b) noexcept { parent_[find(a)] = find(b); }

  // Orders the tracks (row_order_) and the observations (col_order_) by cluster,
  // clusters numbered by their first track; row_start_ / col_start_ bound each.
  // Observations in no track's cluster are left out. Returns the cluster count.
  std::size_t group_by_cluster(std::size_t rows, std::size_t n) noexcept {
    constexpr std::size_t none = ~std::size_t{0};
    for (std::size_t k = 0; k < rows + n; ++k) cluster_[k] = none;
    std::size_t clusters = 0;
    for (std::size_t r = 0; r < rows; ++r) {
      std::size_t& id = cluster_[find(r)];
      if (id == none) id = clusters++;
    }
    for (std::size_t k = 0; k <= clusters; ++k) row_start_[k] = col_start_[k] = 0;
    for (std::size_t r = 0; r < rows; ++r) ++row_start_[cluster_[find(r)] + 1];
    for (std::size_t c = 0; c < n; ++c) {
      const std::size_t id = cluster_[find(rows + c)];
      if (id != none) ++col_start_[id + 1];
    }
    for (std::size_t k = 0; k < clusters; ++k) row_start_[k + 1] += row_start_[k], col_start_[k + 1] += col_start_[k];
    for (std::size_t k = 0; k < clusters; ++k) next_row_[k] = row_start_[k], next_col_[k] = col_start_[k];
    for (std::size_t r = 0; r < rows; ++r) row_order_[next_row_[cluster_[find(r)]]++] = r;
    for (std::size_t c = 0; c < n; ++c) {
      const std::size_t id = cluster_[find(rows + c)];
      if (id != none) col_order_[next_col_[id]++] = c;
    }
    return clusters;
  }

  // Permutes cost_ in place so that entry (i, j) is the old (row_order_[i],
  // col_order_[j]) for the m observations kept: each cluster becomes a diagonal block.
  void gather_clusters(std::size_t rows, std::size_t m) noexcept {
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t j = 0; j < m; ++j) row_buffer_[j] = row(r)[col_order_[j]];
      std::copy(row_buffer_.data(), row_buffer_.data() + m, row(r));
    }
    for (std::size_t i = 0; i < rows; ++i) moved_[i] = false;
    for (std::size_t i = 0; i < rows; ++i) {
      if (moved_[i] || row_order_[i] == i) continue;
      std::copy(row(i), row(i) + m, row_buffer_.data());  // the cycle through i: new row j = old row row_order_[j]
      for (std::size_t j = i;;) {
        const std::size_t k = row_order_[j];
        moved_[j] = true;
        if (k == i) {
          std::copy(row_buffer_.data(), row_buffer_.data() + m, row(j));
          break;
        }
        std::copy(row(k), row(k) + m, row(j));
        j = k;
      }
    }
  }

  T* row(std::size_t r) noexcept { return cost_.data() + r * MaxObservations; }

  // The Kalman update with K = P H^T S^-1 in Joseph form, P <- A P A^T + K R K^T
  // with A = I - K H: A's position block I - P_pp S^-1 is R S^-1, its velocity
  // rows [-K_v, I].
  static void correct(Slot& s, const PositionObservation<T>& z) noexcept {
    T res[2], si[3];
    if (!innovation(s, z, res, si)) return;
    T k[8];  // 4x2
    for (int row = 0; row < 4; ++row) {
      const T ph0 = s.p[row * 4 + 0], ph1 = s.p[row * 4 + 1];
      k[row * 2 + 0] = ph0 * si[0] + ph1 * si[1];
      k[row * 2 + 1] = ph0 * si[1] + ph1 * si[2];
    }
    for (int row = 0; row < 4; ++row) s.x[row] += k[row * 2] * res[0] + k[row * 2 + 1] * res[1];
    T a[16]{};
    a[0] = z.xx * si[0] + z.xy * si[1], a[1] = z.xx * si[1] + z.xy * si[2];
    a[4] = z.xy * si[0] + z.yy * si[1], a[5] = z.xy * si[1] + z.yy * si[2];
    for (int row = 2; row < 4; ++row) {
      a[row * 4 + 0] = -k[row * 2], a[row * 4 + 1] = -k[row * 2 + 1], a[row * 4 + row] = T(1);
    }
    T ap[16];
    for (int row = 0; row < 4; ++row) {
      for (int col = 0; col < 4; ++col) {
        T sum = T(0);
        for (int m = 0; m < 4; ++m) sum += a[row * 4 + m] * s.p[m * 4 + col];
        ap[row * 4 + col] = sum;
      }
    }
    for (int row = 0; row < 4; ++row) {
      const T kr0 = k[row * 2] * z.xx + k[row * 2 + 1] * z.xy, kr1 = k[row * 2] * z.xy + k[row * 2 + 1] * z.yy;
      for (int col = row; col < 4; ++col) {
        T sum = kr0 * k[col * 2] + kr1 * k[col * 2 + 1];
        for (int m = 0; m < 4; ++m) sum += ap[row * 4 + m] * a[col * 4 + m];
        s.p[row * 4 + col] = sum;
      }
    }
    for (int row = 0; row < 4; ++row) {
      for (int col = 0; col < row; ++col) s.p[row * 4 + col] = s.p[col * 4 + row];
    }
    make_positive_definite(s.p);
    ++s.hits;
    s.missed = 0;
  }

  // The least pivot of P's correlation matrix kept: rounding errors in a
  // pivot d grow as eps / sqrt(d) through the factor, so a floor well above
  // eps^(2/3) (3.7e-11 in double, 2.4e-5 in float) is one that rounding
  // cannot lose again: correlations stay below 1 - 5e-10 (double).
  static constexpr T pivot_floor = std::numeric_limits<T>::digits > 30 ? T(1e-9) : T(1e-3);
  // The least pivot, relative to its diagonal entry, that the fast check on P
  // itself accepts. Small earlier pivots d amplify rounding in later ones by
  // up to eps / d, so the fast check keeps a margin over pivot_floor that no
  // such error reaches; below it, the correlation matrix is factored.
  static constexpr T fast_pivot_floor = std::numeric_limits<T>::digits > 30 ? T(1e-6) : T(1e-2);

  // Makes the symmetric P positive definite where rounding left it indefinite:
  // the LDL^T pivots of its correlation matrix C = S^-1 P S^-1 (S the standard
  // deviations; scaled, so no product overflows whatever the units) below
  // pivot_floor are raised to it, and P = S C S rebuilt when one was. The
  // rebuild is factored again: should rounding have lost a pivot (below half
  // the floor), the floor grows 1024 times, at most four times. A P whose
  // pivots are above the floor is left exactly as it was.
  static void make_positive_definite(T p[16]) noexcept {
    if (pivots_positive(p)) return;  // the common case, without a square root
    T top = T(0);
    for (int j = 0; j < 4; ++j) top = p[j * 4 + j] > top ? p[j * 4 + j] : top;
    if (!std::isfinite(top)) return;
    T floor = pivot_floor;
    if (!(top > T(0))) top = T(1);
    for (int j = 0; j < 4; ++j) {
      if (!(p[j * 4 + j] > T(0))) p[j * 4 + j] = floor * top;
    }
    if (!floor_pivots(p, floor, floor)) return;
    for (int attempt = 0; attempt < 4 && floor_pivots(p, floor / T(2), floor * T(1024)); ++attempt) floor *= T(1024);
  }

  // Whether P's own LDL^T pivots are finite and above fast_pivot_floor times
  // its diagonal: then it is positive definite and left as it is.
  static bool pivots_positive(const T p[16]) noexcept {
    T l[16]{}, d[4];
    for (int j = 0; j < 4; ++j) {
      T djj = p[j * 4 + j];
      for (int m = 0; m < j; ++m) djj -= l[j * 4 + m] * l[j * 4 + m] * d[m];
      if (!(djj >= fast_pivot_floor * p[j * 4 + j]) || !std::isfinite(djj)) return false;
      d[j] = djj;
      for (int i = j + 1; i < 4; ++i) {
        T lij = p[i * 4 + j];
        for (int m = 0; m < j; ++m) lij -= l[i * 4 + m] * l[j * 4 + m] * d[m];
        l[i * 4 + j] = lij / djj;
      }
    }
    return true;
  }

  // One factorisation of P's correlation matrix whose pivots below `below`
  // are raised to `raised`; rebuilds P and returns true when one was.
  static bool floor_pivots(T p[16], T below, T raised) noexcept {
    T sd[4], l[16]{}, d[4];
    for (int j = 0; j < 4; ++j) sd[j] = std::sqrt(p[j * 4 + j]);
    bool floored = false;
    for (int j = 0; j < 4; ++j) {
      T djj = T(1);
      for (int m = 0; m < j; ++m) djj -= l[j * 4 + m] * l[j * 4 + m] * d[m];
      if (!(djj >= below)) djj = raised, floored = true;
      d[j] = djj;
      l[j * 4 + j] = T(1);
      for (int i = j + 1; i < 4; ++i) {
        T lij = p[i * 4 + j] / sd[i] / sd[j];
        for (int m = 0; m < j; ++m) lij -= l[i * 4 + m] * l[j * 4 + m] * d[m];
        l[i * 4 + j] = lij / djj;
      }
    }
    if (!floored) return false;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j <= i; ++j) {
        T sum = T(0);
        for (int m = 0; m <= j; ++m) sum += l[i * 4 + m] * d[m] * l[j * 4 + m];
        p[i * 4 + j] = p[j * 4 + i] = sum * sd[i] * sd[j];
      }
    }
    return true;
  }

  std::int64_t start(const PositionObservation<T>& z) noexcept {
    for (Slot& s : slots_) {
      if (s.alive) continue;
      s = Slot{};
      s.alive = true, s.matched = true, s.id = next_id_++, s.hits = 1;
      s.x[0] = z.x, s.x[1] = z.y;
      const T v2 = options_.initial_speed_sigma * options_.initial_speed_sigma;
      s.p[0] = z.xx, s.p[1] = s.p[4] = z.xy, s.p[5] = z.yy, s.p[10] = s.p[15] = v2;
      s.state = options_.n_init <= 1 ? TrackState::confirmed : TrackState::tentative;
      return s.id;
    }
    return -1;  // no room: Capacity tracks are live
  }

  void age() noexcept {
    for (Slot& s : slots_) {
      if (!s.alive) continue;
      if (s.matched) {
        if (s.hits >= options_.n_init) s.state = TrackState::confirmed;
        continue;
      }
      ++s.missed;
      if (s.state == TrackState::tentative) {
        s.alive = ++s.tentative_missed <= options_.tentative_misses;
        continue;
      }
      if (s.missed > options_.max_missed) {
        s.alive = false;
        continue;
      }
      s.state = TrackState::coasting;
    }
  }

  TrackerOptions<T> options_{};
  T gate_{0};
  T time_{0};
  bool started_{false};
  std::uint32_t next_id_{0};
  std::array<Slot, Capacity> slots_{};
  std::array<std::size_t, Capacity> live_{};
  std::array<T, Capacity * MaxObservations> cost_{};
  std::array<T, detail::assignment_workspace_size(Capacity, MaxObservations).values> values_{};
  std::array<std::ptrdiff_t, detail::assignment_workspace_size(Capacity, MaxObservations).indices> indices_{};
  std::array<std::ptrdiff_t, Capacity> col_for_row_{};
  // association by clusters
  std::array<std::size_t, Capacity + MaxObservations> parent_{}, cluster_{};
  std::array<std::size_t, Capacity + 1> row_start_{}, col_start_{}, next_row_{}, next_col_{};
  std::array<std::size_t, Capacity> row_order_{};
  std::array<std::size_t, MaxObservations> col_order_{};
  std::array<T, MaxObservations> row_buffer_{};
  std::array<bool, Capacity> moved_{};
  std::array<bool, MaxObservations> usable_{};
  // noise adaptation
  std::array<NoiseSource<T>, max_noise_sources> noise_{};
  std::size_t noise_count_{0};
  std::array<PositionObservation<T>, MaxObservations> scaled_{};
  std::array<Axes, MaxObservations> axes_{};
  std::array<std::size_t, MaxObservations> noise_of_{};
  struct PairTerms {
    T q[2], t[2], nis;
    bool kept{false};
  };
  std::array<PairTerms, MaxObservations> pairs_{};
};

}  // namespace rangefuse
