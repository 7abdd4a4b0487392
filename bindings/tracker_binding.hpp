// The KalmanTracker (tracker.hpp) as Python holds it: one of a few fixed
// capacities behind one interface, plus each live track's recent observed
// history (at most keep_history points) and the finished tracks not yet handed
// to Python. Every method takes the tracker's mutex, so threads that share a
// tracker are serialised instead of corrupting it; update_rows runs without the
// GIL (the one-call frame path, bind_frame.cpp, calls it with the GIL released)
// and never needs it while holding the mutex.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "common.hpp"
#include "fork_safe_mutex.hpp"
#include "rangefuse/tracker.hpp"

namespace rangefuse::bindings {

// A (n,) boolean array of second-pass rows from Python, or None (data() null).
class SecondPass {
 public:
  SecondPass(py::handle obj, py::ssize_t n);
  const std::uint8_t* data() const { return obj_.is_none() ? nullptr : mask_.data(); }

 private:
  py::handle obj_;
  py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> mask_;
};

// A live track's id and state.
struct LiveTrack {
  std::int64_t id;
  TrackState state;
};

// A filter's saved state: its tracks, clock and noise adaptation.
struct SavedFilter {
  std::vector<TrackRecord<double>> records;
  TrackerClock<double> clock{};
  std::vector<NoiseSource<double>> noise;
};

// An update a ReorderingTracker keeps to re-filter late ones from.
struct KeptUpdate {
  double t;
  std::vector<PositionObservation<double>> z;
};

// The kept updates, oldest first, and the filter's state before the oldest.
struct KeptState {
  SavedFilter base;
  std::vector<KeptUpdate> updates;
};

class AnyTracker {
 public:
  virtual ~AnyTracker() = default;
  virtual Status reset(const TrackerOptions<double>& o, double max_delay) = 0;
  virtual Status update(const PositionObservation<double>* z, std::size_t n, double t, std::int64_t* ids) = 0;
  virtual std::size_t size() const = 0;
  virtual void views(TrackView<double>* out) const = 0;
  virtual std::vector<TrackRecord<double>> records() const = 0;
  virtual Status restore(const std::vector<TrackRecord<double>>& records, const TrackerClock<double>& clock) = 0;
  virtual TrackerClock<double> clock() const = 0;
  virtual std::vector<NoiseSource<double>> noise_sources() const = 0;
  virtual Status restore_noise(const std::vector<NoiseSource<double>>& sources) = 0;
  virtual void live_states(std::vector<LiveTrack>* out) const = 0;  // appends each live track's id and state
  virtual const TrackerOptions<double>& options() const = 0;
  virtual double gate() const = 0;
  virtual std::size_t capacity() const = 0;
  virtual double max_delay() const = 0;
  virtual std::uint32_t late() const = 0;     // late updates re-filtered in
  virtual std::uint32_t refused() const = 0;  // late updates refused (Status::too_late)
  // tracker.hpp, ReorderingTracker::for_each_kept, state_before_kept and replay.
  virtual std::vector<KeptUpdate> kept() const = 0;
  virtual std::optional<SavedFilter> state_before_kept() const = 0;
  virtual Status replay(const PositionObservation<double>* z, std::size_t n, double t) = 0;
};

// Updates a Python tracker keeps to re-filter late ones from (tracker.hpp, ReorderingTracker).
constexpr std::size_t kept_updates = 16;

// One observed point of a track: time (s) and ground position.
struct HistoryPoint {
  double t, x, y;
};

// The latest observed points of one track (oldest first), and its state after the last update.
struct TrackHistory {
  std::deque<HistoryPoint> points;
  TrackState state{TrackState::tentative};
};

// The live tracks' histories, sorted by id (new tracks, of new ids, join at the end).
using Histories = std::vector<std::pair<std::int64_t, TrackHistory>>;

// The history of track id in h, or null.
const TrackHistory* find_history(const Histories& h, std::int64_t id);

struct FinishedHistory {
  std::int64_t id;
  TrackHistory history;
};

// The columns of n observation rows for PyTracker::update_rows; null: not given.
// xy (n, 2) and cov (n, 2, 2) row-major, or cov null; rows whose covariance is
// not symmetric positive definite get the fallback variance * I. NaN rows are
// not tracked. sources (n,) is each row's source mask (its noise adapts per
// mask), or null for one unnamed source. second_pass (n,) marks the rows
// matched only to tracks the others left, never starting one (low-score
// detections). height and height_sigma (n,) are each row's physical height
// and its sigma (m; NaN unknown: the size cue); boxes (n, 4) its detector box
// [x1, y1, x2, y2] (pixels; NaN unknown: the overlap cue).
struct TrackerRows {
  const double* xy;
  const double* cov{nullptr};
  const std::int64_t* sources{nullptr};
  const std::uint8_t* second_pass{nullptr};
  const double* height{nullptr};
  const double* height_sigma{nullptr};
  const double* boxes{nullptr};
  const double* bias{nullptr};  // (n, 2, 2): the part of cov repeated every frame (PositionObservation's bias)
};

class PyTracker {
 public:
  PyTracker(const TrackerOptions<double>& o, py::ssize_t capacity, std::size_t keep_history, double max_delay);

  // Tracks the n rows at time t (TrackerRows); ids (n,) gets each row's track id, or -1.
  Status update_rows(const TrackerRows& rows, std::size_t n, double t, double fallback_variance, std::int64_t* ids);

  std::size_t capacity() const { return core_->capacity(); }
  std::size_t keep_history() const { return keep_history_; }
  double gate() const { return core_->gate(); }
  ForkSafeMutex& mutex() const { return mutex_; }

  // These need the mutex held (mutex()).
  const Histories& histories() const { return histories_; }
  std::vector<FinishedHistory> take_finished() { return std::move(finished_); }
  std::vector<TrackView<double>> views() const;
  const AnyTracker& core() const { return *core_; }
  // Replaces the whole state (as saved by core(), histories() and the pending
  // finished tracks). With the kept updates, the filter goes back to the state
  // before them and replays them, so that a late update is re-filtered as the
  // saved tracker would have; false (and `now` restored without them) when the
  // replay does not end at `now` bit for bit.
  bool restore(const SavedFilter& now, const std::optional<KeptState>& kept, Histories histories,
               std::vector<FinishedHistory> finished);
  const std::vector<FinishedHistory>& pending_finished() const { return finished_; }

 private:
  void retire_deleted();
  bool replay(const KeptState& kept);  // the base restored and the updates applied; false when one fails
  TrackHistory& history_of(std::int64_t id);

  std::unique_ptr<AnyTracker> core_;
  std::size_t keep_history_;
  Histories histories_;          // by id: oldest track first
  std::size_t history_hint_{0};  // where history_of looks first (any value is safe)
  std::vector<FinishedHistory> finished_;
  std::vector<PositionObservation<double>> observations_;
  std::vector<LiveTrack> live_;  // scratch of retire_deleted
  mutable ForkSafeMutex mutex_;  // fork-safe: see fork_safe_mutex.hpp
};

}  // namespace rangefuse::bindings
