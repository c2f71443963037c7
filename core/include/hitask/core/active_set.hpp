// Which side of which row and bound is active: the result of a solve and the warm start of the
// next one.
#pragma once

#include <cstdint>
#include <vector>

#include "hitask/core/qp_problem.hpp"

namespace hitask {

enum class ActiveSide : std::int8_t {
  inactive = 0,
  lower = 1,     ///< holds at its lower bound (lbC or lb)
  upper = 2,     ///< holds at its upper bound (ubC or ub)
  equality = 3,  ///< an equality row or a fixed variable (lower == upper)
};

/// One entry per row and per variable bound, sized once for a capacity like QpProblem.
/// A warm start may come from another problem (the previous cycle, the level above); entries it
/// gets wrong are repaired by the solver, they never make a solve fail.
class ActiveSet {
 public:
  ActiveSet() = default;
  explicit ActiveSet(QpDims capacity) { reserve(capacity); }

  /// Allocates for `capacity`, sets dims() = capacity and everything inactive.
  void reserve(QpDims capacity);
  /// Changes the active size without allocating; new entries are inactive. Throws
  /// InvalidArgument if `dims` exceeds capacity.
  void resize(QpDims dims);
  /// Marks everything inactive.
  void clear();
  /// Takes `from`'s dims and entries without allocating. Throws InvalidArgument like resize()
  /// if `from.dims()` exceeds this capacity.
  void assign(const ActiveSet& from);

  QpDims dims() const { return dims_; }
  QpDims capacity() const { return capacity_; }

  ActiveSide row(int i) const { return rows_[static_cast<std::size_t>(i)]; }
  ActiveSide bound(int j) const { return bounds_[static_cast<std::size_t>(j)]; }
  void set_row(int i, ActiveSide side) { rows_[static_cast<std::size_t>(i)] = side; }
  void set_bound(int j, ActiveSide side) { bounds_[static_cast<std::size_t>(j)] = side; }

  /// Number of active rows and bounds.
  int count() const;

  friend bool operator==(const ActiveSet& a, const ActiveSet& b);

 private:
  QpDims dims_;
  QpDims capacity_;
  std::vector<ActiveSide> rows_;
  std::vector<ActiveSide> bounds_;
};

}  // namespace hitask
