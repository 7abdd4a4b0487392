// linear_sum_assignment (detail/assignment.hpp), with scipy.optimize's signature and results.
#include <vector>

#include "common.hpp"
#include "rangefuse/detail/assignment.hpp"

namespace rangefuse::bindings {
namespace {

Assignment linear_sum_assignment_py(ArrayLike cost_obj, bool maximize) {
  const py::array cost = as_float64_array(cost_obj, "cost_matrix");
  if (cost.ndim() != 2) {
    throw py::value_error("cost_matrix must be 2-D, got shape " + shape_text(cost));
  }
  const auto nr = static_cast<std::size_t>(cost.shape(0)), nc = static_cast<std::size_t>(cost.shape(1));
  const auto item = static_cast<py::ssize_t>(sizeof(double));
  const detail::AssignmentWorkspaceSize need = detail::assignment_workspace_size(nr, nc);
  std::vector<double> values(need.values);
  std::vector<std::ptrdiff_t> indices(need.indices), col_for_row(nr);
  Status status;
  {
    ReleaseGil release;
    status = detail::linear_sum_assignment(
        static_cast<const double*>(cost.data()), nr, nc, cost.strides(0) / item, cost.strides(1) / item, maximize,
        {values.data(), values.size(), indices.data(), indices.size()}, col_for_row.data());
  }
  raise_if_failed(status);
  std::vector<std::int64_t> rows, cols;
  for (std::size_t r = 0; r < nr; ++r) {
    if (col_for_row[r] >= 0) rows.push_back(static_cast<std::int64_t>(r)), cols.push_back(col_for_row[r]);
  }
  py::array_t<std::int64_t> row_ind(static_cast<py::ssize_t>(rows.size())), col_ind(row_ind.size());
  std::copy(rows.begin(), rows.end(), row_ind.mutable_data());
  std::copy(cols.begin(), cols.end(), col_ind.mutable_data());
  return py::make_tuple(row_ind, col_ind);
}

}  // namespace

void bind_assignment(py::module_& m) {
  m.def("linear_sum_assignment", &linear_sum_assignment_py, py::arg("cost_matrix"), py::arg("maximize") = false,
        R"doc(The optimal assignment of rows to columns, as scipy.optimize.linear_sum_assignment.

Each row takes a distinct column, min(N, M) pairs in all, at the least total
cost (the largest with maximize=True). Shortest augmenting paths with dual
potentials (Jonker-Volgenant, in Crouse's rectangular form), heap-free in the
C++ core (rangefuse/detail/assignment.hpp) for trackers on firmware.

Parameters
----------
cost_matrix : array_like, shape (N, M)
    Real costs; +inf forbids a pair (-inf when maximising). NaN is an error.
maximize : bool

Returns
-------
row_ind, col_ind : ndarray of int64
    The pairs, rows in increasing order: cost_matrix[row_ind, col_ind].sum() is optimal.

Raises
------
ValueError
    For NaN entries, or when the allowed pairs cannot pair every row of the
    shorter side ("cost is infeasible").
)doc");
}

}  // namespace rangefuse::bindings
