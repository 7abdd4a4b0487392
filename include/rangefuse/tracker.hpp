// Multi-target tracking in the ground frame: an interacting multiple model
// (IMM) filter per track, Mahalanobis gating and optimal assignment
// (detail/assignment.hpp).
// Heap-free: at most Capacity live tracks and MaxObservations observations per
// update, all storage inside the object; templated on the scalar (float on a
// Cortex-M4F).
//
// State (x, y, vx, vy), ground units and seconds. Prediction over dt with white
// acceleration noise of density accel_sigma^2 (the discrete white-noise
// acceleration model): F = [[I, dt I], [0, I]],
// Q = accel_sigma^2 [[dt^4/4 I, dt^3/2 I], [dt^3/2 I, dt^2 I]].
// An observation is a position with its 2x2 covariance R (the ranger's).
//
// Manoeuvres (IMM, Blom and Bar-Shalom 1988; Bar-Shalom, Li and Kirubarajan,
// "Estimation with Applications to Tracking and Navigation", 11.6.6): two such
// constant-velocity models run side by side, a quiet one (accel_sigma) and a
// manoeuvring one (manoeuvre_sigma), with mode probabilities mu. The modes
// switch as a symmetric Markov chain of rate manoeuvre_rate (switches per
// second each way): over dt the switch probability is (1 - exp(-2 rate dt))/2.
// Each prediction first mixes the models: c_j = sum_i Pi_ij mu_i, the mixing
// weights w_ij = Pi_ij mu_i / c_j, x0_j = sum_i w_ij x_i and
// P0_j = sum_i w_ij (P_i + (x_i - x0_j)(x_i - x0_j)^T); then predicts each and
// sets mu_j = c_j. An update corrects each model and weighs mu_j by its
// likelihood N(r_j; 0, S_j). The track's estimate (gating, association, views)
// is the moment-matched mixture x = sum_j mu_j x_j,
// P = sum_j mu_j (P_j + (x_j - x)(x_j - x)^T). With manoeuvre_sigma = 0 the
// track is the quiet model alone, a plain constant-velocity Kalman filter.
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
// Physical size (size_cue): an observation may carry the object's height H
// (m, e.g. rangers.hpp's object_height: box height times range) and its
// variance. Each track keeps a height estimate, a random walk of
// height_drift m/sqrt(s) corrected by a scalar Kalman filter, and the
// association cost of a pair with both heights known gains
// min((H_z - H_t)^2 / (var_z + var_t), gate): a cue that tells two people of
// different heights apart at the same place, capped so that an occluded
// (short) box never forbids its true track. A height that far from the
// track's (beyond the cap) does not correct it. A person's height persists;
// DeepSORT and ByteTrack do not use it.
//
// Image-plane overlap (iou_weight > 0): an observation may carry its
// detector box (pixels). Each track predicts its box with an alpha-beta
// filter of every edge (alpha 1, beta box_rate_gain: the edges move at a rate
// r, and a matched box b measured after `age` seconds gives
// r <- r + beta (b - b_pred) / age and then b_pred = b), and the cost of a
// pair with both boxes known gains iou_weight (1 - IoU(b_pred, b)): at most
// iou_weight, so a box cut by occlusion never forbids its track. The boxes
// live in one camera's image; a track seen by another camera, or by a camera
// that turned, loses the cue until its box is measured again (a wrong
// prediction costs at most iou_weight).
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
// against a size prior), which an observation's bias carries (the scales apply
// to the rest). Up to max_noise_sources distinct masks adapt; others keep R as
// it is.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "rangefuse/box.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/detail/assignment.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {

enum class TrackState : std::uint8_t { tentative, confirmed, coasting };

template <class T>
struct TrackerOptions {
  T accel_sigma{T(1)};                                 // m/s^2, process noise (the quiet model)
  T manoeuvre_sigma{T(10)};                            // m/s^2, the manoeuvring model's; 0: no IMM
  T manoeuvre_rate{T(1)};                              // mode switches per second, each way
  T gate_probability{T(0.997)};                        // chi-square gate, 2 dof
  T max_distance{std::numeric_limits<T>::infinity()};  // extra Euclidean gate, ground units
  int n_init{3};                                       // hits to confirm
  int max_missed{5};                                   // misses a confirmed track survives
  int tentative_misses{1};                             // misses a tentative track survives, in all
  T initial_speed_sigma{T(2)};                         // m/s, prior velocity spread of a new track
  bool adapt_noise{true};                              // learn each source's noise scale (above)
  int noise_window{200};                               // pairs: the effective window of the means
  T noise_scale_min{T(1)}, noise_scale_max{T(1e4)};    // bounds of a learnt variance scale
  bool size_cue{true};                                 // associate on the observations' heights too
  T iou_weight{T(0)};                                  // cost of no overlap of the boxes; 0: the cue is off
};

// m/sqrt(s): how fast a track's height may drift (posture, box fit).
template <class T>
constexpr T height_drift = T(0.02);

// The largest accel_sigma and manoeuvre_sigma (m/s^2) and initial_speed_sigma
// (m/s): far beyond any object's, and small enough that Q's sigma^2 dt^4 and
// the prior's sigma^2 stay finite (3e221 overflowed sigma^2 and put NaN in P).
template <class T>
constexpr T max_motion_sigma = std::numeric_limits<T>::digits > 30 ? T(1e6) : T(1e3);

// The largest iou_weight (it keeps every assignment's total cost finite).
template <class T>
constexpr T max_iou_weight = T(1e6);

// The beta of each track's alpha-beta filter of its box edges (above).
template <class T>
constexpr T box_rate_gain = T(0.5);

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
// mask of the sources that measured it (its noise adapts per mask). A
// second-pass observation (ByteTrack's low-score detection) is matched only
// to the tracks the others left unmatched, and never starts a track. height
// and height_var are the object's physical height (m) and its variance, NaN
// when unknown (the size cue, above). box is the detector's box (pixels),
// NaN when unknown (the overlap cue). The bias is the part of the covariance
// that is one error repeated in every frame (a fixed camera's calibration, an
// object's height against a size prior; zero: none): a track filters on the
// rest and carries its last observation's bias (TrackView::bias), which no
// number of frames averages out. Where the rest is not a covariance the filter
// can invert, the whole covariance is filtered and no bias kept.
template <class T>
struct PositionObservation {
  T x, y;
  T xx, xy, yy;
  std::uint32_t source{0};
  bool second_pass{false};
  T height{std::numeric_limits<T>::quiet_NaN()};
  T height_var{std::numeric_limits<T>::quiet_NaN()};
  Box<T> box{nan_box<T>()};
  T bias_xx{0}, bias_xy{0}, bias_yy{0};
};

template <class T>
struct TrackView {
  std::uint32_t id;
  TrackState state;
  T x, y, vx, vy;
  T p[16];                    // row-major 4x4 state covariance
  T manoeuvre_probability{};  // mu of the manoeuvring model (0 without IMM)
  T height{}, height_var{};   // the physical height (m) and its variance; NaN unknown
  Box<T> box{nan_box<T>()};   // the box predicted to the tracker's time (pixels); NaN unknown
  // (xx, xy, yy): the last observation's bias; the position's covariance is
  // p's top-left 2x2 block plus it.
  T bias[3]{};
};

