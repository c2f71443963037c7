#include "hitask/core/qp_check.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask {

namespace {

constexpr const char* kOutOfRange =
    " is outside the supported range: expected 0 or a magnitude in [1e-100, 1e100]";
constexpr const char* kBoundOutOfRange =
    " is outside the supported range: expected +-inf, 0 or a magnitude in [1e-100, 1e100]";

// Symmetry is judged relative to the largest entry of H so that scaled problems behave alike.
constexpr double kSymmetryTolerance = 1e-10;

bool valid_lower(double lo) {
  return !std::isnan(lo) && lo != kInfinity;
}
bool valid_upper(double hi) {
  return !std::isnan(hi) && hi != -kInfinity;
}

// Contribution of one two-sided constraint value `v` in [lo, hi] with multiplier `mult`
// (positive at the upper side) to the residuals.
void add_constraint_residuals(double v, double lo, double hi, double mult, KktResiduals& r) {
  r.primal = std::max({r.primal, lo - v, v - hi});
  if (mult > 0.0) {
    if (hi == kInfinity) {
      r.dual = std::max(r.dual, mult);
    } else {
      r.complementarity = std::max(r.complementarity, mult * std::abs(hi - v));
    }
  } else if (mult < 0.0) {
    if (lo == -kInfinity) {
      r.dual = std::max(r.dual, -mult);
    } else {
      r.complementarity = std::max(r.complementarity, -mult * std::abs(v - lo));
    }
  }
}

double finite_abs(double v) {
  return std::isfinite(v) ? std::abs(v) : 0.0;
}

// Each part of a problem has a fast check; only a part it finds defective has the loops run
// that name the first bad entry. A control loop's vectors are a few to a few dozen entries long:
// below kShortCheck a plain loop costs less than a vectorized reduction's set-up.
constexpr Eigen::Index kShortCheck = 32;

// hi - lo >= 0 exactly when lo <= hi, lo is not +inf, hi is not -inf and neither is NaN (every
// other case gives a negative number or NaN). The flags are and-ed, not branched on.
template <typename Lower, typename Upper>
bool valid_bounds(const Lower& lo, const Upper& hi) {
  const Eigen::Index n = lo.size();
  if (n >= kShortCheck)
    return (hi - lo).template minCoeff<Eigen::PropagateNaN>() >= 0.0;
  const double* l = lo.data();
  const double* h = hi.data();
  bool even = true;
  bool odd = true;
  Eigen::Index i = 0;
  for (; i + 1 < n; i += 2) {
    even &= h[i] - l[i] >= 0.0;
    odd &= h[i + 1] - l[i + 1] >= 0.0;
  }
  if (i < n)
    even &= h[i] - l[i] >= 0.0;
  return even && odd;
}

// The first stored entry of a sparse matrix that is non-finite, then the first above the range,
// as (row, col) of the matrix (for H, the entry of its stored upper triangle).
ProblemDefect sparse_values_defect(const QpProblem::ConstSparseView& M, DefectKind nonfinite,
                                   DefectKind out_of_range) {
  const double* v = M.valuePtr();
  if (all_within(v, M.nonZeros(), kMaxSupportedMagnitude))
    return {};
  for (const bool finite_pass : {true, false}) {
    for (int j = 0; j < M.cols(); ++j) {
      for (int k = M.outerIndexPtr()[j]; k < M.outerIndexPtr()[j + 1]; ++k) {
        const bool bad =
            finite_pass ? !std::isfinite(v[k]) : std::abs(v[k]) > kMaxSupportedMagnitude;
        if (bad)
          return {finite_pass ? nonfinite : out_of_range, M.innerIndexPtr()[k], j};
      }
    }
  }
  return {};
}

ProblemDefect hessian_defect(const QpProblem& p) {
  // The sparse form stores one triangle: it is symmetric by construction.
  if (p.is_sparse())
    return sparse_values_defect(p.sparse_H(), DefectKind::nonfinite_H, DefectKind::out_of_range_H);
  const int n = p.variables();
  const auto H = p.H();
  bool finite = true;
  if (H.outerStride() == n) {
    finite = all_finite(H.data(), static_cast<Eigen::Index>(n) * n);
  } else {
    for (int j = 0; j < n && finite; ++j)
      finite = all_finite(H.col(j).data(), n);
  }
  double h_max = 0.0;
  if (finite) {
    h_max = n == 0 ? 0.0 : H.cwiseAbs().maxCoeff();
    const double tolerance = kSymmetryTolerance * (1.0 + h_max);
    bool symmetric = h_max <= kMaxSupportedMagnitude;
    for (int j = 0; j + 1 < n && symmetric; ++j) {
      // Column j below the diagonal against row j right of it.
      symmetric =
          (H.col(j).tail(n - j - 1) - H.row(j).tail(n - j - 1).transpose()).cwiseAbs().maxCoeff() <=
          tolerance;
    }
    if (symmetric)
      return {};
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(H(i, j)))
        return {DefectKind::nonfinite_H, i, j};
      h_max = std::max(h_max, std::abs(H(i, j)));
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (std::abs(H(i, j)) > kMaxSupportedMagnitude)
        return {DefectKind::out_of_range_H, i, j};
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = j + 1; i < n; ++i) {
      if (std::abs(H(i, j) - H(j, i)) > kSymmetryTolerance * (1.0 + h_max)) {
        return {DefectKind::asymmetric_H, i, j};
      }
    }
  }
  return {};
}

