// Degenerate problems: many constraints through the optimum, duplicated and scaled rows, zero
// multipliers, integer data (exact ties in every ratio test) and wrong warm starts.
//
// We searched for a problem that cycles (or hits the cap) with ActiveSetSettings::anti_cycling off:
// over 8e5 randomized degenerate problems of this kind (n = 2..8, m up to 4n) none did; the dual
// method's dual objective rises with every addition, which leaves only chains of zero-length
// steps to cycle on, and none was found. So this file cannot show the rule preventing a cycle;
// it checks that the rule (Bland's smallest-index choice after a zero-length step) keeps every
// answer correct and the iteration count small on exactly the problems where ties occur.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/active_set_solver.hpp"

namespace hitask::test {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Degenerate {
  QpProblem problem;
  ActiveSet warm;
  bool use_warm = false;
  double objective = 0.0;
};

// Integer rows in {-1, 0, 1} all passing through an integer x*; a random third of them (and of
// the bounds) carry positive multipliers, the rest are active with multiplier zero.
Degenerate make_degenerate(std::mt19937& rng) {
  std::uniform_int_distribution<int> unit(-1, 1);
  const int n = 2 + static_cast<int>(rng() % 7);
  const int m = n + static_cast<int>(rng() % static_cast<unsigned>(3 * n + 1));
  Degenerate d;
  QpProblem& p = d.problem;
  p.reserve({n, m});
  p.H().setIdentity();
  if (rng() % 2 == 0) {
    for (int j = 0; j < n; ++j)
      p.H()(j, j) = 1.0 + static_cast<double>(rng() % 3);
  }
  Eigen::VectorXd xs(n);
  for (int j = 0; j < n; ++j)
    xs(j) = unit(rng);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j)
      p.C()(i, j) = unit(rng);
    if (i > 0 && rng() % 4 == 0)
      p.C().row(i) = p.C().row(i - 1) * (1.0 + (rng() % 2));
  }
  const Eigen::VectorXd cx = p.C() * xs;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < m; ++i) {
    p.ubC()(i) = cx(i);
    p.lbC()(i) = rng() % 3 == 0 ? cx(i) - 1.0 : -kInf;
    if (rng() % 3 == 0)
      y(i) = 1.0 + (rng() % 2);
  }
  for (int j = 0; j < n; ++j) {
    if (rng() % 3 == 0) {
      p.ub()(j) = xs(j);
      p.lb()(j) = xs(j) - 1.0;
      if (rng() % 2 == 0)
        z(j) = 1.0;
    }
  }
  p.g() = -(p.H() * xs + p.C().transpose() * y + z);
  d.objective = p.objective(xs);
  d.warm.reserve(p.dims());
  d.use_warm = rng() % 2 == 0;
  for (int i = 0; i < m; ++i)
    d.warm.set_row(i, ActiveSide(rng() % 4));
  for (int j = 0; j < n; ++j)
    d.warm.set_bound(j, ActiveSide(rng() % 4));
  return d;
}

TEST(ActiveSetCycling, DegenerateProblemsSolveWithAndWithoutTheRule) {
  std::mt19937 rng(2024);
  ActiveSetSettings without_rule;
  without_rule.anti_cycling = false;
  const QpDims cap{8, 32};
  ActiveSetSolver guarded;
  ActiveSetSolver plain(without_rule);
  guarded.setup(cap, QpOptions{});
  plain.setup(cap, QpOptions{});
  QpSolution a(cap);
  QpSolution b(cap);
  for (int trial = 0; trial < 2000; ++trial) {
    const Degenerate d = make_degenerate(rng);
    const QpProblem& p = d.problem;
    const ActiveSet* warm = d.use_warm ? &d.warm : nullptr;
    SCOPED_TRACE(trial);
    ASSERT_EQ(guarded.solve(p, a, warm), QpStatus::solved);
    ASSERT_EQ(plain.solve(p, b, warm), QpStatus::solved);
    EXPECT_LE(kkt_residuals(p, a.x(), a.row_multipliers(), a.bound_multipliers()).scaled(), 1e-8);
    EXPECT_NEAR(a.objective, d.objective, 1e-8 * (1.0 + std::abs(d.objective)));
    EXPECT_NEAR(b.objective, d.objective, 1e-8 * (1.0 + std::abs(d.objective)));
    // Far below the cap: a few passes over the constraints at most.
    EXPECT_LE(a.iterations, 3 * (p.rows() + p.variables()));
  }
}

}  // namespace
}  // namespace hitask::test