// A live track's whole filter state, for saving and restoring a tracker.
template <class T>
struct TrackRecord {
  std::uint32_t id;
  TrackState state;
  int hits, missed, tentative_missed;
  T x[4];
  T p[16];
  // The IMM's models (quiet, manoeuvring) and their probabilities; all mu
  // zero (a record of a tracker without IMM) starts both models at (x, p).
  T model_x[2][4];
  T model_p[2][16];
  T mu[2];
  T height{std::numeric_limits<T>::quiet_NaN()}, height_var{std::numeric_limits<T>::quiet_NaN()};  // NaN: unknown
  // The box predicted to the tracker's time (NaN: unknown), its edges' rates
  // (pixels/s) and the seconds since it was last measured.
  Box<T> box{nan_box<T>()};
  Box<T> box_rate{};
  T box_age{0};
  T bias[3]{};  // the last observation's bias (xx, xy, yy)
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
    const T most = max_motion_sigma<T>;
    const bool imm = std::isfinite(o.manoeuvre_sigma) && o.manoeuvre_sigma >= T(0) && o.manoeuvre_sigma <= most &&
                     is_positive_finite(o.manoeuvre_rate);
    const bool motion = is_positive_finite(o.accel_sigma) && o.accel_sigma <= most &&
                        is_positive_finite(o.initial_speed_sigma) && o.initial_speed_sigma <= most;
    const bool ok = imm && motion && o.gate_probability > T(0) && o.gate_probability < T(1) &&
                    !std::isnan(o.max_distance) && o.max_distance > T(0) && o.n_init >= 1 && o.max_missed >= 0 &&
                    o.tentative_misses >= 0 && o.noise_window >= 1 && is_positive_finite(o.noise_scale_min) &&
                    is_positive_finite(o.noise_scale_max) && o.noise_scale_min <= T(1) && o.noise_scale_max >= T(1) &&
                    o.iou_weight >= T(0) && o.iou_weight <= max_iou_weight<T>;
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
    alive_.fill(false);
    slots_in_use_ = 0;
    noise_count_ = 0;
    return Status::ok;
  }

  // Predicts every track to time t, assigns the observations (the second-pass
  // ones then to the tracks left), updates, starts tracks for unmatched
  // first-pass observations (while capacity lasts) and ages the rest.
  // ids[i] gets observation i's track id, or -1 (invalid observation, or no room).
  Status update(const PositionObservation<T>* z, std::size_t n, T t, std::int64_t* ids) noexcept {
    if (n > MaxObservations) return Status::too_many_observations;
    if (!std::isfinite(t) || (started_ && t < time_)) return Status::invalid_time;
    const T dt = started_ ? t - time_ : T(0);
    time_ = t, started_ = true;
    const T switch_probability = (T(1) - std::exp(T(-2) * options_.manoeuvre_rate * dt)) / T(2);
    for (std::size_t k = 0; k < slots_in_use_; ++k) {  // a dead slot's fields are never read: left untouched
      if (alive_[k]) predict(slots_[k], dt, switch_probability), slots_[k].matched = false;
    }
    for (std::size_t i = 0; i < n; ++i) ids[i] = -1, scaled_[i] = scaled(z[i], i);
    associate(scaled_.data(), n, ids, false);
    associate(scaled_.data(), n, ids, true);  // low-score observations, to the tracks left
    if (imm() && dt != T(0)) {
      for (std::size_t k = 0; k < slots_in_use_; ++k) {
        if (alive_[k] && !slots_[k].matched) combine_models(slots_[k]);  // its prediction, whole
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (ids[i] < 0 && usable_[i] && !scaled_[i].second_pass) ids[i] = start(scaled_[i]);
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
    for (std::size_t k = 0; k < slots_in_use_; ++k) live += alive_[k];
    return live;
  }

  // Calls f(TrackView) for every live track.
  template <class F>
  void for_each(F&& f) const noexcept {
    for (std::size_t k = 0; k < slots_in_use_; ++k) {
      if (!alive_[k]) continue;
      const Slot& s = slots_[k];
      TrackView<T> v{s.id, s.state, s.x[0], s.x[1], s.x[2], s.x[3], {}, imm() ? s.mu[1] : T(0), s.height, s.height_var};
      v.box = s.box;
      for (int j = 0; j < 16; ++j) v.p[j] = s.p[j];
      for (int j = 0; j < 3; ++j) v.bias[j] = s.bias[j];
      f(v);
    }
  }

  // Calls f(id, state) for every live track, in slot order.
  template <class F>
  void for_each_state(F&& f) const noexcept {
    for (std::size_t k = 0; k < slots_in_use_; ++k) {
      if (alive_[k]) f(slots_[k].id, slots_[k].state);
    }
  }

  // The chi-square gate on d^2 (from gate_probability).
  T gate() const noexcept { return gate_; }

  const TrackerOptions<T>& options() const noexcept { return options_; }
  TrackerClock<T> clock() const noexcept { return {time_, started_, next_id_}; }

  // Calls f(TrackRecord) for every live track, in slot order.
  template <class F>
  void for_each_record(F&& f) const noexcept {
    records_of(slots_.data(), alive_.data(), slots_in_use_, f);
  }

  // Replaces every track by `records` (at most Capacity, ids below clock.next_id
  // and distinct, each estimate valid_gaussian) and sets the clock: the state
  // for_each_record and clock() saved. An invalid one changes nothing.
  Status restore(const TrackRecord<T>* records, std::size_t n, const TrackerClock<T>& clock) noexcept {
    if (n > Capacity || !std::isfinite(clock.time)) return Status::invalid_tracker_state;
    for (std::size_t i = 0; i < n; ++i) {
      const TrackRecord<T>& r = records[i];
      if (r.id >= clock.next_id || static_cast<int>(r.state) > 2 || r.hits < 0 || r.missed < 0 ||
          r.tentative_missed < 0 || !valid_gaussian(r.x, r.p) || !valid_mode_probabilities(r.mu) || !valid_models(r) ||
          !valid_height(r.height, r.height_var) || !valid_box_state(r) ||
          !valid_bias(r.bias[0], r.bias[1], r.bias[2])) {
        return Status::invalid_tracker_state;
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (records[j].id == r.id) return Status::invalid_tracker_state;
      }
    }
    for (Slot& slot : slots_) slot = Slot{};
    for (std::size_t k = 0; k < Capacity; ++k) alive_[k] = k < n;
    slots_in_use_ = n;
    for (std::size_t i = 0; i < n; ++i) {
      Slot& slot = slots_[i];
      const TrackRecord<T>& r = records[i];
      slot.id = r.id, slot.state = r.state, slot.hits = r.hits, slot.missed = r.missed;
      slot.tentative_missed = r.tentative_missed;
      slot.height = r.height, slot.height_var = r.height_var;
      slot.box = r.box, slot.box_rate = r.box_rate, slot.box_age = r.box_age;
      for (int j = 0; j < 3; ++j) slot.bias[j] = r.bias[j];
      copy(r.x, r.p, slot.x, slot.p);
      const bool fresh = r.mu[0] == T(0) && r.mu[1] == T(0);
      const T total = r.mu[0] + r.mu[1];
      const bool normalised = std::fabs(total - T(1)) <= T(4) * std::numeric_limits<T>::epsilon();
      for (int m = 0; m < 2; ++m) {
        copy(fresh ? r.x : r.model_x[m], fresh ? r.p : r.model_p[m], slot.model[m].x, slot.model[m].p);
        slot.mu[m] = fresh ? T(0.5) : normalised ? r.mu[m] : r.mu[m] / total;  // as saved, bit for bit
      }
    }
    time_ = clock.time, started_ = clock.started, next_id_ = clock.next_id;
    return Status::ok;
  }

 private:
  struct Gaussian {
    T x[4]{};
    T p[16]{};
  };

  // A track: its estimate (x, p), with IMM the mixture of its two models.
  struct Slot {
    bool matched{false};
    std::uint32_t id{0};
    TrackState state{TrackState::tentative};
    int hits{0}, missed{0}, tentative_missed{0};
    T x[4]{};
    T p[16]{};
    Gaussian model[2]{};
    T mu[2]{T(0.5), T(0.5)};
    T height{std::numeric_limits<T>::quiet_NaN()}, height_var{std::numeric_limits<T>::quiet_NaN()};
    Box<T> box{nan_box<T>()};  // predicted to the tracker's time; NaN: unknown
    Box<T> box_rate{};         // pixels/s of each edge
    T box_age{0};              // seconds since the box was measured
    T bias[3]{};               // the last observation's bias (xx, xy, yy)
  };

  bool imm() const noexcept { return options_.manoeuvre_sigma > T(0); }

  // f(TrackRecord) for each live slot of slots[0, in_use).
  template <class F>
  static void records_of(const Slot* slots, const bool* alive, std::size_t in_use, F&& f) noexcept {
    for (std::size_t k = 0; k < in_use; ++k) {
      if (!alive[k]) continue;
      const Slot& s = slots[k];
      TrackRecord<T> r{};
      r.id = s.id, r.state = s.state, r.hits = s.hits, r.missed = s.missed, r.tentative_missed = s.tentative_missed;
      r.height = s.height, r.height_var = s.height_var;
      r.box = s.box, r.box_rate = s.box_rate, r.box_age = s.box_age;
      for (int j = 0; j < 3; ++j) r.bias[j] = s.bias[j];
      copy(s.x, s.p, r.x, r.p);
      for (int m = 0; m < 2; ++m) copy(s.model[m].x, s.model[m].p, r.model_x[m], r.model_p[m]), r.mu[m] = s.mu[m];
      f(r);
    }
  }

 public:
  // The filter's whole state (tracks, clock, noise adaptation) without the
  // update's scratch: what save() keeps and load() puts back, so that a
  // ReorderingTracker can re-filter from an earlier update.
  struct State {
    std::array<Slot, Capacity> slots{};
    std::array<bool, Capacity> alive{};
    T time{0};
    bool started{false};
    std::uint32_t next_id{0};
    std::array<NoiseSource<T>, max_noise_sources> noise{};
    std::size_t noise_count{0};
    std::size_t slots_in_use{0};  // alive[k] is read only below it
  };

  // for_each_record, clock() and for_each_noise_source of a state save() kept.
  template <class F>
  static void for_each_record_of(const State& state, F&& f) noexcept {
    records_of(state.slots.data(), state.alive.data(), state.slots_in_use, f);
  }
  static TrackerClock<T> clock_of(const State& state) noexcept { return {state.time, state.started, state.next_id}; }
  template <class F>
  static void for_each_noise_source_of(const State& state, F&& f) noexcept {
    for (std::size_t k = 0; k < state.noise_count; ++k) f(state.noise[k]);
  }

  // Copies the state into s: the slots in use, in one block (dead ones too:
  // their fields are never read), so time grows with them, not with Capacity.
  void save(State& s) const noexcept {
    std::copy(alive_.begin(), alive_.begin() + slots_in_use_, s.alive.begin());
    std::copy(slots_.begin(), slots_.begin() + slots_in_use_, s.slots.begin());
    s.slots_in_use = slots_in_use_;
    s.time = time_, s.started = started_, s.next_id = next_id_;
    for (std::size_t k = 0; k < noise_count_; ++k) s.noise[k] = noise_[k];
    s.noise_count = noise_count_;
  }

  // Puts back a state save() kept (with the same options).
  void load(const State& s) noexcept {
    std::copy(s.alive.begin(), s.alive.begin() + s.slots_in_use, alive_.begin());
    std::fill(alive_.begin() + s.slots_in_use, alive_.begin() + std::max(slots_in_use_, s.slots_in_use), false);
    std::copy(s.slots.begin(), s.slots.begin() + s.slots_in_use, slots_.begin());
    slots_in_use_ = s.slots_in_use;
    time_ = s.time, started_ = s.started, next_id_ = s.next_id;
    for (std::size_t k = 0; k < s.noise_count; ++k) noise_[k] = s.noise[k];
    noise_count_ = s.noise_count;
  }

 private:
  static void copy(const T* x, const T* p, T* x_out, T* p_out) noexcept {
    for (int k = 0; k < 4; ++k) x_out[k] = x[k];
    for (int k = 0; k < 16; ++k) p_out[k] = p[k];
  }

  // Both NaN (unknown), or a finite height with a positive finite variance.
  static bool valid_height(T height, T variance) noexcept {
    return (std::isnan(height) && std::isnan(variance)) || (std::isfinite(height) && is_positive_finite(variance));
  }

  static bool has_height(const PositionObservation<T>& z) noexcept {
    return std::isfinite(z.height) && is_positive_finite(z.height_var);
  }

  // The size cue's cost of the pair: (H_z - H_t)^2 / (var_z + var_t), at most
  // the gate; 0 when either height is unknown or the cue is off.
  T size_cost(const Slot& s, const PositionObservation<T>& z) const noexcept {
    if (!options_.size_cue || !has_height(z) || std::isnan(s.height)) return T(0);
    const T d = z.height - s.height, cost = d * d / (z.height_var + s.height_var);
    return cost < gate_ ? cost : gate_;
  }

  // Corrects the track's height by the observation's (a scalar Kalman update)
  // unless the two disagree beyond the cap; a track without one takes it.
  void correct_height(Slot& s, const PositionObservation<T>& z) const noexcept {
    if (!has_height(z)) return;
    if (std::isnan(s.height)) {
      s.height = z.height, s.height_var = z.height_var;
      return;
    }
    const T total = s.height_var + z.height_var, d = z.height - s.height;
    if (!(d * d < gate_ * total)) return;
    s.height += s.height_var / total * d;
    s.height_var = s.height_var * (z.height_var / total);
  }

  static bool has_box(const Box<T>& b) noexcept { return b.well_formed() && b.area() > T(0); }
  static bool finite_edges(const Box<T>& b) noexcept {
    return std::isfinite(b.x1) && std::isfinite(b.y1) && std::isfinite(b.x2) && std::isfinite(b.y2);
  }

  // Unknown (every edge NaN) or a box of positive area, with finite rates and a finite age >= 0.
  static bool valid_box_state(const TrackRecord<T>& r) noexcept {
    const bool unknown = std::isnan(r.box.x1) && std::isnan(r.box.y1) && std::isnan(r.box.x2) && std::isnan(r.box.y2);
    return finite_edges(r.box_rate) && std::isfinite(r.box_age) && r.box_age >= T(0) && (unknown || has_box(r.box));
  }

  // The overlap cue's cost of the pair: iou_weight (1 - IoU) of the track's
  // predicted box and the observation's; 0 when either is unknown or the cue off.
  T overlap_cost(const Slot& s, const PositionObservation<T>& z) const noexcept {
    if (!(options_.iou_weight > T(0)) || !has_box(z.box) || !has_box(s.box)) return T(0);
    return options_.iou_weight * (T(1) - iou(s.box, z.box));
  }

  // The alpha-beta correction of the track's box by the observation's (the
  // header's equations); a track without one takes it, at rest.
  static void correct_box(Slot& s, const PositionObservation<T>& z) noexcept {
    if (!has_box(z.box)) return;
    if (has_box(s.box) && s.box_age > T(0)) {
      const T gain = box_rate_gain<T> / s.box_age;
      Box<T>& v = s.box_rate;
      const Box<T> rate{v.x1 + gain * (z.box.x1 - s.box.x1), v.y1 + gain * (z.box.y1 - s.box.y1),
                        v.x2 + gain * (z.box.x2 - s.box.x2), v.y2 + gain * (z.box.y2 - s.box.y2)};
      if (finite_edges(rate)) v = rate;
    } else if (!has_box(s.box)) {
      s.box_rate = Box<T>{};
    }
    s.box = z.box, s.box_age = T(0);
  }

  // The box moved at its rates over dt; a prediction that leaves the scalar's
  // range or folds the box over is forgotten (the cue waits for the next box).
  static void predict_box(Slot& s, T dt) noexcept {
    if (!has_box(s.box)) return;
    const Box<T>& v = s.box_rate;
    const Box<T> moved{s.box.x1 + v.x1 * dt, s.box.y1 + v.y1 * dt, s.box.x2 + v.x2 * dt, s.box.y2 + v.y2 * dt};
    const T age = s.box_age + dt;
    if (has_box(moved) && std::isfinite(age)) {
      s.box = moved, s.box_age = age;
    } else {
      s.box = nan_box<T>(), s.box_rate = Box<T>{}, s.box_age = T(0);
    }
  }

  // A saved estimate the filter can go on from: x finite and p a covariance,
  // finite with a positive diagonal, symmetric to rounding and positive
  // semi-definite to rounding (a track started from an observation whose
  // covariance is nearly singular keeps such a p, and its state must load).
  // Tested on the correlation matrix r_ij = p_ij / (s_i s_j), s_i = sqrt(p_ii)
  // (no product overflows, whatever the units), whose Cholesky pivots must not
  // fall below -64 eps: [[1, 2], [2, 1]] (a pivot of -3) is refused.
  static bool valid_gaussian(const T x[4], const T p[16]) noexcept {
    T sd[4];
    for (int i = 0; i < 4; ++i) {
      if (!std::isfinite(x[i]) || !is_positive_finite(p[5 * i])) return false;
      sd[i] = std::sqrt(p[5 * i]);
    }
    T r[16];
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) r[4 * i + j] = i == j ? T(1) : p[4 * i + j] / sd[i] / sd[j];
    }
    const T tolerance = T(64) * std::numeric_limits<T>::epsilon();
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < i; ++j) {
        if (!std::isfinite(r[4 * i + j]) || !(std::fabs(r[4 * i + j] - r[4 * j + i]) <= tolerance)) return false;
      }
    }
    return correlation_factorises(r);
  }

  // Whether the symmetric correlation matrix r (unit diagonal) is positive
  // semi-definite to rounding: its Cholesky pivots stay above -64 eps (a pivot
  // at or below zero, up to rounding, factors as zero: its column is dependent).
  static bool correlation_factorises(const T r[16]) noexcept {
    const T tolerance = T(64) * std::numeric_limits<T>::epsilon();
    T l[16]{};
    for (int j = 0; j < 4; ++j) {
      T pivot = r[5 * j];
      for (int k = 0; k < j; ++k) pivot -= l[4 * j + k] * l[4 * j + k];
      if (!(pivot >= -tolerance)) return false;
      l[5 * j] = pivot > T(0) ? std::sqrt(pivot) : T(0);
      for (int i = j + 1; i < 4; ++i) {
        T sum = r[4 * i + j];
        for (int k = 0; k < j; ++k) sum -= l[4 * i + k] * l[4 * j + k];
        if (l[5 * j] > T(0)) {
          l[4 * i + j] = sum / l[5 * j];
        } else if (!(std::fabs(sum) <= tolerance)) {
          return false;  // a dependent column must be dependent in every row
        }
      }
    }
    return true;
  }

  // Both models' estimates valid_gaussian, unless mu is all zero (the models
  // start from the track's own estimate).
  static bool valid_models(const TrackRecord<T>& r) noexcept {
    if (r.mu[0] == T(0) && r.mu[1] == T(0)) return true;
    return valid_gaussian(r.model_x[0], r.model_p[0]) && valid_gaussian(r.model_x[1], r.model_p[1]);
  }

  // Finite, non-negative, and either both zero or of a positive sum.
  static bool valid_mode_probabilities(const T mu[2]) noexcept {
    return std::isfinite(mu[0]) && std::isfinite(mu[1]) && mu[0] >= T(0) && mu[1] >= T(0);
  }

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
  // adaptation is off or its covariance unusable. usable_[i] says whether it
  // is usable, as given and so as scaled (an unusable scaling is not applied).
  PositionObservation<T> scaled(const PositionObservation<T>& given, std::size_t i) noexcept {
    const PositionObservation<T> z = without_bias(given);
    noise_of_[i] = max_noise_sources;
    usable_[i] = usable(z);
    if (!usable_[i]) return z;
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

  // Keeps the terms of the pair (track s, observation c), before the update
  // corrects s. The scale terms q, t come from the quiet model's prediction
  // (the track itself without IMM): the mixture's covariance grows with the
  // manoeuvre probability, which a too-confident source raises, and would
  // explain the source's excess noise away as manoeuvres. The NIS is the
  // mixture's, as gated: `gated_nis` when the gate kept it (else NaN).
  void record_innovation(const Slot& s, const PositionObservation<T>& z, std::size_t c, T gated_nis) noexcept {
    if (noise_of_[c] == max_noise_sources || s.hits < 2) return;
    PairTerms& pair = pairs_[c];
    pair.nis = gated_nis;
    if (std::isnan(gated_nis) && !nis(s, z, &pair.nis)) return;
    const T* x = imm() ? s.model[0].x : s.x;
    const T* p = imm() ? s.model[0].p : s.p;
    const Axes& a = axes_[c];
    const T u[2][2] = {{a.ux, a.uy}, {-a.uy, a.ux}};
    const T l[2] = {a.l1, a.l2};
    for (int axis = 0; axis < 2; ++axis) {
      const T ux = u[axis][0], uy = u[axis][1], along = ux * (z.x - x[0]) + uy * (z.y - x[1]);
      const T spread = ux * (p[0] * ux + p[1] * uy) + uy * (p[4] * ux + p[5] * uy);
      pair.q[axis] = along * along / l[axis], pair.t[axis] = spread / l[axis];
    }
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

  // A bias the filter can carry: finite, with a non-negative diagonal.
  static bool valid_bias(T xx, T xy, T yy) noexcept {
    return std::isfinite(xx) && std::isfinite(xy) && std::isfinite(yy) && xx >= T(0) && yy >= T(0);
  }

  // The observation with the covariance the filter weighs: the part new each
  // frame, cov - bias, and its bias kept; the whole one with no bias where
  // that part is not invertible or the bias not valid_bias.
  static PositionObservation<T> without_bias(const PositionObservation<T>& z) noexcept {
    if (z.bias_xx == T(0) && z.bias_xy == T(0) && z.bias_yy == T(0)) return z;
    PositionObservation<T> rest = z;
    rest.xx = z.xx - z.bias_xx, rest.xy = z.xy - z.bias_xy, rest.yy = z.yy - z.bias_yy;
    if (valid_bias(z.bias_xx, z.bias_xy, z.bias_yy) && usable(rest)) return rest;
    rest = z;
    rest.bias_xx = rest.bias_xy = rest.bias_yy = T(0);
    return rest;
  }

  static void keep_bias(Slot& s, const PositionObservation<T>& z) noexcept {
    s.bias[0] = z.bias_xx, s.bias[1] = z.bias_xy, s.bias[2] = z.bias_yy;
  }

  static bool usable(const PositionObservation<T>& z) noexcept {
    const bool finite =
        std::isfinite(z.x) && std::isfinite(z.y) && std::isfinite(z.xx) && std::isfinite(z.xy) && std::isfinite(z.yy);
    T inv[3];
    return finite && inverse2(z.xx, z.xy, z.yy, inv);
  }

  // Diagonal entries in [least, most] keep a c and det = a c - b^2 (also when
  // it cancels to 1e-16 of a c, or 1e-7 in float) normal and finite: an
  // inverse computed directly, with one division.
  static constexpr T inverse_direct_least = std::numeric_limits<T>::digits > 30 ? T(1e-100) : T(1e-10);
  static constexpr T inverse_direct_most = std::numeric_limits<T>::digits > 30 ? T(1e150) : T(1e18);

  // The inverse [[a, b], [b, c]]^-1 of a positive-definite 2x2 matrix, directly
  // in the common range, else scaled by its largest entry so that neither det
  // nor the result overflows; false when it is not positive definite.
  static bool inverse2(T a, T b, T c, T out[3]) noexcept {
    if (!(a > T(0) && c > T(0))) return false;
    const T scale = a > c ? a : c, least = a < c ? a : c;
    if (least >= inverse_direct_least && scale <= inverse_direct_most) {
      const T det = a * c - b * b;
      if (!(det > T(0))) return false;
      const T inv = T(1) / det;
      out[0] = c * inv, out[1] = -b * inv, out[2] = a * inv;
      return std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]);
    }
    const T as = a / scale, bs = b / scale, cs = c / scale;
    const T det = as * cs - bs * bs;  // in (0, 1] when positive definite
    if (!(det > T(0))) return false;
    const T inv = T(1) / (det * scale);
    out[0] = cs * inv, out[1] = -bs * inv, out[2] = as * inv;
    return std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]);
  }

  // Predicts the track over dt: its one model, or the IMM's mixing, the
  // prediction of each model and their mixture (the header's equations).
  void predict(Slot& s, T dt, T switch_probability) const noexcept {
    if (dt == T(0)) return;
    predict_box(s, dt);
    if (!std::isnan(s.height)) {
      const T grown = s.height_var + height_drift<T> * height_drift<T> * dt;
      if (std::isfinite(grown)) s.height_var = grown;
    }
    if (!imm()) return predict_model(s.x, s.p, dt, options_.accel_sigma);
    mix_models(s, switch_probability);
    predict_model(s.model[0].x, s.model[0].p, dt, options_.accel_sigma);
    predict_model(s.model[1].x, s.model[1].p, dt, options_.manoeuvre_sigma);
    combine_positions(s);
  }

  // The mixture's position and position covariance alone: all that gating and
  // association read. A track the update corrects combines its models
  // afterwards; one left unmatched combines them whole (combine_models) then.
  static void combine_positions(Slot& s) noexcept {
    const Gaussian &m0 = s.model[0], &m1 = s.model[1];
    const T d[2] = {m1.x[0] - m0.x[0], m1.x[1] - m0.x[1]};
    const T a = s.mu[0], b = s.mu[1], ab = a * b;
    s.x[0] = m0.x[0] + b * d[0], s.x[1] = m0.x[1] + b * d[1];
    s.p[0] = a * m0.p[0] + b * m1.p[0] + ab * d[0] * d[0];
    s.p[1] = s.p[4] = a * m0.p[1] + b * m1.p[1] + ab * d[0] * d[1];
    s.p[5] = a * m0.p[5] + b * m1.p[5] + ab * d[1] * d[1];
  }

  // x <- F x, P <- F P F^T + Q (rows and columns in the order x, y, vx, vy).
  // With P's position block A, position-velocity block B and velocity block
  // C, F P F^T = [[A + dt (B + B^T) + dt^2 C, B + dt C], [., C]]. Its upper
  // triangle, each position entry as (A_ab + dt B_ba) + dt (B + dt C)_ab, is
  // mirrored, so P stays exactly symmetric.
  static void predict_model(T* RANGEFUSE_RESTRICT x, T* RANGEFUSE_RESTRICT p, T dt, T accel_sigma) noexcept {
    x[0] += dt * x[2], x[1] += dt * x[3];
    const T q = accel_sigma * accel_sigma, dt2 = dt * dt;
    const T qpp = q * dt2 * dt2 / T(4), qpv = q * dt2 * dt / T(2), qvv = q * dt2;
    const T b00 = p[2] + dt * p[10], b01 = p[3] + dt * p[11];  // (B + dt C): x and y rows
    const T b10 = p[6] + dt * p[14], b11 = p[7] + dt * p[15];
    p[0] = (p[0] + dt * p[2]) + dt * b00 + qpp;
    p[1] = (p[1] + dt * p[6]) + dt * b01;
    p[5] = (p[5] + dt * p[7]) + dt * b11 + qpp;
    p[2] = b00 + qpv, p[3] = b01, p[6] = b10, p[7] = b11 + qpv;
    p[10] += qvv, p[15] += qvv;
    p[4] = p[1], p[8] = p[2], p[9] = p[6], p[12] = p[3], p[13] = p[7], p[14] = p[11];
    make_positive_definite(p);  // after a long gap Q's rank-one block dwarfs the rest
  }

  // The moment-matched mixture of the two models at weights (a, b), a + b = 1:
  // x = a x_0 + b x_1 and sum_m w_m (P_m + (x_m - x)(x_m - x)^T), which for two
  // is a P_0 + b P_1 + a b d d^T with d = x_1 - x_0 (symmetric by construction).
  static void mixture(const Gaussian& m0, const Gaussian& m1, T a, T b, T* RANGEFUSE_RESTRICT out_x,
                      T* RANGEFUSE_RESTRICT out_p) noexcept {
    T d[4];
    for (int k = 0; k < 4; ++k) d[k] = m1.x[k] - m0.x[k];
    for (int k = 0; k < 4; ++k) out_x[k] = m0.x[k] + b * d[k];
    const T ab = a * b;
    for (int r = 0; r < 4; ++r) {  // whole rows (they vectorise), then the upper triangle mirrored
      const T abd = ab * d[r];
      for (int c = 0; c < 4; ++c) out_p[r * 4 + c] = a * m0.p[r * 4 + c] + b * m1.p[r * 4 + c] + abd * d[c];
    }
    for (int r = 0; r < 4; ++r) {
      for (int c = r + 1; c < 4; ++c) out_p[c * 4 + r] = out_p[r * 4 + c];
    }
  }

  // The IMM's mixing step: each model restarts from the mixture of both,
  // weighted by w_ij = Pi_ij mu_i / c_j; mu becomes the predicted c. (The
  // mixtures of positive-definite P are positive definite; the prediction
  // that follows repairs rounding.)
  static void mix_models(Slot& s, T switch_probability) noexcept {
    const T stay = T(1) - switch_probability;
    const T c[2] = {stay * s.mu[0] + switch_probability * s.mu[1], switch_probability * s.mu[0] + stay * s.mu[1]};
    T x[2][4], p[2][16];  // the mixed models, before they replace the models
    for (int j = 0; j < 2; ++j) {
      if (!(c[j] > T(0))) {  // a model of probability 0 that none switches into keeps its state
        copy(s.model[j].x, s.model[j].p, x[j], p[j]);
        continue;
      }
      const T from_quiet = (j == 0 ? stay : switch_probability) * s.mu[0] / c[j];
      mixture(s.model[0], s.model[1], from_quiet, T(1) - from_quiet, x[j], p[j]);
    }
    for (int j = 0; j < 2; ++j) copy(x[j], p[j], s.model[j].x, s.model[j].p), s.mu[j] = c[j];
  }

  // The track's estimate: the mixture of its models at their probabilities,
  // repaired where rounding lost a pivot (a b d d^T may dwarf the rest).
  static void combine_models(Slot& s) noexcept {
    mixture(s.model[0], s.model[1], s.mu[0], s.mu[1], s.x, s.p);
    make_positive_definite(s.p);
  }

  // Innovation r = z - H x and S^-1 for S = H P H^T + R; false when S is not positive definite.
  static bool innovation(const T x[4], const T p[16], const PositionObservation<T>& z, T r[2], T s_inv[3]) noexcept {
    r[0] = z.x - x[0], r[1] = z.y - x[1];
    return inverse2(p[0] + z.xx, p[1] + z.xy, p[5] + z.yy, s_inv);
  }

  // Gates the (track, observation) pairs, then assigns optimally within each
  // connected component of the allowed pairs (their assignments are
  // independent): tracks far apart cost O(size^3) per cluster, not for all.
  // Only observations within a track's reach along x (sorted, bisected) are
  // gated, so sparse scenes cost O((tracks + observations) log observations).
  // One pass: the unmatched tracks and the observations of that pass.
  void associate(const PositionObservation<T>* z, std::size_t n, std::int64_t* ids, bool second_pass) noexcept {
    std::size_t rows = 0;
    for (std::size_t k = 0; k < slots_in_use_; ++k) {
      if (alive_[k] && !slots_[k].matched) live_[rows++] = k;
    }
    if (rows == 0 || n == 0) return;
    // Gated-out pairs cost more than any allowed assignment (a pair costs at
    // most 2 gate + iou_weight): they are refused afterwards.
    const T forbidden = (T(2) * gate_ + options_.iou_weight) * T(2) * static_cast<T>(rows + n) + T(1);
    for (std::size_t k = 0; k < rows + n; ++k) parent_[k] = k;
    const std::size_t usable_count = sort_usable_by_x(z, n, second_pass);
    const auto x_below = [](const Candidate& c, T x) { return c.x < x; };
    for (std::size_t r = 0; r < rows; ++r) {
      const Slot& s = slots_[live_[r]];
      const T reach = gate_reach(s);
      const Candidate* begin = by_x_.data();
      const Candidate* end = begin + usable_count;
      for (const Candidate* c = std::lower_bound(begin, end, s.x[0] - reach, x_below);
           c != end && c->x <= s.x[0] + reach; ++c) {
        if (!within_gates(s, c->x, c->y, c->xx, c->yy)) continue;  // pair_cost's first test, on the copy
        if (pair_cost(s, z[c->index], forbidden, &gated_nis_[c->index]) < forbidden) unite(r, rows + c->index);
      }
    }
    const std::size_t clusters = group_by_cluster(rows, n);
    for (std::size_t k = 0; k < clusters; ++k) assign_cluster(k, z, forbidden, ids);
  }

  // An observation's index and what the gates read of it, kept contiguous
  // (sorted by x) for the scan of each track's reach.
  struct Candidate {
    T x, y, xx, yy;
    std::size_t index;
  };

  // Copies the pass's usable observations into by_x_, sorted by x, and keeps
  // the largest trace of their covariances; returns how many there are.
  std::size_t sort_usable_by_x(const PositionObservation<T>* z, std::size_t n, bool second_pass) noexcept {
    std::size_t m = 0;
    widest_observation_ = T(0);
    for (std::size_t c = 0; c < n; ++c) {
      if (!usable_[c] || z[c].second_pass != second_pass) continue;
      by_x_[m++] = Candidate{z[c].x, z[c].y, z[c].xx, z[c].yy, c};
      widest_observation_ = std::max(widest_observation_, z[c].xx + z[c].yy);
    }
    std::sort(by_x_.data(), by_x_.data() + m, [](const Candidate& a, const Candidate& b) { return a.x < b.x; });
    return m;
  }

  // A bound on |dx| of any pair track s may form: pair_cost refuses
  // |r|^2 > gate trace(S), and trace(S) <= trace(P_pp) + the widest trace(R).
  T gate_reach(const Slot& s) const noexcept {
    const T by_gate = std::sqrt(gate_ * (s.p[0] + s.p[5] + widest_observation_));
    return by_gate < options_.max_distance ? by_gate : options_.max_distance;
  }

  // Assigns cluster k (its tracks row_order_[row_start_[k]...], observations
  // col_order_[col_start_[k]...]) optimally on its own block of costs, and
  // updates the matched tracks.
  void assign_cluster(std::size_t k, const PositionObservation<T>* z, T forbidden, std::int64_t* ids) noexcept {
    const std::size_t r0 = row_start_[k], c0 = col_start_[k];
    const std::size_t nr = row_start_[k + 1] - r0, nc = col_start_[k + 1] - c0;
    if (nc == 0) return;
    T* block = cost_.data();  // nr x nc, row-major
    if (nr == 1 && nc == 1) {
      block[0] = T(0), col_for_row_[r0] = 0;  // united by their one allowed pair: no cost to compare
    } else {
      for (std::size_t i = 0; i < nr; ++i) {
        const Slot& s = slots_[live_[row_order_[r0 + i]]];
        for (std::size_t j = 0; j < nc; ++j) block[i * nc + j] = pair_cost(s, z[col_order_[c0 + j]], forbidden);
      }
      const detail::AssignmentWorkspace<T> workspace{values_.data(), values_.size(), indices_.data(), indices_.size()};
      if (detail::linear_sum_assignment<T>(block, nr, nc, static_cast<std::ptrdiff_t>(nc), 1, false, workspace,
                                           col_for_row_.data() + r0) != Status::ok) {
        return;
      }
    }
    for (std::size_t i = 0; i < nr; ++i) {
      const std::ptrdiff_t j = col_for_row_[r0 + i];
      if (j < 0 || !(block[i * nc + static_cast<std::size_t>(j)] < forbidden)) continue;
      Slot& s = slots_[live_[row_order_[r0 + i]]];
      const std::size_t c = col_order_[c0 + static_cast<std::size_t>(j)];
      record_innovation(s, z[c], c, nr == 1 && nc == 1 ? gated_nis_[c] : std::numeric_limits<T>::quiet_NaN());
      correct(s, z[c]);
      s.matched = true;
      ids[c] = s.id;
    }
  }

  // The squared Mahalanobis distance d^2 = r^T S^-1 r of the innovation into
  // *d2; false when S is not positive definite.
  static bool nis(const Slot& s, const PositionObservation<T>& z, T* d2) noexcept {
    T res[2], s_inv[3];
    if (!innovation(s.x, s.p, z, res, s_inv)) return false;
    *d2 = res[0] * (s_inv[0] * res[0] + s_inv[1] * res[1]) + res[1] * (s_inv[1] * res[0] + s_inv[2] * res[1]);
    return true;
  }

  // The pair's cost, d^2 and the size and overlap cues', or `forbidden` outside the
  // gates; an allowed pair's d^2 goes to *gated_nis. Most pairs are refused
  // before S is inverted: d^2 >= |r|^2 / lambda_max(S) >= |r|^2 / trace(S).
  T pair_cost(const Slot& s, const PositionObservation<T>& z, T forbidden, T* gated_nis = nullptr) const noexcept {
    if (!within_gates(s, z.x, z.y, z.xx, z.yy)) return forbidden;
    T d2;
    if (!nis(s, z, &d2) || !(d2 <= gate_)) return forbidden;
    if (gated_nis) *gated_nis = d2;
    return d2 + size_cost(s, z) + overlap_cost(s, z);
  }

  // Whether an observation at (x, y) of variances xx, yy is within the
  // Euclidean gate and the bound |r|^2 <= gate trace(S) of the chi-square one.
  bool within_gates(const Slot& s, T x, T y, T xx, T yy) const noexcept {
    const T dx = x - s.x[0], dy = y - s.x[1], e2 = dx * dx + dy * dy;
    const T trace = s.p[0] + s.p[5] + xx + yy;
    return e2 <= options_.max_distance * options_.max_distance && !(e2 > gate_ * trace);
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

  // Corrects the track by the observation: its one model, or each of the
  // IMM's, whose probabilities are weighed by their likelihoods.
  void correct(Slot& s, const PositionObservation<T>& z) const noexcept {
    if (!imm()) {
      Likelihood ignored;
      correct_model(s.x, s.p, z, ignored);
    } else {
      Likelihood l[2];
      const bool ok =
          correct_model(s.model[0].x, s.model[0].p, z, l[0]) && correct_model(s.model[1].x, s.model[1].p, z, l[1]);
      if (ok) weigh_modes(s, l);
      combine_models(s);
    }
    correct_height(s, z);
    correct_box(s, z);
    keep_bias(s, z);
    ++s.hits;
    s.missed = 0;
  }

  // An innovation's N(r; 0, S) = sqrt(det S^-1) exp(-d^2 / 2) / (2 pi).
  struct Likelihood {
    T d2, det_s_inv;
  };

  // mu_j <- mu_j N_j / sum_k mu_k N_k, the exponentials taken relative to the
  // larger likelihood's (no underflow); mu is kept unless the weighed sum is finite and > 0.
  static void weigh_modes(Slot& s, const Likelihood (&l)[2]) noexcept {
    const T least = l[0].d2 < l[1].d2 ? l[0].d2 : l[1].d2;
    T w[2];
    for (int m = 0; m < 2; ++m) {
      const T relative = l[m].d2 == least ? T(1) : std::exp((least - l[m].d2) / T(2));
      w[m] = s.mu[m] * std::sqrt(l[m].det_s_inv) * relative;
    }
    const T total = w[0] + w[1];
    if (!(total > T(0)) || !std::isfinite(total)) return;
    s.mu[0] = w[0] / total, s.mu[1] = w[1] / total;
  }

  // The Kalman update with K = P H^T S^-1 in Joseph form, P <- A P A^T + K R K^T
  // with A = I - K H: A's position block I - P_pp S^-1 is R S^-1, its velocity
  // rows [-K_v, I]. l gets the innovation's likelihood terms; false (and x,
  // P kept) when S is not positive definite.
  static bool correct_model(T* RANGEFUSE_RESTRICT x, T* RANGEFUSE_RESTRICT p, const PositionObservation<T>& z,
                            Likelihood& l) noexcept {
    T res[2], si[3];
    if (!innovation(x, p, z, res, si)) return false;
    l.d2 = res[0] * (si[0] * res[0] + si[1] * res[1]) + res[1] * (si[1] * res[0] + si[2] * res[1]);
    l.det_s_inv = si[0] * si[2] - si[1] * si[1];
    T k[8];  // 4x2
    for (int row = 0; row < 4; ++row) {
      const T ph0 = p[row * 4 + 0], ph1 = p[row * 4 + 1];
      k[row * 2 + 0] = ph0 * si[0] + ph1 * si[1];
      k[row * 2 + 1] = ph0 * si[1] + ph1 * si[2];
    }
    for (int row = 0; row < 4; ++row) x[row] += k[row * 2] * res[0] + k[row * 2 + 1] * res[1];
    // A's first two columns (a[r][0], a[r][1]); its other entries are those of I.
    const T rxx = z.xx, rxy = z.xy, ryy = z.yy;
    const T a[4][2] = {{rxx * si[0] + rxy * si[1], rxx * si[1] + rxy * si[2]},
                       {rxy * si[0] + ryy * si[1], rxy * si[1] + ryy * si[2]},
                       {-k[4], -k[5]},
                       {-k[6], -k[7]}};
    T ap[16];  // A P
    for (int col = 0; col < 4; ++col) {
      const T p0 = p[col], p1 = p[4 + col];
      for (int row = 0; row < 4; ++row) {
        const T sum = a[row][0] * p0 + a[row][1] * p1;
        ap[row * 4 + col] = row < 2 ? sum : sum + p[row * 4 + col];
      }
    }
    for (int row = 0; row < 4; ++row) {  // A P A^T + K R K^T, upper triangle
      const T kr0 = k[row * 2] * rxx + k[row * 2 + 1] * rxy, kr1 = k[row * 2] * rxy + k[row * 2 + 1] * ryy;
      for (int col = row; col < 4; ++col) {
        const T sum = kr0 * k[col * 2] + kr1 * k[col * 2 + 1] + ap[row * 4] * a[col][0] + ap[row * 4 + 1] * a[col][1];
        p[row * 4 + col] = col < 2 ? sum : sum + ap[row * 4 + col];
      }
    }
    for (int row = 0; row < 4; ++row) {
      for (int col = 0; col < row; ++col) p[row * 4 + col] = p[col * 4 + row];
    }
    make_positive_definite(p);
    return true;
  }

  // The least pivot of P's correlation matrix kept: rounding errors in a
  // pivot d grow as eps / sqrt(d) through the factor, so a floor well above
  // eps^(2/3) (3.7e-11 in double, 2.4e-5 in float) is one that rounding
  // cannot lose again: correlations stay below 1 - 5e-10 (double).
  static constexpr T pivot_floor = std::numeric_limits<T>::digits > 30 ? T(1e-9) : T(1e-3);
  // The least ratio of each leading minor of P to the product of its diagonal
  // entries that the fast check accepts (it bounds every pivot of the
  // correlation matrix from below). Its margin over pivot_floor is far above
  // the check's rounding; below it, the correlation matrix is factored.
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

  // Whether the symmetric P passes a sufficient test of having every LDL^T
  // pivot of its correlation matrix above fast_pivot_floor: then it is
  // positive definite and left as it is. With D_k the product of P's first k
  // diagonal entries and M_k its k-th leading minor, M_k >= f D_k for every k
  // gives pivot_k = (M_k / D_k) / (M_{k-1} / D_{k-1}) >= f, since M_{k-1} <=
  // D_{k-1} (Hadamard). With every p_ij^2 <= p_ii p_jj (checked), each minor
  // is a sum of products of at most D_k in magnitude, so its rounding error
  // is about 100 eps D_k, far below f D_k. No division: it runs up to six
  // times per track and update. A matrix it refuses (also one whose D_4
  // overflows or underflows) goes to the factorisation.
  static bool pivots_positive(const T p[16]) noexcept {
    const T a = p[0], b = p[1], c = p[2], d = p[3], e = p[5], f = p[6], g = p[7], h = p[10], i = p[11], j = p[15];
    if (!(a > T(0) && e > T(0) && h > T(0) && j > T(0))) return false;
    const T d2 = a * e, d3 = d2 * h, d4 = d3 * j;
    if (!(d4 >= std::numeric_limits<T>::min() && d4 <= std::numeric_limits<T>::max())) return false;
    // 2x2 minors of rows 0-1 (s) and of rows 2-3 (t), by their two columns.
    const T s01 = a * e - b * b, s02 = a * f - c * b, s03 = a * g - d * b;
    const T s12 = b * f - c * e, s13 = b * g - d * e, s23 = c * g - d * f;
    const T t01 = c * g - f * d, t02 = c * i - h * d, t03 = c * j - i * d;
    const T t12 = f * i - h * g, t13 = f * j - i * g, t23 = h * j - i * i;
    const T m3 = c * s12 - f * s02 + h * s01;
    const T m4 = s01 * t23 - s02 * t13 + s03 * t12 + s12 * t03 - s13 * t02 + s23 * t01;
    const T floor = fast_pivot_floor;  // each test below is evaluated: `&` and no branch
    const bool bounded = (c * c <= a * h) & (d * d <= a * j) & (f * f <= e * h) & (g * g <= e * j) & (t23 >= T(0));
    return bounded & (s01 >= floor * d2) & (m3 >= floor * d3) & (m4 >= floor * d4);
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
    for (std::size_t k = 0; k < Capacity; ++k) {
      if (alive_[k]) continue;
      alive_[k] = true;
      slots_in_use_ = std::max(slots_in_use_, k + 1);
      Slot& s = slots_[k];
      s = Slot{};
      s.matched = true, s.id = next_id_++, s.hits = 1;
      s.x[0] = z.x, s.x[1] = z.y;
      const T v2 = options_.initial_speed_sigma * options_.initial_speed_sigma;
      s.p[0] = z.xx, s.p[1] = s.p[4] = z.xy, s.p[5] = z.yy, s.p[10] = s.p[15] = v2;
      for (Gaussian& m : s.model) copy(s.x, s.p, m.x, m.p);
      if (has_height(z)) s.height = z.height, s.height_var = z.height_var;
      if (has_box(z.box)) s.box = z.box;
      keep_bias(s, z);
      s.state = options_.n_init <= 1 ? TrackState::confirmed : TrackState::tentative;
      return s.id;
    }
    return -1;  // no room: Capacity tracks are live
  }

  void age() noexcept {
    for (std::size_t k = 0; k < slots_in_use_; ++k) {
      if (!alive_[k]) continue;
      Slot& s = slots_[k];
      if (s.matched) {
        if (s.hits >= options_.n_init) s.state = TrackState::confirmed;
        continue;
      }
      ++s.missed;
      if (s.state == TrackState::tentative) {
        alive_[k] = ++s.tentative_missed <= options_.tentative_misses;
        continue;
      }
      if (s.missed > options_.max_missed) {
        alive_[k] = false;
        continue;
      }
      s.state = TrackState::coasting;
    }
    while (slots_in_use_ > 0 && !alive_[slots_in_use_ - 1]) --slots_in_use_;
  }

  TrackerOptions<T> options_{};
  T gate_{0};
  T time_{0};
  bool started_{false};
  std::uint32_t next_id_{0};
  std::array<Slot, Capacity> slots_{};
  std::array<bool, Capacity> alive_{};  // which slots hold a track (apart: scanned every update)
  // Every live track's slot is below it (new tracks take the lowest free
  // slot): the scans of an update read slots_in_use_ slots, not Capacity.
  std::size_t slots_in_use_{0};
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
  std::array<Candidate, MaxObservations> by_x_{};
  T widest_observation_{0};
  // noise adaptation
  std::array<NoiseSource<T>, max_noise_sources> noise_{};
  std::size_t noise_count_{0};
  std::array<PositionObservation<T>, MaxObservations> scaled_{};
  std::array<bool, MaxObservations> usable_{};
  std::array<Axes, MaxObservations> axes_{};
  std::array<std::size_t, MaxObservations> noise_of_{};
  struct PairTerms {
    T q[2], t[2], nis;
    bool kept{false};
  };
  std::array<PairTerms, MaxObservations> pairs_{};
  // Each observation's d^2 to the last track whose gate kept it: in a cluster
  // of one track and one observation, that pair's NIS.
  std::array<T, MaxObservations> gated_nis_{};
};

