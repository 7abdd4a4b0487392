// The Python types of arguments and results the bindings check and convert
// themselves (an array-like, a camera, a scalar or an array...), named the way
// the stubs should type them. pybind11 writes each one's text into the
// signature line, and `make stubs` (scripts/make_stubs.py) turns the signatures
// into python/rangefuse/_core/*.pyi.
//
// A Typed<Name> is a py::object: its conversion accepts any object, so the
// function's own checks raise the errors (naming the argument and the fix),
// and it passes wherever a py::handle is taken. A Typed<Name, py::list> (or
// py::dict, py::tuple) accepts only its base's instances, as the base does.
#pragma once

#include <pybind11/pybind11.h>

#include <type_traits>
#include <utility>

namespace rangefuse::bindings {

namespace py = pybind11;

template <class Name, class Base = py::object>
struct Typed : Base {
  using Base::Base;
  Typed(Base value) : Base(std::move(value)) {}  // NOLINT(google-explicit-constructor): results
  Typed(py::handle value) : Base(py::reinterpret_borrow<Base>(value)) {}  // NOLINT: helpers' arguments
  static bool check_(py::handle h) {
    if constexpr (std::is_same_v<Base, py::object>) {
      return h.ptr() != nullptr;
    } else {
      return py::isinstance<Base>(h);
    }
  }
};

// Typed names; the text is a Python annotation, classes named by their module
// (rangefuse._core.X), which the stub generator shortens.
#define RANGEFUSE_PY_TYPE_OF(Alias, Base, text)                      \
  struct Alias##Name {                                               \
    static constexpr auto name = pybind11::detail::const_name(text); \
  };                                                                 \
  using Alias = Typed<Alias##Name, Base>
#define RANGEFUSE_PY_TYPE(Alias, text) RANGEFUSE_PY_TYPE_OF(Alias, py::object, text)

#define RANGEFUSE_NDARRAY(dtype) "numpy.typing.NDArray[numpy." dtype "]"

// ---- arguments ----
RANGEFUSE_PY_TYPE(ArrayLike, "numpy.typing.ArrayLike");
RANGEFUSE_PY_TYPE(OptionalArrayLike, "numpy.typing.ArrayLike | None");
RANGEFUSE_PY_TYPE(FloatArg, "float");
RANGEFUSE_PY_TYPE(OptionalFloat, "float | None");
RANGEFUSE_PY_TYPE(IntArg, "int");
RANGEFUSE_PY_TYPE(OptionalInt, "int | None");
RANGEFUSE_PY_TYPE(IntOrStr, "int | str");
RANGEFUSE_PY_TYPE(StrArg, "str");
RANGEFUSE_PY_TYPE(SizeArg, "tuple[float, float]");
RANGEFUSE_PY_TYPE(OptionalSize, "tuple[float, float] | None");
RANGEFUSE_PY_TYPE(OptionalMount, "rangefuse._core.Mount | None");
RANGEFUSE_PY_TYPE(CameraArg, "rangefuse._core.PinholeCamera | rangefuse._core.FovCamera");
RANGEFUSE_PY_TYPE(OptionalCamera, "rangefuse._core.PinholeCamera | rangefuse._core.FovCamera | None");
RANGEFUSE_PY_TYPE(OptionalScan, "rangefuse._core.LaserScan | None");
RANGEFUSE_PY_TYPE(OptionalPose, "rangefuse._core.Pose2D | rangefuse._core.Pose3D | None");
RANGEFUSE_PY_TYPE(DepthImageArg, RANGEFUSE_NDARRAY("uint8") " | " RANGEFUSE_NDARRAY("uint16") " | " RANGEFUSE_NDARRAY(
                                     "float32") " | " RANGEFUSE_NDARRAY("float64"));
RANGEFUSE_PY_TYPE(OptionalDepthImage,
                  RANGEFUSE_NDARRAY("uint8") " | " RANGEFUSE_NDARRAY("uint16") " | " RANGEFUSE_NDARRAY(
                      "float32") " | " RANGEFUSE_NDARRAY("float64") " | None");
// A ROS message or its dict (rosbags, rclpy or a plain mapping).
RANGEFUSE_PY_TYPE(Message, "typing.Any");

