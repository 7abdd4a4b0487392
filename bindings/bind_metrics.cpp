// rf.metrics: scores of estimates against truth (metrics.hpp).
#include <limits>
#include <string>
#include <vector>

#include "common.hpp"
#include "rangefuse/metrics.hpp"

namespace rangefuse::bindings {
namespace {

struct Pair {
  FlatArray truth, estimate;
  std::size_t size() const { return static_cast<std::size_t>(truth.size()); }
};

Pair as_pair(py::handle truth, py::handle estimate) {
  auto [g, e] = as_same_shape(truth, "truth", estimate, "estimate");
  return {std::move(g), std::move(e)};
}

// Runs a metric over the pair with the GIL released.
template <class F>
MetricValue score(const Pair& p, F&& metric) {
  ReleaseGil release;
  return metric(p.truth.data(), p.estimate.data(), p.size());
}

// return_counts is the flag's name (as box_depth's and np.unique's); return_count
// is kept as an alias and wins when given.
bool counts_flag(bool return_counts, py::handle return_count) {
  return return_count.is_none() ? return_counts : py::cast<bool>(return_count);
}

ScoreResult with_count(const MetricValue& m, bool return_counts, py::handle return_count) {
  if (counts_flag(return_counts, return_count)) return py::make_tuple(m.value, m.count);
  return py::float_(m.value);
}

template <MetricValue (*Metric)(const double*, const double*, std::size_t) noexcept>
void def_simple(py::module_& m, const char* name, const char* doc) {
  m.def(
      name,
      [](ArrayLike truth, ArrayLike estimate, bool return_counts, OptionalBool return_count) {
        const Pair p = as_pair(truth, estimate);
        return with_count(score(p, Metric), return_counts, return_count);
      },
      py::arg("truth"), py::arg("estimate"), py::kw_only(), py::arg("return_counts") = false,
      py::arg("return_count") = py::none(), doc);
}

std::vector<double> spearman_buffers(std::size_t n, SpearmanScratch* s, std::vector<std::uint64_t>* keys,
                                     std::vector<std::uint32_t>* order, std::vector<std::uint32_t>* counts) {
  std::vector<double> a(4 * n);
  keys->resize(2 * n), order->resize(2 * n), counts->resize(65536);
  *s = {a.data(), keys->data(), order->data(), counts->data()};
  return a;
}

void def_thresholds(py::module_& m) {
  m.def(
      "delta_abs",
      [](ArrayLike truth, ArrayLike estimate, double threshold, bool return_counts, OptionalBool return_count) {
        if (!(threshold >= 0) || !std::isfinite(threshold)) throw py::value_error("threshold must be finite and >= 0");
        const Pair p = as_pair(truth, estimate);
        const auto metric = [threshold](const double* g, const double* e, std::size_t n) {
          return delta_abs(g, e, n, threshold);
        };
        return with_count(score(p, metric), return_counts, return_count);
      },
      py::arg("truth"), py::arg("estimate"), py::kw_only(), py::arg("threshold"), py::arg("return_counts") = false,
      py::arg("return_count") = py::none(),
      "Share of pairs with |estimate - truth| <= threshold (UGV thesis 4.1, an absolute delta).\n\n"
      "A NaN estimate (a missed detection) is skipped; an infinite one counts as a miss.");
  m.def(
      "delta_ratio",
      [](ArrayLike truth, ArrayLike estimate, double k, bool return_counts, OptionalBool return_count) {
        if (!std::isfinite(k) || !(k > 0)) throw py::value_error("k must be finite and > 0");
        const Pair p = as_pair(truth, estimate);
        const auto metric = [k](const double* g, const double* e, std::size_t n) { return delta_ratio(g, e, n, k); };
        return with_count(score(p, metric), return_counts, return_count);
      },
      py::arg("truth"), py::arg("estimate"), py::kw_only(), py::arg("k") = 1.0, py::arg("return_counts") = false,
      py::arg("return_count") = py::none(),
      "Share of pairs with max(estimate/truth, truth/estimate) < 1.25**k (the depth-benchmark delta).\n\n"
      "A NaN estimate (a missed detection) is skipped; a non-positive or infinite estimate is an impossible\n"
      "depth and counts as a miss, never as an exclusion. Pairs with truth <= 0 are excluded.");
}

void def_covariance(py::module_& m) {
  m.def(
      "covariance",
      [](ArrayLike truth, ArrayLike estimate) {
        const Pair p = as_pair(truth, estimate);
        Covariance c{};
        {
          ReleaseGil release;
          c = covariance(p.truth.data(), p.estimate.data(), p.size());
        }
        py::array_t<double> out({2, 2});
        double* o = out.mutable_data();
        o[0] = c.xx, o[1] = c.xy, o[2] = c.xy, o[3] = c.yy;
        return out;
      },
      py::arg("truth"), py::arg("estimate"),
      "The 2x2 sample covariance (ddof = 1, as np.cov) of truth and estimate; NaN with fewer than 2 pairs.");
  m.def(
      "covariance_ellipse",
      [](ArrayLike x, ArrayLike y, double n_std) {
        if (!(n_std > 0) || !std::isfinite(n_std)) throw py::value_error("n_std must be finite and > 0");
        const Pair p = as_pair(x, y);
        Ellipse e{};
        {
          ReleaseGil release;
          e = covariance_ellipse(p.truth.data(), p.estimate.data(), p.size(), n_std);
        }
        return py::make_tuple(e.cx, e.cy, e.width, e.height, e.angle);
      },
      py::arg("x"), py::arg("y"), py::arg("n_std") = 2.0,
      R"doc(The covariance ellipse of (x, y) (FPV-to-BEV paper, Fig. 9): (cx, cy, width, height, angle).

width and height are the full major and minor axis lengths 2 n_std sqrt(eigenvalue);
angle is the major axis's direction in radians from +x (matplotlib's Ellipse
takes degrees: np.degrees(angle)).
)doc");
  m.def(
      "ellipse_axes",
      [](ArrayLike cov_obj, double n_std) {
        if (!(n_std > 0) || !std::isfinite(n_std)) throw py::value_error("n_std must be finite and > 0");
        using Contiguous = py::array_t<double, py::array::c_style | py::array::forcecast>;
        const Contiguous cov(as_float64_array(cov_obj, "cov"));
        if (cov.ndim() != 3 || cov.shape(1) != 2 || cov.shape(2) != 2) {
          throw py::value_error("cov must have shape (N, 2, 2), got " + shape_text(cov));
        }
        const py::ssize_t n = cov.shape(0);
        py::array_t<double> width(n), height(n), angle(n);
        for (py::ssize_t i = 0; i < n; ++i) {
          const double* c = cov.data() + 4 * i;
          const Ellipse e = ellipse_of(0.0, 0.0, c[0], (c[1] + c[2]) / 2, c[3], n_std, 1);
          width.mutable_data()[i] = e.width, height.mutable_data()[i] = e.height, angle.mutable_data()[i] = e.angle;
        }
        return py::make_tuple(width, height, angle);
      },
      py::arg("cov"), py::arg("n_std") = 2.0,
      R"doc(The n_std ellipses of 2x2 covariances (N, 2, 2): (width, height, angle), each (N,).

width and height are the full major and minor axis lengths 2 n_std sqrt(eigenvalue),
angle the major axis's direction in radians from +x, as covariance_ellipse.
)doc");
}

}  // namespace

