// Building a level's QP in place from the stacked task rows, and what a solved level leaves the
// levels below: its slack and its frozen rows.
#include <algorithm>
#include <cmath>

#include "hitask/core/numeric.hpp"
#include "hitask/core/resolver.hpp"

namespace hitask {

namespace {

// H += a a', g -= target a for column-major H (n x n, leading dimension ld). The columns of H
// and a never overlap; saying so lets the compiler vectorize the column updates.
void add_outer_product(const double* __restrict a, double target, int n, double* __restrict h,
                       Eigen::Index ld, double* __restrict g) {
  for (int c = 0; c < n; ++c) {
    double* __restrict column = h + c * ld;
    const double ac = a[c];
    for (int k = 0; k < n; ++k)
      column[k] += ac * a[k];
    g[c] -= target * ac;
  }
}

// rows [first, first + count) of A into rows [to, to + count) of C, column by column: both are
// column-major, so each column is one contiguous copy (Eigen's block assignment of these few
// short columns costs several times more).
void copy_rows(const Eigen::MatrixXd& A, int first, int count, QpProblem::MatrixView& C, int to) {
  for (Eigen::Index c = 0; c < A.cols(); ++c)
    std::copy_n(A.col(c).data() + first, count, C.col(c).data() + to);
}

}  // namespace

void Resolver::select_slack_rows(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  const int m = level_rows_[i];
  if (options_.equality_slacks == EqualitySlacks::keep) {
    slack_count_[i] = m;  // every row keeps its slack (the flags stay set from setup)
    return;
  }
  const int offset = level_offset_[i];
  int count = 0;
  for (int r = 0; r < m; ++r) {
    const double lo = sd_min_(offset + r);
    bool keeps = !(lo == sd_max_(offset + r) && std::isfinite(lo));
    // The row's joint: its only nonzero entry (-1: none, -2: more than one).
    int joint = -1;
    for (int c = 0; c < n_ && !keeps && joint != -2; ++c) {
      if (A_(offset + r, c) != 0.0)
        joint = joint == -1 ? c : -2;
    }
    if (options_.equality_slacks == EqualitySlacks::single_joint && joint == -2)
      keeps = true;
    keeps_slack_[i][static_cast<std::size_t>(r)] = keeps ? 1 : 0;
    eliminated_joint_[i][static_cast<std::size_t>(r)] = joint;
    count += keeps ? 1 : 0;
  }
  slack_count_[i] = count;
}

void Resolver::write_condensed_objective(int level) noexcept {
  // H_qq = rho I + sum_E a_r' a_r and g_q = -sum_E sd_r a_r' over the rows E that gave up their
  // slack: the expansion of 1/2 |a_r qd_v - sd_r|^2 without its constant.
  const auto i = static_cast<std::size_t>(level);
  const int m = level_rows_[i];
  const int offset = level_offset_[i];
  QpProblem& problem = problems_[i];
  auto H = problem.H();
  auto g = problem.g();
  bool single_joints = true;
  bool folded = false;
  for (int r = 0; r < m; ++r) {
    if (keeps_slack_[i][static_cast<std::size_t>(r)] != 0)
      continue;
    folded = true;
    single_joints = single_joints && eliminated_joint_[i][static_cast<std::size_t>(r)] != -2;
  }
  if (condensed_[i] == kFoldedDense || !single_joints)
    H.topLeftCorner(n_, n_).setZero();
  H.diagonal().head(n_).setConstant(options_.rho);
  g.head(n_).setZero();
  condensed_[i] = !folded ? kPaperForm : single_joints ? kFoldedDiagonal : kFoldedDense;
  for (int r = 0; r < m; ++r) {
    if (keeps_slack_[i][static_cast<std::size_t>(r)] != 0)
      continue;
    const double target = sd_min_(offset + r);
    if (single_joints) {  // one entry a on joint j: H_jj += a^2, g_j -= sd a
      const int j = eliminated_joint_[i][static_cast<std::size_t>(r)];
      if (j >= 0) {
        const double a = A_(offset + r, j);
        H(j, j) += a * a;
        g(j) -= target * a;
      }
      continue;
    }
    // Rank-one updates of H's contiguous columns; H(i, c) and H(c, i) sum the same products in
    // the same order, so H is exactly symmetric.
    double* a = condensed_row_.data();
    for (int c = 0; c < n_; ++c)
      a[c] = A_(offset + r, c);
    add_outer_product(a, target, n_, &H.coeffRef(0, 0), H.outerStride(), g.data());
  }
}

void Resolver::build_level(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  select_slack_rows(level);
  const int m = level_rows_[i];
  const int k = slack_count_[i];  // soft rows that keep their slack (all m unless eliminated)
  const int offset = level_offset_[i];
  const int used = levels_.empty() ? 0 : level_offset_[0] + level_rows_[0];
  const int frozen = used - offset - m;
  const int torque_rows = shaper_.torque_row_count();
  const int variables = n_ + k;
  QpProblem& problem = problems_[i];
  const QpDims dims{variables, k + frozen + torque_rows};

  if (structure_rows_[i] != k || problem.dims() != dims) {
    // The parts that depend only on the row counts: H = diag(rho I, I), g = 0, the slacks'
    // -I, the zero slack columns of the frozen and torque rows, the torque matrix, unbounded
    // slacks. Written once, kept while the level's row counts stay the same.
    problem.resize(dims);
    auto H = problem.H();
    H.setZero();
    H.diagonal().head(n_).setConstant(options_.rho);
    H.diagonal().tail(k).setOnes();
    problem.g().setZero();
    auto C = problem.C();
    C.setZero();
    C.block(0, n_, k, k).diagonal().setConstant(-1.0);
    if (torque_rows > 0)
      C.block(k + frozen, 0, torque_rows, n_) = shaper_.torque_matrix();
    problem.lb().tail(k).setConstant(-kInfinity);
    problem.ub().tail(k).setConstant(kInfinity);
    structure_rows_[i] = k;
    condensed_[i] = kPaperForm;
  }

  // Views taken after any resize (an Eigen block cannot be re-pointed by assignment).
  auto C = problem.C();
  auto lb = problem.lb();
  auto ub = problem.ub();
  auto lbC = problem.lbC();
  auto ubC = problem.ubC();
  if (k == m) {
    copy_rows(A_, offset, m, C, 0);
    lbC.head(m) = sd_min_.segment(offset, m);
    ubC.head(m) = sd_max_.segment(offset, m);
  } else {
    int p = 0;
    for (int r = 0; r < m; ++r) {
      if (keeps_slack_[i][static_cast<std::size_t>(r)] == 0)
        continue;
      C.row(p).head(n_) = A_.row(offset + r);
      lbC(p) = sd_min_(offset + r);
      ubC(p) = sd_max_(offset + r);
      ++p;
    }
  }
  // Also when no row gave up its slack this cycle but H still holds an earlier cycle's fold (a
  // level whose row count changed can keep its dims): the loop then writes rho I back.
  if (k < m || condensed_[i] != kPaperForm)
    write_condensed_objective(level);
  if (frozen > 0) {
    copy_rows(A_, offset + m, frozen, C, k);
    lbC.segment(k, frozen) = frozen_min_.segment(offset + m, frozen);
    ubC.segment(k, frozen) = frozen_max_.segment(offset + m, frozen);
  }
  if (torque_rows > 0) {
    lbC.tail(torque_rows) = torque_min_;
    ubC.tail(torque_rows) = torque_max_;
  }
  lb.head(n_) = shaper_.lower();
  ub.head(n_) = shaper_.upper();
}

void Resolver::store_slack(int level) noexcept {
  // s_r from the QP's slack where the row kept one, else s_r = a_r qd_v - sd_r (equality row).
  const auto i = static_cast<std::size_t>(level);
  const int m = level_rows_[i];
  const int k = slack_count_[i];
  const int offset = level_offset_[i];
  const auto x = solutions_[i].x();
  auto slack = report_.levels[i].slack_storage.head(m);
  if (k == m) {
    slack = x.tail(m);
    return;
  }
  int p = 0;
  for (int r = 0; r < m; ++r) {
    const int joint = eliminated_joint_[i][static_cast<std::size_t>(r)];
    if (keeps_slack_[i][static_cast<std::size_t>(r)] != 0)
      slack(r) = x(n_ + p++);
    else if (joint >= 0)  // a row on one joint: the product is one term
      slack(r) = A_(offset + r, joint) * x(joint) - sd_min_(offset + r);
    else if (joint == -1)  // a zero row
      slack(r) = -sd_min_(offset + r);
    else
      slack(r) = A_.row(offset + r).dot(x.head(n_)) - sd_min_(offset + r);
  }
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
  // Coefficient-based: a few rows of 7 entries, far too small for the GEMV kernel.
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