// Out-of-sequence updates by re-filtering (Bar-Shalom, Chen and Mallick,
// "One-step solution for the multistep out-of-sequence-measurement problem
// in tracking", 2004, discuss the alternatives): the tracker keeps its last
// Frames updates, each with the state before it. An update earlier than the
// last (a LIDAR scan that arrives after the next camera frame) goes back to
// the state before the first kept update later than it, applies itself and
// then the later ones again, in time order: the result is the one the updates
// would have given in order, exactly. An update more than max_delay seconds
// before the last one, or before the state of the oldest kept update, is
// refused (Status::too_late) and counted, never applied out of order.
// Heap-free: Frames states and Frames x MaxObservations observations inside.
template <std::size_t Capacity, std::size_t MaxObservations, std::size_t Frames, class T>
class ReorderingTracker {
  static_assert(Frames >= 1, "keep at least one update to re-filter from");

 public:
  using Tracker = KalmanTracker<Capacity, MaxObservations, T>;

  // Options as KalmanTracker's, and max_delay (s, >= 0; 0 refuses every late update).
  Status reset(const TrackerOptions<T>& o, T max_delay) noexcept {
    if (!(max_delay >= T(0)) || !std::isfinite(max_delay)) return Status::invalid_tracker_options;
    const Status status = tracker_.reset(o);
    if (status != Status::ok) return status;
    max_delay_ = max_delay, first_ = 0, count_ = 0, late_ = 0, refused_ = 0;
    return Status::ok;
  }