ProblemDefect g_defect(const QpProblem& p) {
  if (all_within(p.g().data(), p.variables(), kMaxSupportedMagnitude))
    return {};
  for (int j = 0; j < p.variables(); ++j) {
    if (!std::isfinite(p.g()(j)))
      return {DefectKind::nonfinite_g, j, -1};
  }
  for (int j = 0; j < p.variables(); ++j) {
    if (std::abs(p.g()(j)) > kMaxSupportedMagnitude)
      return {DefectKind::out_of_range_g, j, -1};
  }
  return {};
}

ProblemDefect c_defect(const QpProblem& p) {
  if (p.is_sparse())
    return sparse_values_defect(p.sparse_C(), DefectKind::nonfinite_C, DefectKind::out_of_range_C);
  const int n = p.variables();
  const int m = p.rows();
  const auto C = p.C();
  bool within = true;
  if (C.outerStride() == m) {  // one block of memory: one reduction
    within = all_within(C.data(), static_cast<Eigen::Index>(m) * n, kMaxSupportedMagnitude);
  } else {
    for (int j = 0; j < n && within; ++j)
      within = all_within(C.col(j).data(), m, kMaxSupportedMagnitude);
  }
  if (within)
    return {};
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      if (!std::isfinite(C(i, j)))
        return {DefectKind::nonfinite_C, i, j};
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      if (std::abs(C(i, j)) > kMaxSupportedMagnitude)
        return {DefectKind::out_of_range_C, i, j};
    }
  }
  return {};
}

// A matrix entry or a finite bound outside the supported range (0 is inside).
bool outside_range(double v) {
  const double a = std::abs(v);
  return a > kMaxSupportedMagnitude || (a < kMinSupportedMagnitude && a != 0.0);
}
bool bound_outside_range(double v) {
  return std::isfinite(v) && outside_range(v);
}

// The first entry of lo/hi that is not a valid band, as `invalid` or `crossed`.
template <typename Lower, typename Upper>
ProblemDefect band_defect(const Lower& lo, const Upper& hi, DefectKind invalid,
                          DefectKind crossed) {
  for (int i = 0; i < static_cast<int>(lo.size()); ++i) {
    if (!valid_lower(lo(i)) || !valid_upper(hi(i)))
      return {invalid, i, -1};
    if (lo(i) > hi(i))
      return {crossed, i, -1};
  }
  return {};
}

ProblemDefect bounds_defect(const QpProblem& p) {
  if (valid_bounds(p.lbC(), p.ubC()) && valid_bounds(p.lb(), p.ub()))
    return {};
  if (const ProblemDefect d = band_defect(p.lbC(), p.ubC(), DefectKind::invalid_row_bound,
                                          DefectKind::crossed_row_bounds))
    return d;
  return band_defect(p.lb(), p.ub(), DefectKind::invalid_bound, DefectKind::crossed_bounds);
}

}  // namespace

ProblemDefect find_defect(const QpProblem& p, QpDims capacity) {
  if (!capacity.holds(p.dims()))
    return {DefectKind::dims_exceed_capacity, -1, -1};
  return find_defect(p);
}

ProblemDefect find_defect(const QpProblem& p) {
  return find_defect(p, DefectScope::all);
}

ProblemDefect find_defect(const QpProblem& p, DefectScope scope) {
  // The order of the checks is part of the contract: H, g, C, row bounds, bounds.
  if (scope == DefectScope::all) {
    if (const ProblemDefect d = hessian_defect(p))
      return d;
  }
  if (const ProblemDefect d = g_defect(p))
    return d;
  if (scope != DefectScope::vectors) {
    if (const ProblemDefect d = c_defect(p))
      return d;
  }
  return bounds_defect(p);
}

