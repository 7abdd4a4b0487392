// 2D LIDAR scans (scan.hpp).
#include <memory>
#include <mutex>
#include <vector>

#include "common.hpp"
#include "fork_safe_mutex.hpp"
#include "rangefuse/scan.hpp"

namespace rangefuse::bindings {
namespace {

using Scan = LaserScan<double>;

// Owns a private float64 copy of the ranges; `view` points into it.
struct PyLaserScan {
  py::array_t<double> ranges;
  Scan view;
};

py::array_t<double> copy_ranges(py::handle obj) {
  const py::array array = as_float64_array(obj, "ranges");
  if (array.ndim() != 1) throw py::value_error("ranges must be one-dimensional, got shape " + shape_text(array));
  const py::ssize_t n = array.shape(0), stride = array.strides(0);
  py::array_t<double> owned(n);
  const char* from = static_cast<const char*>(array.data());
  double* to = owned.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) to[i] = *reinterpret_cast<const double*>(from + i * stride);
  py::detail::array_proxy(owned.ptr())->flags &=
      ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;  // read-only, as documented
  return owned;
}

PyLaserScan make_scan(ArrayLike ranges, FloatArg angle_min, FloatArg angle_increment, FloatArg range_min,
                      FloatArg range_max) {
  PyLaserScan scan{copy_ranges(ranges), {}};
  scan.view = unwrap(Scan::create(scan.ranges.data(), static_cast<std::size_t>(scan.ranges.size()),
                                  as_real(angle_min, "angle_min"), as_real(angle_increment, "angle_increment"),
                                  as_real(range_min, "range_min"), as_real(range_max, "range_max")));
  return scan;
}

PyLaserScan make_hokuyo(ArrayLike ranges, FloatArg range_min, FloatArg range_max) {
  PyLaserScan scan{copy_ranges(ranges), {}};
  const auto result = Scan::hokuyo_utm30lx(scan.ranges.data(), static_cast<std::size_t>(scan.ranges.size()),
                                           as_real(range_min, "range_min"), as_real(range_max, "range_max"));
  if (result.status == Status::invalid_beam_count) {
    throw py::value_error("ranges must hold 1080 beams for the Hokuyo UTM-30LX layout, got " +
                          std::to_string(scan.ranges.size()));
  }
  scan.view = unwrap(result);
  return scan;
}

py::array_t<double> angles(const PyLaserScan& s) {
  py::array_t<double> out(static_cast<py::ssize_t>(s.view.count));
  double* o = out.mutable_data();
  for (std::size_t i = 0; i < s.view.count; ++i) o[i] = s.view.angle(i);
  return out;
}

// cos and sin of every beam angle(i), computed once per scan layout (angle_min,
// angle_increment, beam count) and shared by every scan of that layout, as a
// driver publishes them: the same numbers polar_to_cartesian would compute.
struct AngleTable {
  std::vector<double> cos, sin;
};

std::shared_ptr<const AngleTable> angle_table(const Scan& view) {
  struct Entry {
    double angle_min, increment;
    std::size_t count;
    std::shared_ptr<const AngleTable> table;
  };
  constexpr std::size_t layouts_kept = 8;
  static ForkSafeMutex mutex;
  static std::vector<Entry> recent;
  const std::lock_guard<ForkSafeMutex> lock(mutex);
  for (const Entry& e : recent) {
    if (e.angle_min == view.angle_min && e.increment == view.angle_increment && e.count == view.count) return e.table;
  }
  auto table = std::make_shared<AngleTable>();
  table->cos.resize(view.count), table->sin.resize(view.count);
  for (std::size_t i = 0; i < view.count; ++i)
    table->cos[i] = std::cos(view.angle(i)), table->sin[i] = std::sin(view.angle(i));
  if (recent.size() == layouts_kept) recent.erase(recent.begin());
  recent.push_back({view.angle_min, view.angle_increment, view.count, table});
  return table;
}

ScanPoints to_cartesian(const PyLaserScan& s) {
  const auto n = static_cast<py::ssize_t>(s.view.count);
  py::array_t<double> points({n, py::ssize_t{2}});
  py::array_t<bool> valid(n);
  double* p = points.mutable_data();
  bool* v = valid.mutable_data();
  {
    ReleaseGil release;
    const std::shared_ptr<const AngleTable> table = angle_table(s.view);
    const double* c = table->cos.data();
    const double* sn = table->sin.data();
    for (std::size_t i = 0; i < s.view.count; ++i) {
      const bool ok = s.view.is_valid(i);
      const double r = s.view.ranges[i];
      p[2 * i] = ok ? r * c[i] : nan_v<double>, p[2 * i + 1] = ok ? r * sn[i] : nan_v<double>;
      v[i] = ok;
    }
  }
  return py::make_tuple(points, valid);
}

IntOrArray beam_indices(const PyLaserScan& s, ArrayLike angle) {
  return map_elementwise<std::int64_t, 1, 1, false>({angle}, {"angle"}, [&s](const std::array<double, 1>& a) {
    return std::array<std::int64_t, 1>{static_cast<std::int64_t>(s.view.beam_index(a[0]))};
  });
}

FloatsOrArrays2 nearest(const PyLaserScan& s, ArrayLike lo, ArrayLike hi) {
  return map_elementwise<double, 2, 2, false>({lo, hi}, {"angle_lo", "angle_hi"}, [&s](const std::array<double, 2>& a) {
    const SectorHit<double> hit = s.view.nearest_in_sector(a[0], a[1]);
    return std::array<double, 2>{hit.range, hit.angle};
  });
}

}  // namespace

