// box_depth: one statistic of the valid depth inside each box (box_depth.hpp).
#include <algorithm>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include <pybind11/stl.h>

#include "box_depth_args.hpp"
#include "box_depth_kernels.hpp"
#include "common.hpp"
#include "rangefuse/box_depth.hpp"

namespace rangefuse::bindings {
namespace {

// A RuntimeWarning when boxes lie wholly outside their image (the map, or an
// image of boxes_size): their depth is NaN, and usually the boxes belong to an
// image of another size, which a silent NaN would hide.
void warn_outside(const std::vector<Box<double>>& boxes, const DepthImage& image, const BoxDepthOptions& o) {
  const bool sized = !std::isnan(o.boxes_width);
  const double w = sized ? o.boxes_width : static_cast<double>(image.cols);
  const double h = sized ? o.boxes_height : static_cast<double>(image.rows);
  std::size_t outside = 0;
  for (const Box<double>& b : boxes) outside += b.x2 <= 0 || b.x1 >= w || b.y2 <= 0 || b.y1 >= h;
  if (outside == 0) return;
  const std::string message = std::to_string(outside) + " of " + std::to_string(boxes.size()) +
                              " boxes lie wholly outside the " + std::to_string(static_cast<long long>(w)) + "x" +
                              std::to_string(static_cast<long long>(h)) +
                              (sized ? " image (boxes_size)" : " depth map") +
                              ": their depth is NaN. Boxes from an image of another size need boxes_size=(w, h)";
  if (PyErr_WarnEx(PyExc_RuntimeWarning, message.c_str(), 1) != 0) throw py::error_already_set();
}

// "'mean', 'median', ..." from statistic_rows: the one list of statistics.
std::string statistic_list() {
  std::string text;
  for (const StatisticInfo& row : statistic_info) text += std::string(text.empty() ? "'" : ", '") + row.name + "'";
  return text;
}

// Options that mean nothing for the chosen statistic are refused, not ignored;
// which statistics read an option comes from statistic_rows.
void refuse(py::handle value, const StatisticOptionName& option, Statistic stat) {
  if (value.is_none() || (statistic_info[static_cast<std::size_t>(stat)].options & option.option)) return;
  std::string where;
  for (const StatisticInfo& row : statistic_info) {
    if (row.options & option.option) where += std::string(where.empty() ? "" : " and ") + "stat='" + row.name + "'";
  }
  throw py::value_error(std::string(option.name) + " applies only to " + where + "; remove it or change stat");
}

template <class T>
bool view_if(const py::array& depth, DepthImage* out) {
  if (!py::isinstance<py::array_t<T>>(depth)) return false;
  const auto item = static_cast<py::ssize_t>(sizeof(T));
  if (depth.strides(0) % item != 0 || depth.strides(1) % item != 0) {
    throw py::value_error("depth has strides that are not whole elements; pass np.ascontiguousarray(depth)");
  }
  const ImageView<T> view =
      unwrap(ImageView<T>::create(static_cast<const T*>(depth.data()), depth.shape(0), depth.shape(1),
                                  depth.strides(0) / item, depth.strides(1) / item));
  *out = {engine::pixel_of<T>(), view.data, view.rows, view.cols, view.row_stride, view.col_stride};
  return true;
}

py::array as_depth_map(py::handle obj) {
  if (!py::isinstance<py::array>(obj)) {
    throw py::type_error("depth must be a numpy array (uint8, uint16, float32 or float64), got " + describe(obj));
  }
  // Masked pixels are "no data", as zeros are.
  py::array depth =
      is_masked_array(obj) ? py::cast<py::array>(unmask(obj, 0.0)) : py::reinterpret_borrow<py::array>(obj);
  if (depth.ndim() != 2) {
    throw py::value_error("depth must be a 2D map of shape (rows, cols), got shape " + shape_text(depth) +
                          (depth.ndim() == 3 ? "; take one channel, e.g. depth[..., 0]" : ""));
  }
  return depth;
}

}  // namespace

Statistic parse_stat(py::handle stat) {
  if (!py::isinstance<py::str>(stat)) throw py::type_error("stat must be a str, got " + describe(stat));
  const std::string name = py::cast<std::string>(stat);
  for (const StatisticInfo& row : statistic_info) {
    if (name == row.name) return row.stat;
  }
  throw py::value_error("stat must be one of " + statistic_list() + "; got '" + name + "'");
}

BoxDepthOptions parse_box_depth_options(Statistic stat, const py::dict& kw) {
  const auto get = [&kw](const char* key) { return kw.contains(key) ? kw[key] : py::object(py::none()); };
  for (const StatisticOptionName& option : statistic_option_names) refuse(get(option.name), option, stat);
  BoxDepthOptions o;
  o.stat = stat;
  o.q = as_optional_real(get("q"), "q");
  o.bin_width = as_optional_real(get("bin_width"), "bin_width");
  o.shrink = as_optional_real(get("shrink"), "shrink");
  if (!get("inner_weight").is_none()) o.inner_weight = as_real(get("inner_weight"), "inner_weight");
  if (!get("outer_weight").is_none()) o.outer_weight = as_real(get("outer_weight"), "outer_weight");
  if (!get("valid_min").is_none()) o.valid_min = as_real(get("valid_min"), "valid_min");
  if (!get("valid_max").is_none()) o.valid_max = as_real(get("valid_max"), "valid_max");
  if (!get("scale").is_none()) o.scale = as_real(get("scale"), "scale");
  if (!get("boxes_size").is_none()) {
    std::tie(o.boxes_width, o.boxes_height) = as_size(get("boxes_size"), "boxes_size", Status::invalid_boxes_size);
  }
  if (!get("roi").is_none()) o.roi = as_real(get("roi"), "roi");
  return o;
}

DepthImage as_depth_image(py::handle obj, py::object* owner) {
  const py::array depth = as_depth_map(obj);
  *owner = depth;
  DepthImage image{};
  const bool known = view_if<std::uint8_t>(depth, &image) || view_if<std::uint16_t>(depth, &image) ||
                     view_if<float>(depth, &image) || view_if<double>(depth, &image);
  if (!known) {
    throw py::type_error("depth must have dtype uint8, uint16, float32 or float64 in native byte order, got " +
                         std::string(py::str(depth.dtype())) + "; convert with depth.astype(np.float32)");
  }
  return image;
}

namespace {

struct Keywords {
  py::handle q, shrink, inner_weight, outer_weight, bin_width, valid_min, valid_max, scale, boxes_size, roi;
};

py::object box_depth_py(py::handle depth_obj, py::handle boxes_obj, py::handle stat, const Keywords& kw,
                        bool return_counts, py::handle threads) {
  py::object owner;
  const DepthImage image = as_depth_image(depth_obj, &owner);
  const Rows rows = as_boxes(boxes_obj, "boxes");
  py::dict options;
  options["q"] = kw.q, options["shrink"] = kw.shrink, options["inner_weight"] = kw.inner_weight;
  options["outer_weight"] = kw.outer_weight, options["bin_width"] = kw.bin_width;
  options["valid_min"] = kw.valid_min, options["valid_max"] = kw.valid_max, options["scale"] = kw.scale;
  options["boxes_size"] = kw.boxes_size, options["roi"] = kw.roi;
  const BoxDepthOptions o = parse_box_depth_options(parse_stat(stat), options);
  const std::vector<Box<double>> boxes = rows.boxes();
  py::array_t<double> values(rows.size());
  py::array_t<std::int64_t> counts(rows.size());
  double* v = values.mutable_data();
  std::int64_t* c = counts.mutable_data();
  const std::size_t n_threads = as_threads(threads);
  raise_if_failed(check_options(image, o));
  Status status;
  {
    ReleaseGil release;
    status = box_depth_batch(image, boxes.data(), boxes.size(), o, n_threads, v, c);
  }
  raise_if_failed(status);
  warn_outside(boxes, image, o);
  if (rows.single()) {
    py::object value = py::float_(v[0]);
    return return_counts ? py::object(py::make_tuple(value, py::int_(c[0]))) : value;
  }
  return return_counts ? py::object(py::make_tuple(values, counts)) : py::object(values);
}

const char* const box_depth_doc_template =
    R"doc(The depth of the object inside each box: one statistic of its valid pixels.

A box [x1, y1, x2, y2] holds the pixels whose centres lie in [x1, x2) x [y1, y2),
clipped to the map, so the integer box [10, 20, 30, 40] is depth[20:40, 10:30].
A pixel is valid when it is finite, > 0 and inside [valid_min, valid_max]; zero
means "no data". The map is read in place, whatever its strides.

Parameters
----------
depth : ndarray, shape (rows, cols), dtype uint8, uint16, float32 or float64
    Depth (or disparity, or grayscale) map, any strides.
boxes : array_like, shape (N, 4) or (4,)
    xyxy boxes in pixels of the map, or of an image of `boxes_size`.
@STATISTICS@q : float, optional
    Percentile in [0, 100] for 'percentile'; percent cut from each end, in
    [0, 50], for 'trimmed_mean'.
shrink : float, optional
    'weighted': side ratio in (0, 1] of the inner box (`shrink_boxes`).
inner_weight, outer_weight : float, optional
    'weighted': weights of inner-box and outer-ring pixels (defaults 1 and 0).
bin_width : float, optional
    'mode': bin width in map units; required for float maps, optional for
    integer maps (which then bin too).
valid_min, valid_max : float, optional
    Inclusive validity limits in map units (before `scale`).
scale : float
    Multiplies every result, e.g. 0.001 for a map in millimetres. > 0.
boxes_size : (width, height), optional
    Size of the image the boxes refer to; they are rescaled onto the map
    (UGV thesis 3.3.4: boxes from the camera image on a 1/4-resolution map).
roi : float, optional
    Side ratio in (0, 1] of the centred part of each box that is read
    (`shrink_boxes(boxes, roi)`, before any `boxes_size` rescale). Default 1:
    the whole box.
return_counts : bool
    Also return the number of valid pixels per box (``return_count``, the
    metrics' old spelling, is an alias).
threads : int, optional
    Worker threads for the batch (the calling thread included), from one
    persistent pool. Default: the RANGEFUSE_NUM_THREADS environment variable,
    else every core. Small batches (under a quarter megapixel of boxes per
    worker) run on fewer threads.

Returns
-------
values : ndarray of float64, shape (N,)
    NaN where a box has no valid pixel (NaN, inverted, empty or off-map boxes).
counts : ndarray of int64, shape (N,)
    Only with return_counts.
)doc";

// One numpydoc line per row of statistic_rows.
std::string statistics_doc() {
  std::string text = "stat : str\n";
  for (const StatisticInfo& row : statistic_info) text += std::string("    '") + row.name + "': " + row.summary + ".\n";
  return text;
}

std::string box_depth_doc() {
  std::string doc = box_depth_doc_template;
  const std::string mark = "@STATISTICS@";
  return doc.replace(doc.find(mark), mark.size(), statistics_doc());
}

py::tuple option_names(std::uint8_t options) {
  py::list names;
  for (const StatisticOptionName& option : statistic_option_names) {
    if (options & option.option) names.append(option.name);
  }
  return py::tuple(names);
}

const char* const box_depth_statistics_doc =
    R"doc(The statistics of box_depth, one row each, from the C++ table statistic_rows.

Returns
-------
tuple of BoxDepthStatistic
    Named tuples (name, options, robust, efficiency, summary): the stat= name;
    the keyword options it reads (any other is refused); whether a few wrong
    pixels move it only a bounded amount; how DepthMap's sigma scales with the
    n valid pixels ('as_mean': sigma/sqrt(n), 'as_median': sqrt(pi/2)
    sigma/sqrt(n), 'one_pixel': n = 1); and its definition and source.
)doc";

}  // namespace

