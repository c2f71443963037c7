#include "active_set_slack_elimination.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace hitask::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// A slack's coefficient below this fraction of its row's largest entry is not divided by:
// s = (b - c_r . x) / c would amplify the rounding of c_r . x.
constexpr double kSmallestCoefficient = 1e-6;
}  // namespace

void SlackElimination::reserve(QpDims capacity) {
  const auto n = static_cast<std::size_t>(capacity.variables);
  const auto m = static_cast<std::size_t>(capacity.rows);
  slack_row_.assign(n, -1);
  row_eliminated_.assign(m, 0);
  kept_variables_.reserve(n);
  kept_rows_.reserve(m);
  slacks_.reserve(n);
  row_.setZero(capacity.variables);
  hessian_.setZero(static_cast<Eigen::Index>(capacity.variables) * capacity.variables);
  hessian_size_ = -1;
  reduced_.reserve(capacity);
  warm_.reserve(capacity);
}

bool SlackElimination::same_hessian(const QpProblem& p) const {
  const int n = p.variables();
  if (n != hessian_size_)
    return false;
  const auto H = p.H();
  const auto bytes = sizeof(double) * static_cast<std::size_t>(n);
  if (H.outerStride() == n)  // one block of memory, packed like the copy
    return std::memcmp(H.data(), hessian_.data(), bytes * static_cast<std::size_t>(n)) == 0;
  for (int j = 0; j < n; ++j) {
    if (std::memcmp(H.col(j).data(), hessian_.data() + static_cast<std::ptrdiff_t>(j) * n, bytes) !=
        0)
      return false;
  }
  return true;
}

int SlackElimination::find(const QpProblem& p, bool same_hessian) {
  const int n = p.variables();
  const int m = p.rows();
  const auto H = p.H();
  kept_variables_.clear();
  kept_rows_.clear();
  slacks_.clear();
  bool any_free = false;
  for (int j = 0; j < n && !any_free; ++j)
    any_free = p.lb()(j) == -kInf && p.ub()(j) == kInf;
  if (!any_free)
    return 0;  // the common case of a general QP: not even H is looked at
  if (!same_hessian) {
    for (int j = 0; j < n; ++j)
      std::memcpy(hessian_.data() + static_cast<std::ptrdiff_t>(j) * n, H.col(j).data(),
                  sizeof(double) * static_cast<std::size_t>(n));
    hessian_size_ = n;
    hessian_diagonal_ = true;
    for (int j = 0; j < n && hessian_diagonal_; ++j) {
      for (int k = 0; k < n; ++k) {
        if (k != j && H(k, j) != 0.0) {
          hessian_diagonal_ = false;
          break;
        }
      }
    }
  }
  if (!hessian_diagonal_)
    return 0;
  std::fill_n(row_eliminated_.begin(), m, std::uint8_t{0});
  for (int j = 0; j < n; ++j) {
    int& row = slack_row_[static_cast<std::size_t>(j)];
    row = -1;
    if (p.lb()(j) == -kInf && p.ub()(j) == kInf)
      row = equality_row_of(p, j);
    if (row >= 0) {
      row_eliminated_[static_cast<std::size_t>(row)] = 1;
      slacks_.push_back(j);
    } else {
      kept_variables_.push_back(j);
    }
  }
  if (slacks_.empty())
    return 0;
  for (int i = 0; i < m; ++i) {
    if (row_eliminated_[static_cast<std::size_t>(i)] == 0)
      kept_rows_.push_back(i);
  }
  return static_cast<int>(slacks_.size());
}

int SlackElimination::equality_row_of(const QpProblem& p, int j) const {
  const int m = p.rows();
  const int n = p.variables();
  const auto C = p.C();
  const double* column = C.col(j).data();
  int row = -1;
  for (int i = 0; i < m; ++i) {
    if (column[i] != 0.0) {
      if (row >= 0)
        return -1;  // in two rows
      row = i;
    }
  }
  if (row < 0 || row_eliminated_[static_cast<std::size_t>(row)] != 0 ||
      p.lbC()(row) != p.ubC()(row) || !std::isfinite(p.lbC()(row)))
    return -1;
  // At most one other variable in the row keeps H_r diagonal (and the reduced QP as cheap as
  // the original); a dense row would make H_r dense.
  int others = 0;
  double largest = 0.0;
  for (int k = 0; k < n; ++k) {
    const double entry = std::abs(C(row, k));
    largest = std::max(largest, entry);
    others += k != j && entry != 0.0 ? 1 : 0;
  }
  if (others > 1 || std::abs(column[row]) < kSmallestCoefficient * largest)
    return -1;
  return row;
}