const LaserScan<double>* scan_view(py::handle scan) {
  if (!py::isinstance<PyLaserScan>(scan)) throw py::type_error("scan must be an rf.LaserScan, got " + describe(scan));
  return &py::cast<const PyLaserScan&>(scan).view;
}

void bind_scan(py::module_& m) {
  py::class_<PyLaserScan>(m, "LaserScan", R"doc(A 2D LIDAR scan with the meaning of ROS sensor_msgs/LaserScan.

Beam i points at angle_min + i * angle_increment (radians, counter-clockwise,
0 = forward; a negative increment is a clockwise scan). A beam is valid when
its range is finite and range_min <= r < range_max, as ROS laser_geometry's
projectLaser keeps it (REP-117: r = range_max means "no return"); NaN, inf,
negative and out-of-limit ranges are invalid beams, not errors. The ranges
are copied.

Parameters
----------
ranges : array_like, shape (N,)
    Ranges (any unit).
angle_min : float
    Angle of beam 0 in radians.
angle_increment : float
    Angle between beams in radians, non-zero (< 0 for a clockwise scan).
range_min, range_max : float
    Valid range limits, 0 <= range_min < range_max (range_max may be inf).
)doc")
      .def(py::init(&make_scan), py::arg("ranges"), py::arg("angle_min"), py::arg("angle_increment"),
           py::arg("range_min") = 0.0, py::arg("range_max") = std::numeric_limits<double>::infinity())
      .def_static("from_ros", ros_reader<LaserScanResult>("scan_from_ros"), py::arg("msg"),
                  "From sensor_msgs/LaserScan (ROS 1 or 2; a message or a dict): ranges, angle_min, angle_increment, "
                  "range_min and range_max, as rangefuse.ros.scan_from_ros reads them.")
      .def_static("hokuyo_utm30lx", &make_hokuyo, py::arg("ranges"), py::arg("range_min") = 0.0,
                  py::arg("range_max") = std::numeric_limits<double>::infinity(),
                  R"doc(The Hokuyo UTM-30LX layout of the Trajectories paper (eq. 9).

1080 beams of 0.25 deg over 270 deg: alpha(value) = (-135 + value/1080 * 270) deg
for value = 1..1080, so beam i sits at -134.75 + 0.25 i degrees and beam 539
(value 540) points forward. The datasheet range is 0.1-30 m; pass range_min and
range_max in the ranges' unit to apply it.

Parameters
----------
ranges : array_like, shape (1080,)
range_min, range_max : float
)doc")
      .def_property_readonly(
          "ranges", [](const PyLaserScan& s) { return s.ranges; }, "The ranges (read-only copy).")
      .def_property_readonly(
          "angle_min", [](const PyLaserScan& s) { return s.view.angle_min; }, "Radians.")
      .def_property_readonly(
          "angle_max", [](const PyLaserScan& s) { return s.view.angle_max(); }, "Angle of the last beam in radians.")
      .def_property_readonly(
          "angle_increment", [](const PyLaserScan& s) { return s.view.angle_increment; }, "Radians.")
      .def_property_readonly("range_min", [](const PyLaserScan& s) { return s.view.range_min; })
      .def_property_readonly("range_max", [](const PyLaserScan& s) { return s.view.range_max; })
      .def("__len__", [](const PyLaserScan& s) { return s.view.count; })
      .def("angles", &angles, "Beam angles in radians, shape (N,).")
      .def("to_cartesian", &to_cartesian,
           R"doc(Beam end points in the scan frame and the validity mask.

Returns
-------
points : ndarray, shape (N, 2)
    x = r cos(angle), y = r sin(angle); NaN rows for invalid beams.
valid : ndarray of bool, shape (N,)
)doc")
      .def("beam_index", &beam_indices, py::arg("angle"),
           "Index of the beam nearest to `angle` (radians, modulo 2 pi); -1 outside the scan or for NaN.")
      .def("nearest_in_sector", &nearest, py::arg("angle_lo"), py::arg("angle_hi"),
           R"doc(Minimum valid range over the sector swept counter-clockwise from angle_lo to angle_hi.

Angles are taken modulo 2 pi, so a sector may cross the +-pi seam:
(3.0, -3.0) is the 0.28 rad sector through pi (angle_lo > angle_hi always
means such a wrap). Broadcasts over arrays of sectors; NaN bounds give NaN.
Ties keep the beam nearest to angle_lo.

Returns
-------
(range, angle) : NaN for both where the sector holds no valid beam; the angle
    is the beam's own angle.
)doc")
      .def("__repr__",
           [](const PyLaserScan& s) {
             return std::string(py::str("LaserScan(<{} beams>, angle_min={!r}, angle_increment={!r}, range_min={!r}, "
                                        "range_max={!r})")
                                    .format(s.view.count, s.view.angle_min, s.view.angle_increment, s.view.range_min,
                                            s.view.range_max));
           })
      .def(py::pickle(
          [](const PyLaserScan& s) {
            return py::make_tuple(s.ranges, s.view.angle_min, s.view.angle_increment, s.view.range_min,
                                  s.view.range_max);
          },
          [](const py::tuple& t) {
            return make_scan(py::object(t[0]), py::object(t[1]), py::object(t[2]), py::object(t[3]), py::object(t[4]));
          }));
}

}  // namespace rangefuse::bindings