// ---- results ----
RANGEFUSE_PY_TYPE(FloatOrArray, "float | " RANGEFUSE_NDARRAY("float64"));
RANGEFUSE_PY_TYPE(IntOrArray, "int | " RANGEFUSE_NDARRAY("int64"));
RANGEFUSE_PY_TYPE(OptionalFloatResult, "float | None");
RANGEFUSE_PY_TYPE(Float64Array, RANGEFUSE_NDARRAY("float64"));
RANGEFUSE_PY_TYPE(PinholeResult, "rangefuse._core.PinholeCamera");
RANGEFUSE_PY_TYPE(Pose2DResult, "rangefuse._core.Pose2D");
RANGEFUSE_PY_TYPE(Pose3DResult, "rangefuse._core.Pose3D");
RANGEFUSE_PY_TYPE(LaserScanResult, "rangefuse._core.LaserScan");
RANGEFUSE_PY_TYPE(ScanPoints, "tuple[" RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY("bool") "]");
RANGEFUSE_PY_TYPE(Arrays2, "tuple[" RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY("float64") "]");
RANGEFUSE_PY_TYPE(FloatsOrArrays2,
                  "tuple[float, float] | tuple[" RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY("float64") "]");
RANGEFUSE_PY_TYPE(WorldPoints, "tuple[" RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY("float64") " | None]");
RANGEFUSE_PY_TYPE(Assignment, "tuple[" RANGEFUSE_NDARRAY("int64") ", " RANGEFUSE_NDARRAY("int64") "]");
RANGEFUSE_PY_TYPE(IntTuple, "tuple[int, ...]");
RANGEFUSE_PY_TYPE(FloatTuple, "tuple[float, ...]");
RANGEFUSE_PY_TYPE(PolynomialTuple, "tuple[rangefuse._core.Polynomial, ...]");
RANGEFUSE_PY_TYPE(Floats2, "tuple[float, float]");
// fit_mount and fit_camera: attributes named in their docstrings.
RANGEFUSE_PY_TYPE(Namespace, "types.SimpleNamespace");
RANGEFUSE_PY_TYPE(OptionalBool, "bool | None");
RANGEFUSE_PY_TYPE(ScoreResult, "float | tuple[float, int]");
RANGEFUSE_PY_TYPE(BoxDepthResult,
                  "float | " RANGEFUSE_NDARRAY("float64") " | tuple[float, int] | tuple[" RANGEFUSE_NDARRAY(
                      "float64") ", " RANGEFUSE_NDARRAY("int64") "]");
RANGEFUSE_PY_TYPE(StatisticTable, "tuple[rangefuse._core.BoxDepthStatistic, ...]");
// The tracker's views (bind_tracker.cpp).
#define RANGEFUSE_HISTORY "tuple[" RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY("float64") "]"
RANGEFUSE_PY_TYPE(TrackArrays, "tuple[" RANGEFUSE_NDARRAY("int64") ", " RANGEFUSE_NDARRAY("uint8") ", " RANGEFUSE_NDARRAY(
                                   "float64") ", " RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY("float64") ", "
                                   RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY(
                                       "float64") "]");
RANGEFUSE_PY_TYPE(HistoryDict, "dict[int, " RANGEFUSE_HISTORY "]");
RANGEFUSE_PY_TYPE(FinishedList,
                  "list[tuple[int, int, " RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY("float64") "]]");
RANGEFUSE_PY_TYPE(ConsistencyList, "list[tuple[int, int, float, tuple[float, float]]]");
// The one-call frame's private arguments (bind_frame.cpp, pipeline.py).
RANGEFUSE_PY_TYPE(OptionalGate, "rangefuse._core._FusionGate | None");
RANGEFUSE_PY_TYPE(OptionalTracker, "rangefuse._core._KalmanTracker | None");
RANGEFUSE_PY_TYPE_OF(PlanList, py::list, "list[rangefuse._core._RangerPlan]");
RANGEFUSE_PY_TYPE_OF(EstimateList, py::list, "list[tuple[typing.Any, ...]]");
RANGEFUSE_PY_TYPE(ObservationColumns,
                  "tuple[" RANGEFUSE_NDARRAY("bool") ", " RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY(
                      "float64") ", " RANGEFUSE_NDARRAY("float64") ", " RANGEFUSE_NDARRAY("float64") " | None]");
RANGEFUSE_PY_TYPE(AnyTuple, "tuple[typing.Any, ...]");
RANGEFUSE_PY_TYPE_OF(AnyDict, py::dict, "dict[str, typing.Any]");

}  // namespace rangefuse::bindings

namespace pybind11::detail {
template <class Name, class Base>
struct handle_type_name<rangefuse::bindings::Typed<Name, Base>> {
  static constexpr auto name = Name::name;
};
}  // namespace pybind11::detail
