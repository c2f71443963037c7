#include "hitask/core/qp_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "hitask/core/error.hpp"

namespace hitask {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Symmetry is judged relative to the largest entry of H so that scaled problems behave alike.
constexpr double kSymmetryTolerance = 1e-10;

bool valid_lower(double lo) { return !std::isnan(lo) && lo != kInf; }
bool valid_upper(double hi) { return !std::isnan(hi) && hi != -kInf; }

// Contribution of one two-sided constraint value `v` in [lo, hi] with multiplier `mult`
// (positive at the upper side) to the residuals.
void add_constraint_residuals(double v, double lo, double hi, double mult, KktResiduals& r) {
  r.primal = std::max({r.primal, lo - v, v - hi});
  if (mult > 0.0) {
    if (hi == kInf) {
      r.dual = std::max(r.dual, mult);
    } else {
      r.complementarity = std::max(r.complementarity, mult * std::abs(hi - v));
    }
  } else if (mult < 0.0) {
    if (lo == -kInf) {
      r.dual = std::max(r.dual, -mult);
    } else {
      r.complementarity = std::max(r.complementarity, -mult * std::abs(v - lo));
    }
  }
}

double finite_abs(double v) { return std::isfinite(v) ? std::abs(v) : 0.0; }

}  // namespace

ProblemDefect find_defect(const QpProblem& p, QpDims capacity) {
  if (!capacity.holds(p.dims())) return {DefectKind::dims_exceed_capacity, -1, -1};
  return find_defect(p);
}

ProblemDefect find_defect(const QpProblem& p) {
  const int n = p.variables();
  const int m = p.rows();
  const auto H = p.H();
  double h_max = 0.0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(H(i, j))) return {DefectKind::nonfinite_H, i, j};
      h_max = std::max(h_max, std::abs(H(i, j)));
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = j + 1; i < n; ++i) {
      if (std::abs(H(i, j) - H(j, i)) > kSymmetryTolerance * (1.0 + h_max)) {
        return {DefectKind::asymmetric_H, i, j};
      }
    }
  }
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(p.g()(j))) return {DefectKind::nonfinite_g, j, -1};
  }
  const auto C = p.C();
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      if (!std::isfinite(C(i, j))) return {DefectKind::nonfinite_C, i, j};
    }
  }
  for (int i = 0; i < m; ++i) {
    const double lo = p.lbC()(i);
    const double hi = p.ubC()(i);
    if (!valid_lower(lo) || !valid_upper(hi)) return {DefectKind::invalid_row_bound, i, -1};
    if (lo > hi) return {DefectKind::crossed_row_bounds, i, -1};
  }
  for (int j = 0; j < n; ++j) {
    const double lo = p.lb()(j);
    const double hi = p.ub()(j);
    if (!valid_lower(lo) || !valid_upper(hi)) return {DefectKind::invalid_bound, j, -1};
    if (lo > hi) return {DefectKind::crossed_bounds, j, -1};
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
    case DefectKind::dims_exceed_capacity:
      out << "problem of " << p.variables() << " variables x " << p.rows()
          << " rows exceeds the capacity the backend was set up for";
      break;
    case DefectKind::nonfinite_H:
      out << "H(" << row << "," << col << ") = " << p.H()(row, col) << " is not finite";
      break;
    case DefectKind::asymmetric_H:
      out << "H is not symmetric: H(" << row << "," << col << ") = " << p.H()(row, col)
          << " but H(" << col << "," << row << ") = " << p.H()(col, row);
      break;
    case DefectKind::nonfinite_g:
      out << at("g", row) << " = " << p.g()(row) << " is not finite";
      break;
    case DefectKind::nonfinite_C:
      out << "C(" << row << "," << col << ") = " << p.C()(row, col) << " is not finite";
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
      out << at("lb", row) << " = " << p.lb()(row) << ", " << at("ub", row) << " = "
          << p.ub()(row) << ": expected lb < +inf, ub > -inf and no NaN";
      break;
    case DefectKind::crossed_bounds:
      out << at("lb", row) << " = " << p.lb()(row) << " is greater than " << at("ub", row)
          << " = " << p.ub()(row);
      break;
  }
  return out.str();
}

void check_problem(const QpProblem& problem) {
  const ProblemDefect defect = find_defect(problem);
  if (defect) throw InvalidArgument("invalid QP: " + defect.describe(problem));
}

double KktResiduals::worst() const {
  return std::max({stationarity, primal, dual, complementarity});
}

KktResiduals kkt_residuals(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& y,
                           const Eigen::Ref<const Eigen::VectorXd>& z) {
  KktResiduals r;
  const int n = p.variables();
  const int m = p.rows();
  const auto H = p.H();
  const auto C = p.C();
  double scale = 0.0;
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
    scale = std::max({scale, n > 0 ? C.row(i).cwiseAbs().maxCoeff() : 0.0,
                      finite_abs(p.lbC()(i)), finite_abs(p.ubC()(i))});
  }
  r.scale = 1.0 + scale;
  return r;
}

void project_onto_bounds(const QpProblem& p, Eigen::Ref<Eigen::VectorXd> x) {
  for (int j = 0; j < p.variables(); ++j) {
    const double lo = p.lb()(j);
    const double hi = p.ub()(j);
    double v = std::isfinite(x(j)) ? x(j) : 0.0;
    if (std::isfinite(lo) || lo == -kInf) v = std::max(v, lo);
    if (std::isfinite(hi) || hi == kInf) v = std::min(v, hi);
    x(j) = std::isfinite(v) ? v : 0.0;
  }
}

}  // namespace hitask
