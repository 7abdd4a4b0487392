// The KalmanTracker (tracker.hpp) as Python holds it: one of a few fixed
// capacities behind one interface, plus each live track's observed history and
// the finished tracks not yet handed to Python. update_rows runs without the
// GIL (the one-call frame path, bind_frame.cpp, calls it with the GIL released).
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "common.hpp"
#include "rangefuse/tracker.hpp"

namespace rangefuse::bindings {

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

// Times and observed positions assigned to one track, and its state after the last update.
struct TrackHistory {
  std::vector<double> t, xy;
  TrackState state{TrackState::tentative};
};

struct FinishedHistory {
  std::int64_t id;
  TrackHistory history;
};

class PyTracker {
 public:
  PyTracker(const TrackerOptions<double>& o, py::ssize_t capacity);

  // xy (n, 2) and cov (n, 2, 2) row-major, or cov null; rows whose covariance is
  // not positive definite get fallback_variance * I. NaN rows are not tracked.
  Status update_rows(const double* xy, const double* cov, std::size_t n, double t, double fallback_variance,
                     std::int64_t* ids);

  std::size_t capacity() const { return core_->capacity(); }
  double gate() const { return core_->gate(); }
  const std::unordered_map<std::int64_t, TrackHistory>& histories() const { return histories_; }
  std::vector<FinishedHistory> take_finished() { return std::move(finished_); }
  std::vector<TrackView<double>> views() const;

 private:
  void retire_deleted();

  std::unique_ptr<AnyTracker> core_;
  std::unordered_map<std::int64_t, TrackHistory> histories_;
  std::vector<FinishedHistory> finished_;
  std::vector<PositionObservation<double>> observations_;
};

}  // namespace rangefuse::bindings
