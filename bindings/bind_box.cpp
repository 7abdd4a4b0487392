// Box formats and conversions (box.hpp).
#include "common.hpp"

namespace rangefuse::bindings {
namespace {

using BoxD = Box<double>;

std::pair<double, double> as_image_size(py::handle width, py::handle height) {
  const double w = as_real(width, "width"), h = as_real(height, "height");
  raise_if_failed(check_image_size(w, h));
  return {w, h};
}

FloatOrArray iou_matrix(ArrayLike a_obj, ArrayLike b_obj) {
  const Rows a = as_boxes(a_obj, "a");
  const Rows b = as_boxes(b_obj, "b");
  py::array_t<double> out({a.size(), b.size()});
  double* o = out.mutable_data();
  {
    ReleaseGil release;
    for (py::ssize_t i = 0; i < a.size(); ++i) {
      for (py::ssize_t j = 0; j < b.size(); ++j) *o++ = iou(a.box(i), b.box(j));
    }
  }
  if (a.single() && b.single()) return py::float_(out.data()[0]);
  if (a.single()) return out.attr("reshape")(b.size());
  if (b.single()) return out.attr("reshape")(a.size());
  return std::move(out);
}

}  // namespace

void bind_box(py::module_& m) {
  m.def(
      "xywh_to_xyxy",
      [](ArrayLike boxes) {
        return map_boxes_to_boxes(as_boxes(boxes, "boxes"),
                                  [](const BoxD& b) { return xywh_to_xyxy(b.x1, b.y1, b.x2, b.y2); });
      },
      py::arg("boxes"),
      R"doc(Convert [x, y, w, h] boxes (top-left corner and size, px) to [x1, y1, x2, y2].

Parameters
----------
boxes : array_like, shape (N, 4) or (4,)
    Rows [x, y, w, h] in pixels. A negative w or h gives a row of NaN.

Returns
-------
ndarray, float64, same shape as `boxes`
)doc");
  m.def(
      "cxcywh_to_xyxy",
      [](ArrayLike boxes) {
        return map_boxes_to_boxes(as_boxes(boxes, "boxes"),
                                  [](const BoxD& b) { return cxcywh_to_xyxy(b.x1, b.y1, b.x2, b.y2); });
      },
      py::arg("boxes"),
      R"doc(Convert [cx, cy, w, h] boxes (centre and size, the YOLO format) to [x1, y1, x2, y2].

Parameters
----------
boxes : array_like, shape (N, 4) or (4,)
    Rows [cx, cy, w, h], in pixels or normalised units. A negative size gives NaN.

Returns
-------
ndarray, float64, same shape as `boxes`
)doc");
  m.def(
      "normalized_to_pixels",
      [](ArrayLike boxes, FloatArg width, FloatArg height) {
        const auto [w, h] = as_image_size(width, height);
        return map_boxes_to_boxes(as_boxes(boxes, "boxes"),
                                  [w = w, h = h](const BoxD& b) { return normalized_to_pixels(b, w, h); });
      },
      py::arg("boxes"), py::arg("width"), py::arg("height"),
      R"doc(Scale normalised [0, 1] xyxy boxes to pixels of a width x height image.

Parameters
----------
boxes : array_like, shape (N, 4) or (4,)
    Normalised [x1, y1, x2, y2]. For YOLO's normalised cxcywh, apply
    `cxcywh_to_xyxy` first.
width, height : float
    Image size in pixels, > 0.

Returns
-------
ndarray, float64, same shape as `boxes`, in pixels
)doc");
  m.def(
      "scale_boxes",
      [](ArrayLike boxes, SizeArg from_size, SizeArg to_size) {
        const auto [fw, fh] = as_size(from_size, "from_size", Status::invalid_from_size);
        const auto [tw, th] = as_size(to_size, "to_size", Status::invalid_to_size);
        return map_boxes_to_boxes(as_boxes(boxes, "boxes"), [fw = fw, fh = fh, tw = tw, th = th](const BoxD& b) {
          return scale_box(b, fw, fh, tw, th);
        });
      },
      py::arg("boxes"), py::arg("from_size"), py::arg("to_size"),
      R"doc(Rescale boxes from one image size to another (UGV thesis 3.3.4).

Edge coordinates scale exactly: the box [0, 0, W, H] of the first image maps to
[0, 0, W', H'] of the second.

Parameters
----------
boxes : array_like, shape (N, 4) or (4,)
    xyxy boxes in pixels of the `from_size` image.
from_size, to_size : (width, height)
    Image sizes in pixels, > 0; e.g. the detector image and a depth map.

Returns
-------
ndarray, float64, same shape as `boxes`
)doc");
  m.def(
      "clip_boxes",
      [](ArrayLike boxes, FloatArg width, FloatArg height) {
        const auto [w, h] = as_image_size(width, height);
        return map_boxes_to_boxes(as_boxes(boxes, "boxes"),
                                  [w = w, h = h](const BoxD& b) { return clip_box(b, w, h); });
      },
      py::arg("boxes"), py::arg("width"), py::arg("height"),
      R"doc(Clamp xyxy boxes into the image [0, width] x [0, height]; NaN stays NaN.

Parameters
----------
boxes : array_like, shape (N, 4) or (4,)
width, height : float
    Image size in pixels, > 0.

Returns
-------
ndarray, float64, same shape as `boxes`
)doc");
  m.def(
      "shrink_boxes",
      [](ArrayLike boxes, FloatArg factor) {
        const double f = as_real(factor, "factor");
        raise_if_failed(check_shrink_factor(f));
        return map_boxes_to_boxes(as_boxes(boxes, "boxes"), [f](const BoxD& b) { return shrink_box(b, f); });
      },
      py::arg("boxes"), py::arg("factor"),
      R"doc(The centred boxes whose sides are `factor` times the originals (Monodepth thesis, the ShrinkBox).

Parameters
----------
boxes : array_like, shape (N, 4) or (4,)
    xyxy boxes. NaN or inverted boxes give rows of NaN.
factor : float
    Side-length ratio, > 0 (0.5 keeps the central quarter of the area; > 1 grows).

Returns
-------
ndarray, float64, same shape as `boxes`
)doc");
  m.def("iou", &iou_matrix, py::arg("a"), py::arg("b"),
        R"doc(Pairwise intersection over union of two sets of xyxy boxes.

Parameters
----------
a : array_like, shape (N, 4) or (4,)
b : array_like, shape (M, 4) or (4,)

Returns
-------
ndarray, shape (N, M)
    IoU in [0, 1]; NaN where a box is NaN or inverted, or both have zero area.
    A (4,) input drops its axis; two (4,) inputs give a float.
)doc");
}

}  // namespace rangefuse::bindings