const QpProblem& SlackElimination::reduce(const QpProblem& p) {
  const int nr = static_cast<int>(kept_variables_.size());
  const int mr = static_cast<int>(kept_rows_.size());
  reduced_.resize(QpDims{nr, mr});
  const auto H = p.H();
  const auto C = p.C();
  auto Hr = reduced_.H();
  auto Cr = reduced_.C();
  double* gr = reduced_.g().data();
  const int* kv = kept_variables_.data();
  const int* kr = kept_rows_.data();
  for (int b = 0; b < nr; ++b) {
    const int kb = kv[b];
    const double* h = H.col(kb).data();
    const double* c = C.col(kb).data();
    double* hr = Hr.col(b).data();
    double* cr = Cr.col(b).data();
    for (int a = 0; a < nr; ++a)
      hr[a] = h[kv[a]];
    for (int a = 0; a < mr; ++a)
      cr[a] = c[kr[a]];
    gr[b] = p.g()(kb);
    reduced_.lb()(b) = p.lb()(kb);
    reduced_.ub()(b) = p.ub()(kb);
  }
  for (int a = 0; a < mr; ++a) {
    reduced_.lbC()(a) = p.lbC()(kr[a]);
    reduced_.ubC()(a) = p.ubC()(kr[a]);
  }
  // The substitution's rank-one terms: with v = sqrt(h) / |c| c_r, H_r += v v' adds the same
  // product v_a v_b to (a, b) and (b, a), so H_r stays exactly symmetric.
  constant_ = 0.0;
  double* v = row_.data();
  for (const int j : slacks_) {
    const int i = slack_row_[static_cast<std::size_t>(j)];
    const double c = C(i, j);
    const double h = H(j, j);
    const double b = p.lbC()(i);
    const double ge = p.g()(j);
    const double weight = h / (c * c);
    const double scale = std::sqrt(h) / std::abs(c);
    const double pull = weight * b + ge / c;
    constant_ += 0.5 * weight * b * b + ge * b / c;
    for (int a = 0; a < nr; ++a) {
      const double entry = C(i, kv[a]);
      v[a] = scale * entry;
      gr[a] -= pull * entry;
    }
    for (int col = 0; col < nr; ++col) {
      const double vb = v[col];
      if (vb == 0.0)
        continue;
      double* hr = Hr.col(col).data();
      for (int a = 0; a < nr; ++a)
        hr[a] += v[a] * vb;
    }
  }
  return reduced_;
}

const ActiveSet& SlackElimination::reduce_warm_start(const ActiveSet& full) {
  const int nr = static_cast<int>(kept_variables_.size());
  const int mr = static_cast<int>(kept_rows_.size());
  warm_.resize(QpDims{nr, mr});
  for (int a = 0; a < mr; ++a)
    warm_.set_row(a, full.row(kept_rows_[static_cast<std::size_t>(a)]));
  for (int b = 0; b < nr; ++b)
    warm_.set_bound(b, full.bound(kept_variables_[static_cast<std::size_t>(b)]));
  return warm_;
}

void SlackElimination::expand(const QpProblem& p, const QpSolution& reduced,
                              QpSolution& full) const {
  const int nr = static_cast<int>(kept_variables_.size());
  const int mr = static_cast<int>(kept_rows_.size());
  const auto C = p.C();
  auto x = full.x();
  auto y = full.row_multipliers();
  auto z = full.bound_multipliers();
  for (int b = 0; b < nr; ++b) {
    const int j = kept_variables_[static_cast<std::size_t>(b)];
    x[j] = reduced.x()(b);
    z[j] = reduced.bound_multipliers()(b);
    full.active.set_bound(j, reduced.active.bound(b));
  }
  for (int a = 0; a < mr; ++a) {
    const int i = kept_rows_[static_cast<std::size_t>(a)];
    y[i] = reduced.row_multipliers()(a);
    full.active.set_row(i, reduced.active.row(a));
  }
  double eliminated_violation = 0.0;
  for (const int j : slacks_) {
    const int i = slack_row_[static_cast<std::size_t>(j)];
    const double c = C(i, j);
    const double b = p.lbC()(i);
    double cx = 0.0;
    for (int col = 0; col < nr; ++col) {
      const int k = kept_variables_[static_cast<std::size_t>(col)];
      cx += C(i, k) * x[k];
    }
    const double s = (b - cx) / c;
    x[j] = s;
    z[j] = 0.0;
    y[i] = -(p.H()(j, j) * s + p.g()(j)) / c;
    full.active.set_bound(j, ActiveSide::inactive);
    full.active.set_row(i, ActiveSide::equality);
    eliminated_violation = std::max(eliminated_violation, std::abs(cx + c * s - b));
  }
  full.status = reduced.status;
  full.iterations = reduced.iterations;
  full.objective = reduced.objective + constant_;
  full.primal_residual = std::max(reduced.primal_residual, eliminated_violation);
  full.dual_residual = reduced.dual_residual;
  full.defect = reduced.defect;
}

}  // namespace hitask::detail
