// Copyright (c) hitask contributors. BSD-3-Clause.
// Fuzz target: bytes -> one QP (sizes, H, g, C, bounds, options, warm start) -> active_set.
// Properties checked on every input:
//  - the status is one of the documented outcomes of a solve (never not_run);
//  - x has the problem's size and is finite, whatever the status;
//  - invalid_problem exactly when find_defect() reports a defect, and then x = 0;
//  - for a valid problem x lies in [lb, ub] (documented for every status);
//  - solved / solved_inaccurate: KKT residuals (computed here, independently of the solver's own
//    numbers) within a tolerance relative to the problem's scale;
//  - a valid problem with no rows, or with rows built around a point of the box, is never
//    reported infeasible.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "fuzz_check.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"

namespace hitask::fuzz {

namespace {

constexpr int kMaxVariables = 8;
constexpr int kMaxRows = 8;

std::string describe(const QpProblem& p, const QpSolution& s) {
  std::ostringstream out;
  out.precision(17);
  const Eigen::IOFormat f(Eigen::FullPrecision, Eigen::DontAlignCols, ", ", "; ", "", "", "[", "]");
  out << "n=" << p.variables() << " m=" << p.rows() << " status=" << to_string(s.status)
      << "\nH=" << p.H().format(f) << "\ng=" << p.g().transpose().format(f)
      << "\nC=" << p.C().format(f) << "\nlbC=" << p.lbC().transpose().format(f)
      << "\nubC=" << p.ubC().transpose().format(f) << "\nlb=" << p.lb().transpose().format(f)
      << "\nub=" << p.ub().transpose().format(f) << "\nx=" << s.x().transpose().format(f);
  return out.str();
}

bool documented(QpStatus s) {
  switch (s) {
    case QpStatus::solved:
    case QpStatus::solved_inaccurate:
    case QpStatus::infeasible:
    case QpStatus::iteration_limit:
    case QpStatus::numerical_error:
    case QpStatus::invalid_problem:
      return true;
    case QpStatus::not_run:
      return false;
  }
  return false;
}

double finite_max_abs(const Eigen::Ref<const Eigen::VectorXd>& v) {
  double r = 0.0;
  for (int i = 0; i < v.size(); ++i)
    if (std::isfinite(v(i)))
      r = std::max(r, std::abs(v(i)));
  return r;
}

}  // namespace

int qp_solver_one_input(const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  const int n = in.range(1, kMaxVariables);
  const int m = in.range(0, kMaxRows);
  const std::uint8_t mode = in.byte();
  const bool raw_hessian = (mode & 1u) != 0;  // else H = B'B + d I (PSD)
  const bool use_warm_start = (mode & 2u) != 0;
  const bool feasible_rows = (mode & 4u) != 0;   // rows around a point of the box
  const bool few_iterations = (mode & 8u) != 0;  // exercise the iteration cap
  const bool zero_regularization = (mode & 16u) != 0;

  static std::unique_ptr<QpBackend> backend = make_backend("active_set");
  QpOptions options;
  if (few_iterations)
    options.max_iterations = in.range(1, 8);
  backend->setup(QpDims{kMaxVariables, kMaxRows}, options);

  QpProblem p(QpDims{n, m});
  if (raw_hessian) {
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j)
        p.H()(i, j) = p.H()(j, i) = in.number();
  } else {
    Eigen::MatrixXd B(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        B(i, j) = in.number();
    p.H() = B.transpose() * B;
    p.H() = 0.5 * (p.H() + p.H().transpose()).eval();  // exactly symmetric
    if (!zero_regularization)
      p.H().diagonal().array() += std::abs(in.number());
  }
  for (int j = 0; j < n; ++j)
    p.g()(j) = in.number();
  for (int j = 0; j < n; ++j) {
    p.lb()(j) = in.number();
    p.ub()(j) = (in.byte() & 1u) ? p.lb()(j) + std::abs(in.number()) : in.number();
  }
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      p.C()(i, j) = in.number();
  bool constructed_feasible = false;
  if (feasible_rows && !find_defect(p)) {
    // A point of the box (finite), and every row's band contains its value there.
    Eigen::VectorXd x0(n);
    for (int j = 0; j < n; ++j) {
      const double lo = std::isfinite(p.lb()(j)) ? p.lb()(j) : std::min(-1.0, p.ub()(j));
      const double hi = std::isfinite(p.ub()(j)) ? p.ub()(j) : std::max(1.0, lo);
      const double t = static_cast<double>(in.byte()) / 255.0;
      x0(j) = std::clamp(lo + t * (hi - lo), lo, hi);
    }
    const Eigen::VectorXd v = p.C() * x0;
    constructed_feasible = v.allFinite();
    for (int i = 0; i < m; ++i) {
      const int kind = in.range(0, 3);
      const double below = std::abs(in.number());
      const double above = std::abs(in.number());
      p.lbC()(i) = kind == 1 ? -std::numeric_limits<double>::infinity() : v(i) - below;
      p.ubC()(i) = kind == 2 ? std::numeric_limits<double>::infinity()
                             : (kind == 3 ? p.lbC()(i) : v(i) + above);
      if (kind == 3)
        p.lbC()(i) = p.ubC()(i) = v(i);
    }
  } else {
    for (int i = 0; i < m; ++i) {
      p.lbC()(i) = in.number();
      p.ubC()(i) = (in.byte() & 1u) ? p.lbC()(i) + std::abs(in.number()) : in.number();
    }
  }

  ActiveSet warm(QpDims{n, m});
  if (use_warm_start) {
    for (int i = 0; i < m; ++i)
      warm.set_row(i, static_cast<ActiveSide>(in.range(0, 3)));
    for (int j = 0; j < n; ++j)
      warm.set_bound(j, static_cast<ActiveSide>(in.range(0, 3)));
  }

  QpSolution s(QpDims{kMaxVariables, kMaxRows});
  s.resize(p.dims());
  const QpStatus status = backend->solve(p, s, use_warm_start ? &warm : nullptr);

  check(status == s.status, "returned status differs from solution.status\n" + describe(p, s));
  check(documented(status), "undocumented status\n" + describe(p, s));
  check(s.x().size() == n, "x has the wrong size\n" + describe(p, s));
  check(s.x().allFinite(), "non-finite x\n" + describe(p, s));

  const ProblemDefect defect = find_defect(p);
  if (defect) {
    check(status == QpStatus::invalid_problem,
          "a defective problem was not rejected (" + defect.describe(p) + ")\n" + describe(p, s));
    check(s.x().isZero(0.0), "invalid_problem with x != 0\n" + describe(p, s));
    return 0;
  }
  if (status == QpStatus::invalid_problem) {
    // Documented: a solve that fails on a problem with an entry outside the supported range
    // (qp_check.hpp) names that entry instead.
    const ProblemDefect range = find_range_defect(p);
    check(range && s.defect.kind == range.kind && s.defect.row == range.row &&
              s.defect.col == range.col,
          "a valid problem was rejected\n" + describe(p, s));
    check(s.x().isZero(0.0), "invalid_problem with x != 0\n" + describe(p, s));
    return 0;
  }

  // Bounds on x hold for every status of a valid problem (documented projection).
  for (int j = 0; j < n; ++j) {
    const double slack = 1e-9 * (1.0 + std::abs(s.x()(j)));
    check(s.x()(j) >= p.lb()(j) - slack && s.x()(j) <= p.ub()(j) + slack,
          "x outside [lb, ub]\n" + describe(p, s));
  }
  if (m == 0 || constructed_feasible) {
    check(status != QpStatus::infeasible,
          "a feasible problem was reported infeasible\n" + describe(p, s));
  }
  if (is_usable(status)) {
    const KktResiduals r = kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers());
    const double xmax = finite_max_abs(s.x());
    const double ymax =
        std::max(finite_max_abs(s.row_multipliers()), finite_max_abs(s.bound_multipliers()));
    const double factor = status == QpStatus::solved ? 1e-6 : 1e-3;
    const double magnitude = r.scale * (1.0 + xmax + ymax);
    check(std::isfinite(r.worst()),
          "non-finite KKT residuals of a usable solution\n" + describe(p, s));
    std::ostringstream res;
    res << "stationarity " << r.stationarity << " primal " << r.primal << " dual " << r.dual
        << " complementarity " << r.complementarity << " magnitude " << magnitude;
    check(r.stationarity <= factor * magnitude,
          "stationarity residual too large: " + res.str() + "\n" + describe(p, s));
    check(r.primal <= factor * r.scale * (1.0 + xmax),
          "primal residual too large: " + res.str() + "\n" + describe(p, s));
    check(r.dual <= factor * magnitude,
          "wrong-sign multiplier: " + res.str() + "\n" + describe(p, s));
    check(r.complementarity <= factor * magnitude * (1.0 + ymax),
          "complementarity residual too large: " + res.str() + "\n" + describe(p, s));
  }
  return 0;
}

}  // namespace hitask::fuzz