void bind_metrics(py::module_& parent) {
  py::module_ m = parent.def_submodule("metrics", "Scores of estimates against truth; NaN pairs are excluded.");
  def_simple<&mae<double>>(m, "mae", "Mean absolute error.");
  def_simple<&rmse<double>>(m, "rmse", "Root mean squared error.");
  def_simple<&mre<double>>(m, "mre", "Mean relative error |e - g| / g in percent (pairs with truth <= 0 excluded).");
  def_simple<&accuracy<double>>(m, "accuracy",
                                "FPV-to-BEV paper: mean of 1 - |e - g| / g in percent (truth <= 0 excluded).");
  def_simple<&r2<double>>(m, "r2", "1 - SS_res / SS_tot of the estimate as a prediction of the truth.");
  def_thresholds(m);
  def_covariance(m);
  m.def(
      "derr",
      [](ArrayLike truth, ArrayLike estimate) -> FloatOrArray {
        return map_values<2>({truth, estimate}, {"truth", "estimate"},
                             [](const std::array<double, 2>& a) { return derr(a[0], a[1]); });
      },
      py::arg("truth"), py::arg("estimate"),
      "Trajectories paper eq. 10: DERR = |Z - Z'| / Z per pair (a fraction; x100 for Table 1's percent).");
  m.def(
      "spearman",
      [](ArrayLike truth, ArrayLike estimate, bool return_counts, OptionalBool return_count) {
        const Pair p = as_pair(truth, estimate);
        if (p.size() >= std::numeric_limits<std::uint32_t>::max()) throw py::value_error("too many pairs for spearman");
        SpearmanScratch s{};
        std::vector<std::uint64_t> keys;
        std::vector<std::uint32_t> order, counts;
        const std::vector<double> buffer = spearman_buffers(p.size(), &s, &keys, &order, &counts);
        MetricValue value{};
        {
          ReleaseGil release;
          value = spearman(p.truth.data(), p.estimate.data(), p.size(), s);
        }
        return with_count(value, return_counts, return_count);
      },
      py::arg("truth"), py::arg("estimate"), py::kw_only(), py::arg("return_counts") = false,
      py::arg("return_count") = py::none(),
      "Spearman rank correlation, ties given their average rank (as scipy.stats.spearmanr).");
  m.def(
      "binned_mae",
      [](ArrayLike truth, ArrayLike estimate, ArrayLike edges_obj) {
        const Pair p = as_pair(truth, estimate);
        const FlatArray edges = as_flat(edges_obj, "edges");
        if (edges.size() < 2) throw py::value_error("edges must hold at least 2 band limits");
        for (py::ssize_t i = 1; i < edges.size(); ++i) {
          if (!(edges.data()[i] > edges.data()[i - 1])) throw py::value_error("edges must be increasing");
        }
        std::vector<MetricValue> bands(static_cast<std::size_t>(edges.size() - 1));
        {
          ReleaseGil release;
          binned_mae(p.truth.data(), p.estimate.data(), p.size(), edges.data(), static_cast<std::size_t>(edges.size()),
                     bands.data());
        }
        py::array_t<double> out(static_cast<py::ssize_t>(bands.size()));
        for (std::size_t b = 0; b < bands.size(); ++b) out.mutable_data()[b] = bands[b].value;
        return out;
      },
      py::arg("truth"), py::arg("estimate"),
      py::arg("edges") = py::make_tuple(0.0, 10.0, 25.0, std::numeric_limits<double>::infinity()),
      "MAE per truth band [edges[i], edges[i+1]) (Monodepth thesis Table 4.1); NaN for an empty band.");
}

}  // namespace rangefuse::bindings