  // KalmanTracker::update at time t, in or out of sequence (above). ids get
  // the late update's track ids; the updates applied again keep theirs.
  Status update(const PositionObservation<T>* z, std::size_t n, T t, std::int64_t* ids) noexcept {
    if (n > MaxObservations) return Status::too_many_observations;
    if (!std::isfinite(t)) return Status::invalid_time;
    const TrackerClock<T> clock = tracker_.clock();
    if (!clock.started || t >= clock.time) return append(z, n, t, ids);
    std::size_t later = 0;  // the first kept update later than t (the last one is: t < its time)
    while (later < count_ && at(later).t <= t) ++later;
    const bool kept = later < count_ && (!at(later).before.started || t >= at(later).before.time);
    if (t < clock.time - max_delay_ || !kept) {
      ++refused_;
      return Status::too_late;
    }
    ++late_;
    return insert(later, z, n, t, ids);
  }

  const Tracker& tracker() const noexcept { return tracker_; }
  T max_delay() const noexcept { return max_delay_; }
  std::uint32_t late() const noexcept { return late_; }        // late updates applied
  std::uint32_t refused() const noexcept { return refused_; }  // late updates refused

  // KalmanTracker::restore and restore_noise; the kept updates are dropped
  // (a restored tracker re-filters only from its restored state on, unless
  // the kept updates are replayed, below).
  Status restore(const TrackRecord<T>* records, std::size_t n, const TrackerClock<T>& clock) noexcept {
    count_ = 0;
    return tracker_.restore(records, n, clock);
  }
  Status restore_noise(const NoiseSource<T>* sources, std::size_t n) noexcept {
    count_ = 0;
    return tracker_.restore_noise(sources, n);
  }