void bind_box_depth(py::module_& m) {
  const py::object row_type =
      py::module_::import("collections")
          .attr("namedtuple")("BoxDepthStatistic", py::make_tuple("name", "options", "robust", "efficiency", "summary"),
                              py::arg("module") = m.attr("__name__"));
  m.attr("BoxDepthStatistic") = row_type;
  py::list rows;
  for (const StatisticInfo& row : statistic_info) {
    rows.append(row_type(row.name, option_names(row.options), row.robust,
                         efficiency_names[static_cast<std::size_t>(row.efficiency)], row.summary));
  }
  const py::tuple table(rows);
  m.def("box_depth_statistics", [table]() -> StatisticTable { return table; }, box_depth_statistics_doc);
  static const std::string doc = box_depth_doc();
  m.def(
      "box_depth",
      [](DepthImageArg depth, ArrayLike boxes, StrArg stat, OptionalFloat q, OptionalFloat shrink,
         OptionalFloat inner_weight, OptionalFloat outer_weight, OptionalFloat bin_width, OptionalFloat valid_min,
         OptionalFloat valid_max, FloatArg scale, OptionalSize boxes_size, OptionalFloat roi, bool return_counts,
         OptionalInt threads, OptionalBool return_count) -> BoxDepthResult {
        const bool counts = return_count.is_none() ? return_counts : py::cast<bool>(return_count);
        return box_depth_py(
            depth, boxes, stat,
            {q, shrink, inner_weight, outer_weight, bin_width, valid_min, valid_max, scale, boxes_size, roi}, counts,
            threads);
      },
      py::arg("depth"), py::arg("boxes"), py::arg("stat") = "median", py::kw_only(), py::arg("q") = py::none(),
      py::arg("shrink") = py::none(), py::arg("inner_weight") = py::none(), py::arg("outer_weight") = py::none(),
      py::arg("bin_width") = py::none(), py::arg("valid_min") = py::none(), py::arg("valid_max") = py::none(),
      py::arg("scale") = 1.0, py::arg("boxes_size") = py::none(), py::arg("roi") = py::none(),
      py::arg("return_counts") = false, py::arg("threads") = py::none(), py::arg("return_count") = py::none(),
      doc.c_str());
  m.def("isa", &engine::current_isa,
        "The instruction set of box_depth's pixel kernels in use: 'baseline' (portable), 'avx2' or 'avx512'. "
        "At import it is the widest this CPU runs; RANGEFUSE_ISA or set_isa() chooses another.");
  m.def("available_isas", &engine::available_isas,
        "The instruction sets of box_depth's kernels built into this module that this CPU runs, narrowest first.");
  m.def("set_isa", &engine::set_isa, py::arg("name"),
        "Selects box_depth's kernels by instruction set (one of available_isas()). Results are the same for "
        "every set; only the speed differs. ValueError when the name is unknown or this CPU lacks it.");
}

}  // namespace rangefuse::bindings
