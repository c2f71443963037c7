#include "hitask/core/active_set.hpp"

#include <algorithm>
#include <string>

#include "hitask/core/error.hpp"

namespace hitask {

void ActiveSet::reserve(QpDims capacity) {
  if (capacity.variables < 0 || capacity.rows < 0) {
    throw InvalidArgument("ActiveSet capacity must be non-negative");
  }
  capacity_ = capacity;
  dims_ = capacity;
  rows_.assign(static_cast<std::size_t>(capacity.rows), ActiveSide::inactive);
  bounds_.assign(static_cast<std::size_t>(capacity.variables), ActiveSide::inactive);
}

void ActiveSet::resize(QpDims dims) {
  if (!capacity_.holds(dims)) {
    throw InvalidArgument("ActiveSet::resize: " + std::to_string(dims.variables) + " x " +
                          std::to_string(dims.rows) + " exceeds the capacity");
  }
  for (int i = dims_.rows; i < dims.rows; ++i)
    set_row(i, ActiveSide::inactive);
  for (int j = dims_.variables; j < dims.variables; ++j)
    set_bound(j, ActiveSide::inactive);
  dims_ = dims;
}

void ActiveSet::clear() {
  std::fill(rows_.begin(), rows_.end(), ActiveSide::inactive);
  std::fill(bounds_.begin(), bounds_.end(), ActiveSide::inactive);
}

void ActiveSet::assign(const ActiveSet& from) {
  resize(from.dims());
  std::copy_n(from.rows_.begin(), dims_.rows, rows_.begin());
  std::copy_n(from.bounds_.begin(), dims_.variables, bounds_.begin());
}

int ActiveSet::count() const {
  int n = 0;
  for (int i = 0; i < dims_.rows; ++i)
    n += row(i) != ActiveSide::inactive ? 1 : 0;
  for (int j = 0; j < dims_.variables; ++j)
    n += bound(j) != ActiveSide::inactive ? 1 : 0;
  return n;
}

bool operator==(const ActiveSet& a, const ActiveSet& b) {
  if (!(a.dims_ == b.dims_))
    return false;
  for (int i = 0; i < a.dims_.rows; ++i) {
    if (a.row(i) != b.row(i))
      return false;
  }
  for (int j = 0; j < a.dims_.variables; ++j) {
    if (a.bound(j) != b.bound(j))
      return false;
  }
  return true;
}

}  // namespace hitask
