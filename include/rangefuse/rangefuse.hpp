// rangefuse: boxes, depth and scans in; range, bearing and ground positions out.
//
// Configuration macros (define before including any rangefuse header):
//   RANGEFUSE_NO_DEBUG        compile out RANGEFUSE_ASSERT precondition checks
//                             (NDEBUG does the same).
//   RANGEFUSE_ASSERT(cond)    replace the precondition check (default: assert).
//   RANGEFUSE_ISA_NAMESPACE   the inline namespace inside rangefuse that holds
//                             every declaration (default isa_default; see
//                             config.hpp): one per instruction-set build.
//
// Every header included here is header-only C++17 in namespace rangefuse,
// templated on the scalar type, and free of exceptions, RTTI, heap use and
// iostream, so it builds for microcontrollers with -fno-exceptions -fno-rtti.
// The Eigen layer (fit.hpp, trajectory.hpp) and the OpenCV adapter
// (opencv.hpp) are included separately.
#pragma once

#include "rangefuse/box.hpp"
#include "rangefuse/box_depth.hpp"
#include "rangefuse/camera.hpp"
#include "rangefuse/config.hpp"
#include "rangefuse/distortion.hpp"
#include "rangefuse/frame.hpp"
#include "rangefuse/frames.hpp"
#include "rangefuse/fusion.hpp"
#include "rangefuse/image_view.hpp"
#include "rangefuse/metrics.hpp"
#include "rangefuse/point.hpp"
#include "rangefuse/polar.hpp"
#include "rangefuse/poly_accumulator.hpp"
#include "rangefuse/rangers.hpp"
#include "rangefuse/ranging.hpp"
#include "rangefuse/scan.hpp"
#include "rangefuse/status.hpp"
#include "rangefuse/tracker.hpp"
#include "rangefuse/uncertainty.hpp"
#include "rangefuse/version.hpp"