// The first stored entry of a sparse matrix outside the supported range.
ProblemDefect sparse_range_defect(const QpProblem::ConstSparseView& M, DefectKind kind) {
  for (int j = 0; j < M.cols(); ++j) {
    for (int k = M.outerIndexPtr()[j]; k < M.outerIndexPtr()[j + 1]; ++k) {
      if (outside_range(M.valuePtr()[k]))
        return {kind, M.innerIndexPtr()[k], j};
    }
  }
  return {};
}

ProblemDefect find_range_defect(const QpProblem& p) {
  const int n = p.variables();
  const int m = p.rows();
  if (p.is_sparse()) {
    if (const ProblemDefect d = sparse_range_defect(p.sparse_H(), DefectKind::out_of_range_H))
      return d;
  } else {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        if (outside_range(p.H()(i, j)))
          return {DefectKind::out_of_range_H, i, j};
      }
    }
  }
  for (int j = 0; j < n; ++j) {
    if (outside_range(p.g()(j)))
      return {DefectKind::out_of_range_g, j, -1};
  }
  if (p.is_sparse()) {
    if (const ProblemDefect d = sparse_range_defect(p.sparse_C(), DefectKind::out_of_range_C))
      return d;
  } else {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < m; ++i) {
        if (outside_range(p.C()(i, j)))
          return {DefectKind::out_of_range_C, i, j};
      }
    }
  }
  for (int i = 0; i < m; ++i) {
    if (bound_outside_range(p.lbC()(i)) || bound_outside_range(p.ubC()(i)))
      return {DefectKind::out_of_range_row_bound, i, -1};
  }
  for (int j = 0; j < n; ++j) {
    if (bound_outside_range(p.lb()(j)) || bound_outside_range(p.ub()(j)))
      return {DefectKind::out_of_range_bound, j, -1};
  }
  return {};
}

std::string ProblemDefect::describe(const QpProblem& p) const {
  std::ostringstream out;
  out.precision(17);
  const auto at = [](const char* name, int i) {
    return std::string(name) + "(" + std::to_string(i) + ")";
  };
  switch (kind) {
    case DefectKind::none:
      return "no defect";
    case DefectKind::form_not_taken:
      out << "the problem is in the sparse form and this backend takes the dense form: convert it "
             "with QpProblem::to_dense() or use a backend that takes sparse problems (hitask "
             "solvers)";
      break;
    case DefectKind::dims_exceed_capacity:
      out << "problem of " << p.variables() << " variables x " << p.rows()
          << " rows exceeds the capacity the backend was set up for";
      break;
    case DefectKind::nonfinite_H:
      out << "H(" << row << "," << col << ") = " << p.H_entry(row, col) << " is not finite";
      break;
    case DefectKind::asymmetric_H:
      out << "H is not symmetric: H(" << row << "," << col << ") = " << p.H_entry(row, col)
          << " but H(" << col << "," << row << ") = " << p.H_entry(col, row);
      break;
    case DefectKind::nonfinite_g:
      out << at("g", row) << " = " << p.g()(row) << " is not finite";
      break;
    case DefectKind::nonfinite_C:
      out << "C(" << row << "," << col << ") = " << p.C_entry(row, col) << " is not finite";
      break;
    case DefectKind::invalid_row_bound:
      out << at("lbC", row) << " = " << p.lbC()(row) << ", " << at("ubC", row) << " = "
          << p.ubC()(row) << ": expected lbC < +inf, ubC > -inf and no NaN";
      break;
    case DefectKind::crossed_row_bounds:
      out << at("lbC", row) << " = " << p.lbC()(row) << " is greater than " << at("ubC", row)
          << " = " << p.ubC()(row);
      break;
    case DefectKind::invalid_bound:
      out << at("lb", row) << " = " << p.lb()(row) << ", " << at("ub", row) << " = " << p.ub()(row)
          << ": expected lb < +inf, ub > -inf and no NaN";
      break;
    case DefectKind::crossed_bounds:
      out << at("lb", row) << " = " << p.lb()(row) << " is greater than " << at("ub", row) << " = "
          << p.ub()(row);
      break;
    case DefectKind::out_of_range_H:
      out << "H(" << row << "," << col << ") = " << p.H_entry(row, col) << kOutOfRange;
      break;
    case DefectKind::out_of_range_g:
      out << at("g", row) << " = " << p.g()(row) << kOutOfRange;
      break;
    case DefectKind::out_of_range_C:
      out << "C(" << row << "," << col << ") = " << p.C_entry(row, col) << kOutOfRange;
      break;
    case DefectKind::out_of_range_row_bound:
      out << at("lbC", row) << " = " << p.lbC()(row) << ", " << at("ubC", row) << " = "
          << p.ubC()(row) << ": a finite bound" << kBoundOutOfRange;
      break;
    case DefectKind::out_of_range_bound:
      out << at("lb", row) << " = " << p.lb()(row) << ", " << at("ub", row) << " = " << p.ub()(row)
          << ": a finite bound" << kBoundOutOfRange;
      break;
  }
  return out.str();
}

