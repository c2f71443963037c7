// Building a level's QP in place from the stacked task rows, and what a solved level leaves the
// levels below: its slack and its frozen rows.
#include <algorithm>

#include "hitask/core/numeric.hpp"
#include "hitask/core/resolver.hpp"
#include "sparse_levels.hpp"

namespace hitask {

namespace {

// rows [first, first + count) of A into rows [to, to + count) of C, column by column: both are
// column-major, so each column is one contiguous copy (Eigen's block assignment of these few
// short columns costs several times more).
void copy_rows(const Eigen::MatrixXd& A, int first, int count, QpProblem::MatrixView& C, int to) {
  for (Eigen::Index c = 0; c < A.cols(); ++c)
    std::copy_n(A.col(c).data() + first, count, C.col(c).data() + to);
}

}  // namespace

bool Resolver::follow_sparse_patterns() noexcept {
  sparse_->refresh(levels_, level_offset_);
  // A row with a nonzero its task declared structurally zero would lose it in a sparse level.
  const int used = level_offset_[0] + level_rows_[0];
  const int row = sparse_->first_row_off_pattern(A_, used);
  if (row < 0) {
    sparse_->squared_norms(A_, frozen_margin_.head(used));
    take_margins(used);
    return true;
  }
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    if (row >= level_offset_[i] && row < level_offset_[i] + level_rows_[i])
      report_.failed_level = static_cast<int>(i);
  }
  return false;
}

detail::LevelLayout Resolver::level_layout(int level) const noexcept {
  const auto i = static_cast<std::size_t>(level);
  const int used = level_offset_[0] + level_rows_[0];
  return {level_rows_[i], level_offset_[i], used - level_offset_[i] - level_rows_[i],
          shaper_.torque_row_count()};
}

bool Resolver::build_level(int level) noexcept {
  const detail::LevelLayout layout = level_layout(level);
  const int m = layout.rows;
  const int offset = layout.offset;
  const int frozen = layout.frozen;
  QpProblem& problem = problems_[static_cast<std::size_t>(level)];
  if (problem.is_sparse()) {
    if (!sparse_->write(level, layout, A_, problem))
      return false;
  } else {
    write_dense_matrices(level, layout);
  }

  auto lb = problem.lb();
  auto ub = problem.ub();
  auto lbC = problem.lbC();
  auto ubC = problem.ubC();
  lbC.head(m) = sd_min_.segment(offset, m);
  ubC.head(m) = sd_max_.segment(offset, m);
  if (frozen > 0) {
    lbC.segment(m, frozen) = frozen_min_.segment(offset + m, frozen);
    ubC.segment(m, frozen) = frozen_max_.segment(offset + m, frozen);
  }
  if (layout.torque_rows > 0) {
    lbC.tail(layout.torque_rows) = torque_min_;
    ubC.tail(layout.torque_rows) = torque_max_;
  }
  lb.head(n_) = shaper_.lower();
  ub.head(n_) = shaper_.upper();
  lb.tail(m).setConstant(-kInfinity);  // the slacks are free
  ub.tail(m).setConstant(kInfinity);
  return true;
}

void Resolver::write_dense_matrices(int level, const detail::LevelLayout& layout) noexcept {
  const auto i = static_cast<std::size_t>(level);
  const int m = layout.rows;
  const int torque_rows = layout.torque_rows;
  QpProblem& problem = problems_[i];
  const QpDims dims{n_ + m, m + layout.frozen + torque_rows};

  if (structure_rows_[i] != m || problem.dims() != dims) {
    // The parts that depend only on the row counts: H = diag(rho I, I), g = 0, the slacks'
    // -I, the zero slack columns of the frozen and torque rows, the torque matrix. Written
    // once, kept while the level's row counts stay the same.
    problem.resize(dims);
    auto H = problem.H();
    H.setZero();
    H.diagonal().head(n_).setConstant(options_.rho);
    H.diagonal().tail(m).setOnes();
    problem.g().setZero();
    auto C = problem.C();
    C.setZero();
    C.block(0, n_, m, m).diagonal().setConstant(-1.0);
    if (torque_rows > 0)
      C.block(m + layout.frozen, 0, torque_rows, n_) = shaper_.torque_matrix();
    structure_rows_[i] = m;
  }

  // A view taken after any resize (an Eigen block cannot be re-pointed by assignment).
  auto C = problem.C();
  copy_rows(A_, layout.offset, m, C, 0);
  if (layout.frozen > 0)
    copy_rows(A_, layout.offset + m, layout.frozen, C, m);
}

void Resolver::store_slack(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  const int m = level_rows_[i];
  report_.levels[i].slack_storage.head(m) = solutions_[i].x().tail(m);
}

void Resolver::freeze_level(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  const int m = level_rows_[i];
  const int offset = level_offset_[i];
  const auto x = solutions_[i].x();
  // The command candidate: the level's qd_v clamped into the shaped box (the backend meets the
  // bounds only within its tolerance).
  command_ = x.head(n_).cwiseMax(shaper_.lower()).cwiseMin(shaper_.upper());
  const auto slack = report_.levels[i].slack_storage.head(m);
  for (int r = 0; r < m; ++r) {
    const double s = slack(r);
    double lo = sd_min_(offset + r);
    double hi = sd_max_(offset + r);
    if (options_.freeze_mode == FreezeMode::shifted_band) {
      lo += s;
      hi += s;
    } else {
      lo += std::min(s, 0.0);
      hi += std::max(s, 0.0);
    }
    frozen_min_(offset + r) = lo;
    frozen_max_(offset + r) = hi;
  }
  // Every hard row of the levels below (frozen rows of this level and all above, torque rows)
  // is widened just enough to contain the clamped command plus the primal tolerance, so that
  // each lower level's QP is feasible and never degenerates to a single point. The tolerance
  // is taken in the units the solver judges the row in (scaled by max(1, |a_r|)): a wrench
  // row (entries ~1e3) may be missed by 1e-6 in a solved level, and a margin of 1e-9 made
  // the room such a row leaves the levels below a matter of rounding (docs/resolver.md,
  // Freezing). This relaxes a level's achieved error by at most the solver's tolerance.
  const int used = level_offset_[0] + level_rows_[0];
  auto achieved = achieved_.segment(offset, used - offset);
  // Over the rows' patterns when they are known; else coefficient-based: a few rows of 7
  // entries, far too small for the GEMV kernel.
  if (sparse_)
    sparse_->row_products(A_, offset, command_, achieved);
  else
    achieved.noalias() = A_.middleRows(offset, used - offset).lazyProduct(command_);
  for (int r = 0; r < used - offset; ++r) {
    const double margin = frozen_margin_(offset + r);
    frozen_min_(offset + r) = std::min(frozen_min_(offset + r), achieved(r) - margin);
    frozen_max_(offset + r) = std::max(frozen_max_(offset + r), achieved(r) + margin);
  }
  if (shaper_.has_torque_rows()) {
    torque_product_.noalias() = shaper_.torque_matrix().lazyProduct(command_);
    for (int r = 0; r < n_; ++r) {
      torque_min_(r) = std::min(torque_min_(r), torque_product_(r) - torque_margin_(r));
      torque_max_(r) = std::max(torque_max_(r), torque_product_(r) + torque_margin_(r));
    }
  }
}

}  // namespace hitask
