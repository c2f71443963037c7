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

  // The level above's soft rows are this level's first frozen rows (after its own k slack
  // rows), followed by the same frozen and torque rows; its first n bounds are the joint bounds.
  // An eliminated (equality) row of the level above holds as an equality; this level's own
  // rows start inactive.
  const ActiveSet& from = solutions_[i - 1].active;
  const int k = slack_count_[i];
  const int m_above = level_rows_[i - 1];
  const int k_above = slack_count_[i - 1];
  warm_.resize(dims);
  warm_.clear();
  const std::vector<std::uint8_t>& keeps_above = keeps_slack_[i - 1];
  int p = 0;  // the level above's QP row
  for (int r = 0; r < m_above && k + r < dims.rows; ++r) {
    const bool kept = keeps_above[static_cast<std::size_t>(r)] != 0;
    warm_.set_row(k + r, kept ? from.row(p++) : ActiveSide::equality);
  }
  for (int q = k_above; q < from.dims().rows && k + m_above + (q - k_above) < dims.rows; ++q)
    warm_.set_row(k + m_above + (q - k_above), from.row(q));
  for (int j = 0; j < n_; ++j)
    warm_.set_bound(j, from.bound(j));
  report.warm_start_source = 2;
}

}  // namespace hitask
