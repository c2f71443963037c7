// Copyright (c) hitask contributors. BSD-3-Clause.
// QPs the robustness runs found that active_set did not solve although they are well posed
// (docs/robustness.md, findings). A test is disabled while its finding is open.
#include <gtest/gtest.h>

#include <limits>

#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"

namespace hitask {
namespace {

// Level 0 (the force band) of the Table II stack, soak seed 7, cycle 8300: one soft row over 7
// joints and its slack, H = diag(rho I, 1), joint 6's box [0, v_max]. Strongly convex and
// feasible (any x with the slack large enough); active_set reports numerical_error.
QpProblem soak_level0_problem() {
  const double inf = std::numeric_limits<double>::infinity();
  const double v = 0.3490658503988659;
  QpProblem p(QpDims{8, 1});
  p.H().setZero();
  p.H().diagonal() << 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 1.0;
  p.g().setZero();
  p.C() << 22.567824155386518, -433.23631631792523, -2.735661545791146, -615.30269546200907,
      -2.7357478129943047, -170.48240752725539, 12.293645716752621, -1.0;
  p.lbC() << 650.24529149300815;
  p.ubC() << 1311.7999621703993;
  p.lb() << -v, -v, -v, -v, -v, 0.0, -v, -inf;
  p.ub() << v, v, v, v, v, v, v, inf;
  return p;
}

// The same level at soak seed 7, cycle 9175: the worst of the 170 such QPs of that run (20,000
// cycles) that ended above a scaled KKT residual of 1e-8. Full working set (the row and 7
// joint bounds); multipliers ~3e5 in u-space left x with ~5e-9 of rounding, the slack (= the
// row multiplier) off by 1.9e-5 and complementarity at 1e-2 (scaled 6.3e-6).
QpProblem soak_level0_worst_problem() {
  QpProblem p = soak_level0_problem();
  const double v = 0.3490658503988659;
  p.C() << -74.71162436936538, 434.2141944638605, -2.6149187212013203, 1004.9674097954359,
      -2.6147943528485484, 585.9837724859652, -85.8400027756943, -1.0;
  p.lbC() << 1274.590058263459;
  p.ubC() << 1528.5392612399912;
  p.lb()(5) = -v;
  return p;
}

void expect_solved(const QpProblem& p) {
  ASSERT_FALSE(find_defect(p));
  auto backend = make_backend("active_set");
  backend->setup(p.dims(), QpOptions{});
  QpSolution s(p.dims());
  const QpStatus status = backend->solve(p, s);
  EXPECT_EQ(status, QpStatus::solved) << to_string(status);
  const KktResiduals r = kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers());
  EXPECT_LE(r.scaled(), 1e-8) << "primal " << r.primal << " stationarity " << r.stationarity
                              << " complementarity " << r.complementarity;
}

TEST(SolverRegression, SoakLevel0ForceBandQpIsSolved) {
  expect_solved(soak_level0_problem());
  expect_solved(soak_level0_worst_problem());
}

TEST(SolverRegression, SoakLevel0ForceBandQpReportsADocumentedStatus) {
  // Whatever the status today, x is finite and inside the box (what the resolver relies on).
  const QpProblem p = soak_level0_problem();
  auto backend = make_backend("active_set");
  backend->setup(p.dims(), QpOptions{});
  QpSolution s(p.dims());
  const QpStatus status = backend->solve(p, s);
  EXPECT_NE(status, QpStatus::invalid_problem);
  EXPECT_TRUE(s.x().allFinite());
  EXPECT_TRUE((s.x().array() >= p.lb().array() - 1e-9).all() &&
              (s.x().array() <= p.ub().array() + 1e-9).all())
      << to_string(status) << " x = " << s.x().transpose();
}

}  // namespace
}  // namespace hitask