void check_problem(const QpProblem& problem) {
  const ProblemDefect defect = find_defect(problem);
  if (defect)
    throw InvalidArgument("invalid QP: " + defect.describe(problem));
}

double KktResiduals::worst() const {
  return std::max({stationarity, primal, dual, complementarity});
}

namespace {

KktResiduals dense_residuals(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& y,
                             const Eigen::Ref<const Eigen::VectorXd>& z) {
  KktResiduals r;
  const int n = p.variables();
  const int m = p.rows();
  double scale = 0.0;
  const auto H = p.H();
  const auto C = p.C();
  for (int j = 0; j < n; ++j) {
    const double grad = H.col(j).dot(x) + p.g()(j) + C.col(j).dot(y) + z(j);
    r.stationarity = std::max(r.stationarity, std::abs(grad));
    scale = std::max({scale, H.col(j).cwiseAbs().maxCoeff(), std::abs(p.g()(j)),
                      finite_abs(p.lb()(j)), finite_abs(p.ub()(j))});
    add_constraint_residuals(x(j), p.lb()(j), p.ub()(j), z(j), r);
  }
  for (int i = 0; i < m; ++i) {
    const double v = C.row(i).dot(x);
    add_constraint_residuals(v, p.lbC()(i), p.ubC()(i), y(i), r);
    scale = std::max({scale, n > 0 ? C.row(i).cwiseAbs().maxCoeff() : 0.0, finite_abs(p.lbC()(i)),
                      finite_abs(p.ubC()(i))});
  }
  r.scale = 1.0 + scale;
  return r;
}

// The products of a sparse problem go to `work` (n + m entries): its rows cannot be read one
// by one.
KktResiduals sparse_residuals(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>& y,
                              const Eigen::Ref<const Eigen::VectorXd>& z,
                              Eigen::Ref<Eigen::VectorXd> work) {
  KktResiduals r;
  const int n = p.variables();
  const int m = p.rows();
  double scale = 0.0;
  eigen_assert(work.size() >= n + m);
  auto hx = work.head(n);
  auto cx = work.segment(n, m);
  p.multiply_H(x, hx);
  p.multiply_C(x, cx);
  const auto C = p.sparse_C();
  for (int j = 0; j < n; ++j) {
    double cty = 0.0;
    for (int k = C.outerIndexPtr()[j]; k < C.outerIndexPtr()[j + 1]; ++k)
      cty += C.valuePtr()[k] * y(C.innerIndexPtr()[k]);
    const double grad = hx(j) + p.g()(j) + cty + z(j);
    r.stationarity = std::max(r.stationarity, std::abs(grad));
    scale = std::max({scale, std::abs(p.g()(j)), finite_abs(p.lb()(j)), finite_abs(p.ub()(j))});
    add_constraint_residuals(x(j), p.lb()(j), p.ub()(j), z(j), r);
  }
  for (int i = 0; i < m; ++i) {
    add_constraint_residuals(cx(i), p.lbC()(i), p.ubC()(i), y(i), r);
    scale = std::max({scale, finite_abs(p.lbC()(i)), finite_abs(p.ubC()(i))});
  }
  r.scale = 1.0 + std::max({scale, p.H_max_abs(), p.C_max_abs()});
  return r;
}

}  // namespace

KktResiduals kkt_residuals(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& y,
                           const Eigen::Ref<const Eigen::VectorXd>& z) {
  if (!p.is_sparse())
    return dense_residuals(p, x, y, z);
  Eigen::VectorXd work(p.variables() + p.rows());
  return sparse_residuals(p, x, y, z, work);
}

KktResiduals kkt_residuals(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& y,
                           const Eigen::Ref<const Eigen::VectorXd>& z,
                           Eigen::Ref<Eigen::VectorXd> work) {
  return p.is_sparse() ? sparse_residuals(p, x, y, z, work) : dense_residuals(p, x, y, z);
}

void project_onto_bounds(const QpProblem& p, Eigen::Ref<Eigen::VectorXd> x) {
  for (int j = 0; j < p.variables(); ++j) {
    const double lo = p.lb()(j);
    const double hi = p.ub()(j);
    double v = std::isfinite(x(j)) ? x(j) : 0.0;
    if (std::isfinite(lo) || lo == -kInfinity)
      v = std::max(v, lo);
    if (std::isfinite(hi) || hi == kInfinity)
      v = std::min(v, hi);
    x(j) = std::isfinite(v) ? v : 0.0;
  }
}

}  // namespace hitask