  // What a saved tracker needs to keep re-filtering late updates as its
  // original would: the kept updates, oldest first, as f(t, z, n), and the
  // filter's state before the oldest of them (null when none is kept). Restore
  // that state, then replay() each kept update in order: the kept updates are
  // rebuilt and the filter is where the original's is.
  template <class F>
  void for_each_kept(F&& f) const noexcept {
    for (std::size_t k = 0; k < count_; ++k) {
      const Frame& g = frames_[(first_ + k) % Frames];
      f(g.t, g.z.data(), g.n);
    }
  }
  const typename Tracker::State* state_before_kept() const noexcept {
    return count_ ? &frames_[first_].before : nullptr;
  }
  // A kept update, applied in order (never as a late one) and kept again.
  Status replay(const PositionObservation<T>* z, std::size_t n, T t, std::int64_t* ids) noexcept {
    if (n > MaxObservations) return Status::too_many_observations;
    const TrackerClock<T> clock = tracker_.clock();
    if (!std::isfinite(t) || (clock.started && t < clock.time)) return Status::invalid_time;
    return append(z, n, t, ids);
  }

 private:
  struct Frame {
    T t;
    std::size_t n;
    std::array<PositionObservation<T>, MaxObservations> z;
    typename Tracker::State before;
  };

  Frame& at(std::size_t k) noexcept { return frames_[(first_ + k) % Frames]; }

