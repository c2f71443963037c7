// Warm starts: a level's active-set guess from its previous cycle or from the level above.
#include <algorithm>

#include "hitask/core/resolver.hpp"

namespace hitask {

void Resolver::reset_warm_start() noexcept {
  std::fill(has_previous_.begin(), has_previous_.end(), std::uint8_t{0});
}

void Resolver::prepare_warm_start(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  LevelReport& report = report_.levels[i];
  report.warm_start_source = 0;
  if (options_.warm_start == WarmStartMode::none)
    return;

  const QpDims dims = problems_[i].dims();
  const bool previous = has_previous_[i] != 0 && solutions_[i].active.dims() == dims;
  if (previous) {
    warm_.assign(solutions_[i].active);
    report.warm_start_source = 1;
    return;
  }
  if (level == 0)
    return;

  // The level above's rows (its soft rows, then the same frozen and torque rows) are this
  // level's rows after its own m; its first n bounds are the joint bounds. This level's own rows
  // start inactive.
  const ActiveSet& from = solutions_[i - 1].active;
  const int m = level_rows_[i];
  warm_.resize(dims);
  warm_.clear();
  for (int q = 0; q < from.dims().rows && m + q < dims.rows; ++q)
    warm_.set_row(m + q, from.row(q));
  for (int j = 0; j < n_; ++j)
    warm_.set_bound(j, from.bound(j));
  report.warm_start_source = 2;
}

}  // namespace hitask
