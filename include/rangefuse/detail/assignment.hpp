// Optimal rectangular assignment (the linear sum assignment problem): each row
// of an nr x nc cost matrix takes a distinct column, min(nr, nc) pairs in all,
// at the least total cost. Shortest augmenting paths with dual potentials (the
// Jonker-Volgenant family, in the rectangular form of Crouse, "On implementing
// 2D rectangular assignment algorithms", IEEE TAES 2016), O(nr^2 nc) for nr <= nc.
// Heap-free: the caller passes the workspace (assignment_workspace_size). An
// entry of +inf forbids a pair; NaN and -inf are invalid.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "rangefuse/config.hpp"
#include "rangefuse/status.hpp"

namespace rangefuse {
inline namespace RANGEFUSE_ISA_NAMESPACE {
namespace detail {

// Workspace for an nr x nc problem: T values and std::ptrdiff_t indices.
struct AssignmentWorkspaceSize {
  std::size_t values, indices;
};

constexpr AssignmentWorkspaceSize assignment_workspace_size(std::size_t nr, std::size_t nc) noexcept {
  const std::size_t small = nr < nc ? nr : nc, large = nr < nc ? nc : nr;
  // u (small), v (large), shortest (large); path (large), row4col (large),
  // col4row (small), remaining (large), and one flag row each (small + large).
  return {small + 2 * large, 4 * large + 2 * small};
}

template <class T>
struct AssignmentWorkspace {
  T* values{nullptr};
  std::size_t value_capacity{0};
  std::ptrdiff_t* indices{nullptr};
  std::size_t index_capacity{0};
};

namespace assignment {

// The cost of (row, col) of the problem as solved: rows are the shorter side.
template <class T>
struct View {
  const T* cost;
  std::ptrdiff_t row_stride, col_stride;
  bool negate;  // maximise
  T operator()(std::size_t r, std::size_t c) const noexcept {
    const T x = cost[static_cast<std::ptrdiff_t>(r) * row_stride + static_cast<std::ptrdiff_t>(c) * col_stride];
    return negate ? -x : x;
  }
};

// One shortest augmenting path from `row` to a free column, updating the
// potentials; the sink column, or -1 when every remaining column is forbidden.
template <class T>
std::ptrdiff_t augmenting_path(const View<T>& cost, std::size_t nr, std::size_t nc, std::size_t row, T* u, T* v,
                               T* shortest, std::ptrdiff_t* path, const std::ptrdiff_t* row4col,
                               std::ptrdiff_t* remaining, std::ptrdiff_t* row_seen, std::ptrdiff_t* col_seen,
                               T* min_value) noexcept {
  const T inf = std::numeric_limits<T>::infinity();
  for (std::size_t j = 0; j < nc; ++j) {
    shortest[j] = inf, path[j] = -1, col_seen[j] = 0;
    remaining[j] = static_cast<std::ptrdiff_t>(nc - 1 - j);
  }
  for (std::size_t i = 0; i < nr; ++i) row_seen[i] = 0;
  std::size_t left = nc, i = row;
  T reached = 0;
  for (;;) {
    row_seen[i] = 1;
    std::size_t best = nc;  // position in `remaining`
    T lowest = inf;
    for (std::size_t k = 0; k < left; ++k) {
      const auto j = static_cast<std::size_t>(remaining[k]);
      const T reduced = reached + cost(i, j) - u[i] - v[j];
      if (reduced < shortest[j]) path[j] = static_cast<std::ptrdiff_t>(i), shortest[j] = reduced;
      // Prefer a free column among equals: the path ends sooner.
      if (shortest[j] < lowest || (shortest[j] == lowest && row4col[j] < 0)) lowest = shortest[j], best = k;
    }
    if (best == nc || !(lowest < inf)) return -1;
    reached = lowest;
    const auto j = static_cast<std::size_t>(remaining[best]);
    col_seen[j] = 1;
    remaining[best] = remaining[--left];
    if (row4col[j] < 0) {
      *min_value = reached;
      return static_cast<std::ptrdiff_t>(j);
    }
    i = static_cast<std::size_t>(row4col[j]);
  }
}

}  // namespace assignment

// Solves min sum cost(r, col[r]) over assignments of min(nr, nc) pairs (the
// maximum with `maximize`). cost(r, c) = cost[r * row_stride + c * col_stride].
// Writes, for each row r, its column or -1 (rows beyond nc are left without one)
// to col_for_row[0, nr). Status: ok; scratch_too_small when the workspace is
// too small; invalid_cost for a NaN or -inf entry (+inf for a maximum); infeasible
// when the allowed pairs cannot pair every row of the shorter side.
template <class T>
Status linear_sum_assignment(const T* cost, std::size_t nr, std::size_t nc, std::ptrdiff_t row_stride,
                             std::ptrdiff_t col_stride, bool maximize, AssignmentWorkspace<T> w,
                             std::ptrdiff_t* col_for_row) noexcept {
  for (std::size_t r = 0; r < nr; ++r) col_for_row[r] = -1;
  if (nr == 0 || nc == 0) return Status::ok;
  const AssignmentWorkspaceSize need = assignment_workspace_size(nr, nc);
  if (w.value_capacity < need.values || w.index_capacity < need.indices) return Status::scratch_too_small;
  for (std::size_t r = 0; r < nr; ++r) {
    for (std::size_t c = 0; c < nc; ++c) {
      const T x = cost[static_cast<std::ptrdiff_t>(r) * row_stride + static_cast<std::ptrdiff_t>(c) * col_stride];
      if (std::isnan(x) ||
          (maximize ? x == std::numeric_limits<T>::infinity() : x == -std::numeric_limits<T>::infinity())) {
        return Status::invalid_cost;
      }
    }
  }
  // Rows are the shorter side: a tall matrix is solved transposed.
  const bool transpose = nr > nc;
  const std::size_t rows = transpose ? nc : nr, cols = transpose ? nr : nc;
  const assignment::View<T> view{cost, transpose ? col_stride : row_stride, transpose ? row_stride : col_stride,
                                 maximize};
  T* u = w.values;
  T* v = u + rows;
  T* shortest = v + cols;
  std::ptrdiff_t* path = w.indices;
  std::ptrdiff_t* row4col = path + cols;
  std::ptrdiff_t* remaining = row4col + cols;
  std::ptrdiff_t* col_seen = remaining + cols;
  std::ptrdiff_t* col4row = col_seen + cols;
  std::ptrdiff_t* row_seen = col4row + rows;
  for (std::size_t i = 0; i < rows; ++i) u[i] = 0, col4row[i] = -1;
  for (std::size_t j = 0; j < cols; ++j) v[j] = 0, row4col[j] = -1;
  for (std::size_t row = 0; row < rows; ++row) {
    T min_value = 0;
    const std::ptrdiff_t sink = assignment::augmenting_path(view, rows, cols, row, u, v, shortest, path, row4col,
                                                            remaining, row_seen, col_seen, &min_value);
    if (sink < 0) return Status::infeasible_assignment;
    // Potentials: the tree's rows and columns move by how far the sink lies beyond them.
    u[row] += min_value;
    for (std::size_t i = 0; i < rows; ++i) {
      if (row_seen[i] && i != row) u[i] += min_value - shortest[static_cast<std::size_t>(col4row[i])];
    }
    for (std::size_t j = 0; j < cols; ++j) {
      if (col_seen[j]) v[j] -= min_value - shortest[j];
    }
    // Augment along the path back from the sink.
    for (auto j = static_cast<std::size_t>(sink);;) {
      const auto i = static_cast<std::size_t>(path[j]);
      row4col[j] = static_cast<std::ptrdiff_t>(i);
      const std::ptrdiff_t previous = col4row[i];
      col4row[i] = static_cast<std::ptrdiff_t>(j);
      if (i == row) break;
      j = static_cast<std::size_t>(previous);
    }
  }
  if (transpose) {
    for (std::size_t j = 0; j < cols; ++j) col_for_row[j] = row4col[j];
  } else {
    for (std::size_t i = 0; i < rows; ++i) col_for_row[i] = col4row[i];
  }
  return Status::ok;
}

}  // namespace detail
}  // namespace RANGEFUSE_ISA_NAMESPACE
}  // namespace rangefuse