  // Keeps the update (the oldest kept one gives way when Frames are kept) and
  // applies it; with max_delay 0 nothing is kept (no copy of the state).
  Status append(const PositionObservation<T>* z, std::size_t n, T t, std::int64_t* ids) noexcept {
    if (max_delay_ == T(0)) return tracker_.update(z, n, t, ids);
    if (count_ == Frames) first_ = (first_ + 1) % Frames, --count_;
    Frame& f = at(count_);
    tracker_.save(f.before);
    const Status status = tracker_.update(z, n, t, ids);
    if (status != Status::ok) return status;  // not kept: it changed nothing
    f.t = t, f.n = n;
    for (std::size_t i = 0; i < n; ++i) f.z[i] = z[i];
    ++count_;
    return Status::ok;
  }

  // Goes back to the state before kept update `later`, applies the late one
  // there and the kept ones after it again. With Frames kept, the oldest
  // gives way: the late one itself when it is the oldest.
  Status insert(std::size_t later, const PositionObservation<T>* z, std::size_t n, T t, std::int64_t* ids) noexcept {
    tracker_.load(at(later).before);
    if (count_ == Frames && later == 0) {
      const Status status = tracker_.update(z, n, t, ids);
      return status == Status::ok ? refilter(0) : status;
    }
    if (count_ == Frames) first_ = (first_ + 1) % Frames, --count_, --later;
    for (std::size_t k = count_; k > later; --k) move_frame(k - 1, k);
    ++count_;
    Frame& f = at(later);
    f.t = t, f.n = n;
    for (std::size_t i = 0; i < n; ++i) f.z[i] = z[i];
    tracker_.save(f.before);
    const Status status = tracker_.update(z, n, t, ids);
    return status == Status::ok ? refilter(later + 1) : status;
  }

  // Applies the kept updates from `from` on again, each keeping the state before it.
  Status refilter(std::size_t from) noexcept {
    for (std::size_t k = from; k < count_; ++k) {
      Frame& g = at(k);
      tracker_.save(g.before);
      const Status status = tracker_.update(g.z.data(), g.n, g.t, scratch_ids_.data());
      if (status != Status::ok) return status;
    }
    return Status::ok;
  }

  void move_frame(std::size_t from, std::size_t to) noexcept {
    Frame& a = at(from);
    Frame& b = at(to);
    b.t = a.t, b.n = a.n;
    for (std::size_t i = 0; i < a.n; ++i) b.z[i] = a.z[i];  // `before` is saved again by the re-run
  }

  Tracker tracker_;
  std::array<Frame, Frames> frames_{};
  std::array<std::int64_t, MaxObservations> scratch_ids_{};
  std::size_t first_{0}, count_{0};
  T max_delay_{0};
  std::uint32_t late_{0}, refused_{0};
};

}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
