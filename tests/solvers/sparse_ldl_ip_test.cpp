// The sparse_ldl_ip backend (multiplier signs: qp_catalogue_test.cpp): agreement with the known
// optimum and with active_set, large sparse workcell levels (up to 2000 variables, singular H,
// rank-deficient rows), the polish, infeasible problems, no allocation after the first solve of
// a sparsity pattern, a change of pattern, invalid input, the sparse form against the dense
// one, and the libraries it links. Skipped when the build has no SuiteSparse
// (HITASK_WITH_SUITESPARSE=OFF).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "hitask/core/error.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/solvers/sparse_ldl_ip_solver.hpp"
#include "qp_catalogue.hpp"
#include "qp_workcell.hpp"

namespace hitask::test {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class SparseLdlIp : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!SparseLdlIpSolver::available())
      GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
    solver_ = std::make_unique<SparseLdlIpSolver>();
    solver_->setup(capacity_, QpOptions{});
  }
  QpDims capacity_{40, 40};
  std::unique_ptr<SparseLdlIpSolver> solver_;
};

double kkt(const QpProblem& p, const QpSolution& s) {
  return kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers()).scaled();
}

bool in_box(const QpProblem& p, const QpSolution& s) {
  return s.x().allFinite() && (s.x().array() >= p.lb().array()).all() &&
         (s.x().array() <= p.ub().array()).all();
}

TEST_F(SparseLdlIp, IsRegisteredUnderItsName) {
  const std::unique_ptr<QpBackend> backend = make_backend("sparse_ldl_ip");
  EXPECT_EQ(backend->name(), "sparse_ldl_ip");
  const std::unique_ptr<QpBackend> fresh = solver_->fresh_instance();
  ASSERT_NE(fresh, nullptr);
  EXPECT_EQ(fresh->name(), "sparse_ldl_ip");
  EXPECT_EQ(fresh->capacity(), QpDims{});  // not set up
}

TEST_F(SparseLdlIp, AgreesWithKnownOptimumOnAnchorAndPaperShapes) {
  for (const CatalogueProblem& c :
       {anchor_problem(7), paper_level(7, 6, 3, 0.01, false, 11),
        paper_level(7, 3, 6, 0.01, true, 12), paper_level(7, 4, 3, 0.0, true, 21),
        joint_task_level(7, 4, 3, 0.0, 22)}) {
    SCOPED_TRACE(c.name);
    QpSolution s(capacity_);
    ASSERT_EQ(solver_->solve(c.problem, s), QpStatus::solved);
    EXPECT_NEAR(s.objective, c.objective, 1e-8 * (1.0 + std::abs(c.objective)));
    EXPECT_LE(kkt(c.problem, s), 1e-9);
    // The polished answer lies on its active constraints: x to rounding where it is unique.
    EXPECT_TRUE(solver_->statistics().polished);
    if (c.unique) {
      EXPECT_LE((s.x() - c.x_star).lpNorm<Eigen::Infinity>(), 1e-10);
    }
  }
}

TEST_F(SparseLdlIp, FrozenBandsOverJointsPinnedToTheirBoundsAreSolved) {
  // A lower level of the cascade: w = [qd; s], H = diag(0.01 I, I), task rows qd_j - s_j = b_j,
  // the levels above frozen as bands two tolerances wide over the joints, one wide row with
  // entries of 1e2, and every joint at a velocity bound at the optimum. The barrier pins the
  // joints, the bands' Schur complement becomes tiny: with too much regularization iterative
  // refinement stalls and the rows stay violated by ~1e-7.
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    std::mt19937 rnd(seed);
    std::normal_distribution<double> normal;
    const int joints = 7;
    const int bands = 6;
    const int n = 2 * joints;
    const int m = joints + bands + 1;
    QpProblem p(QpDims{n, m});
    p.H().setZero();
    Eigen::VectorXd x(n);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
    const double limit = 0.0349;
    for (int j = 0; j < joints; ++j) {
      p.H()(j, j) = 0.01;
      p.H()(joints + j, joints + j) = 1.0;
      const bool upper = normal(rnd) > 0.0;
      x(j) = upper ? limit : -limit;
      z(j) = (upper ? 1.0 : -1.0) * (0.1 + std::abs(normal(rnd)));
      p.lb()(j) = -limit;
      p.ub()(j) = limit;
      p.lb()(joints + j) = -kInf;
      p.ub()(joints + j) = kInf;
      x(joints + j) = 0.1 * normal(rnd);
      p.C()(j, j) = 1.0;
      p.C()(j, joints + j) = -1.0;
      y(j) = -x(joints + j);  // stationarity of the slack: s_j - y_j = 0
    }
    for (int i = joints; i < joints + bands; ++i) {
      for (int j = 0; j < joints; ++j)
        p.C()(i, j) = normal(rnd) * 0.5;
    }
    for (int j = 0; j < joints; ++j)
      p.C()(m - 1, j) = 300.0 * normal(rnd);
    const Eigen::VectorXd cx = p.C() * x;
    for (int i = 0; i < joints; ++i) {
      p.lbC()(i) = cx(i);
      p.ubC()(i) = cx(i);
    }
    for (int i = joints; i < joints + bands; ++i) {
      p.lbC()(i) = cx(i) - 1e-9;
      p.ubC()(i) = cx(i) + 1e-9;
    }
    p.lbC()(m - 1) = cx(m - 1) - 100.0;
    p.ubC()(m - 1) = cx(m - 1) + 400.0;
    p.g() = -(p.H() * x + p.C().transpose() * y + z);
    QpSolution s(capacity_);
    ASSERT_EQ(solver_->solve(p, s), QpStatus::solved) << "seed " << seed;
    EXPECT_LE(kkt(p, s), 1e-9) << "seed " << seed;
    EXPECT_NEAR(s.objective, p.objective(x), 1e-8 * (1.0 + std::abs(p.objective(x))));
    const std::unique_ptr<QpBackend> dense = make_backend("active_set");
    dense->setup(capacity_, QpOptions{});
    QpSolution d(capacity_);
    ASSERT_EQ(dense->solve(p, d), QpStatus::solved);
    EXPECT_NEAR(s.objective, d.objective, 1e-8 * (1.0 + std::abs(d.objective)));
  }
}

TEST_F(SparseLdlIp, CascadeLevelWithFrozenBandsOverPinnedJointsIsSolved) {
  // Level 4 of the Table II stack (scenarios/table2_point_to_point.yaml) at its first cycle, as
  // recorded by `hitask run --record-qps`: w = [qd; s] (7 + 7), g = 0, the task rows
  // qd_j - s_j = b_j, the levels above frozen as bands 2e-9 wide over the joints, one wide row
  // with entries of 1e2 (scale 705), every joint at a velocity bound. With a regularization of
  // 1e-9 (times the scale) iterative refinement stalled there and the rows stayed violated by
  // 9e-8: numerical_error.
  const int n = 14;
  const int m = 14;
  const double h[n] = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  const double c[m][n] = {
      {1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0},
      {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0},
      {0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0},
      {0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0},
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0},
      {-0.4758106676794639, -0.03233400470355636, -0.2810759171140966, -0.1494737863652611,
       -0.05182811590231664, 0.05515432893255072, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {0.47581066767946395, -0.032334004703556414, 0.28107591711409663, -0.149473786365261,
       0.05182811590231663, 0.05515432893255071, -0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {-1.0565119172400194e-16, 0.6728978993540955, 8.326672684688674e-17, -0.36648012210650427,
       0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {0.0, 0.7071067811865475, 0.5416752204197021, -0.7071067811865475, 0.6644630243886747,
       0.7071067811865475, 8.326672684688674e-17, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {2.220446049250313e-16, -0.7071067811865476, 0.5416752204197017, 0.7071067811865476,
       0.6644630243886748, -0.7071067811865476, 8.326672684688674e-17, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
       0.0},
      {1.0, -6.503535905665379e-17, 0.6427876096865393, 6.503535905665379e-17, -0.3420201433256687,
       -6.50353590566538e-17, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {-206.01979976460555, -383.61430388237164, -8.261828113694957, -704.355753415236,
       6.734961846277598, -320.74071724118176, -213.6336794917258, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
       0.0},
  };
  const double lbc[m] = {-0.23561944901923448,
                         0.2617993877991494,
                         0.0,
                         -0.31415926535897926,
                         0.0,
                         0.36651914291880916,
                         0.0,
                         0.029032229194341286,
                         -0.020190151669121057,
                         -0.010695999525785696,
                         -0.020396671682720593,
                         0.028968694296816817,
                         -0.03437623078197392,
                         64.34543629275058};
  const double ubc[m] = {-0.23561944901923448,
                         0.2617993877991494,
                         0.0,
                         -0.31415926535897926,
                         0.0,
                         0.36651914291880916,
                         0.0,
                         0.029032231194341285,
                         -0.020190149669121058,
                         -0.010695997525785697,
                         -0.020396668692762715,
                         0.028968697286780976,
                         -0.034376227600667546,
                         564.3454390330512};
  const double lb[n] = {-0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -kInf,
                        -kInf,
                        -kInf,
                        -kInf,
                        -kInf,
                        -kInf,
                        -kInf};
  const double ub[n] = {0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        kInf,
                        kInf,
                        kInf,
                        kInf,
                        kInf,
                        kInf,
                        kInf};
  QpProblem p(QpDims{n, m});
  p.H().setZero();
  p.g().setZero();
  for (int j = 0; j < n; ++j) {
    p.H()(j, j) = h[j];
    p.lb()(j) = lb[j];
    p.ub()(j) = ub[j];
  }
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j)
      p.C()(i, j) = c[i][j];
    p.lbC()(i) = lbc[i];
    p.ubC()(i) = ubc[i];
  }
  QpSolution s(capacity_);
  ASSERT_EQ(solver_->solve(p, s), QpStatus::solved);
  EXPECT_LE(kkt(p, s), 1e-9);
  const std::unique_ptr<QpBackend> dense = make_backend("active_set");
  dense->setup(capacity_, QpOptions{});
  QpSolution d(capacity_);
  ASSERT_EQ(dense->solve(p, d), QpStatus::solved);
  EXPECT_NEAR(s.objective, d.objective, 1e-8 * (1.0 + std::abs(d.objective)));
}

TEST_F(SparseLdlIp, CascadeLevelWithLargeMultipliersOnFrozenBandsIsUsable) {
  // Level 3 of the Table III stack (scenarios/table3_cup_holding.yaml started from the Table II
  // pose) at its first cycle, recorded by `hitask run --record-qps`: frozen bands 2e-9 wide
  // carry multipliers of 5e3, the slacks run into the rounding of their bounds. It ended
  // numerical_error (a division by a slack of zero); now the last finite iterate is judged:
  // usable, with the objective of active_set.
  const int n = 14;
  const int m = 13;
  const double h[n] = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  const double g[n] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const double c[m][n] = {
      {200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {0.0, 200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {0.0, 0.0, 200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0},
      {0.0, 0.0, 0.0, 200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0},
      {0.0, 0.0, 0.0, 0.0, 200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0},
      {0.0, 0.0, 0.0, 0.0, 0.0, 200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0},
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0},
      {-0.4758106676794639, -0.03233400470355636, -0.2810759171140966, -0.1494737863652611,
       -0.05182811590231664, 0.05515432893255072, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {0.47581066767946395, -0.032334004703556414, 0.28107591711409663, -0.149473786365261,
       0.05182811590231663, 0.05515432893255071, -0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {-1.0565119172400194e-16, 0.6728978993540955, 8.326672684688674e-17, -0.36648012210650427,
       0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {0.0, 0.7071067811865475, 0.5416752204197021, -0.7071067811865475, 0.6644630243886747,
       0.7071067811865475, 8.326672684688674e-17, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {2.220446049250313e-16, -0.7071067811865476, 0.5416752204197017, 0.7071067811865476,
       0.6644630243886748, -0.7071067811865476, 8.326672684688674e-17, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
       0.0},
      {1.0, -6.503535905665379e-17, 0.6427876096865393, 6.503535905665379e-17, -0.3420201433256687,
       -6.50353590566538e-17, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
  };
  const double lbc[m] = {0.0,
                         0.0,
                         0.0,
                         0.0,
                         0.0,
                         0.0,
                         0.0,
                         -0.8274320030374844,
                         -0.8274320030374843,
                         0.02348856752095894,
                         -1.4949659378047637e-09,
                         -2.989814974025755e-09,
                         -1.5906456832390574e-09};
  const double ubc[m] = {0.0,
                         0.0,
                         0.0,
                         0.0,
                         0.0,
                         0.0,
                         0.0,
                         0.07256799696251554,
                         0.0725679969625157,
                         0.9234885685203704,
                         2.989814974025755e-09,
                         1.494965937804764e-09,
                         1.5906456832390568e-09};
  const double lb[n] = {-0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -0.03490658503988659,
                        -kInf,
                        -kInf,
                        -kInf,
                        -kInf,
                        -kInf,
                        -kInf,
                        -kInf};
  const double ub[n] = {0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        0.03490658503988659,
                        kInf,
                        kInf,
                        kInf,
                        kInf,
                        kInf,
                        kInf,
                        kInf};
  QpProblem p(QpDims{n, m});
  p.H().setZero();
  for (int j = 0; j < n; ++j) {
    p.H()(j, j) = h[j];
    p.g()(j) = g[j];
    p.lb()(j) = lb[j];
    p.ub()(j) = ub[j];
  }
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j)
      p.C()(i, j) = c[i][j];
    p.lbC()(i) = lbc[i];
    p.ubC()(i) = ubc[i];
  }
  QpSolution s(capacity_);
  ASSERT_TRUE(is_usable(solver_->solve(p, s))) << to_string(s.status);
  const KktResiduals r = kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers());
  EXPECT_LE(r.primal, 1e-9);
  EXPECT_LE(r.stationarity, 1e-9);
  EXPECT_LE(r.scaled(), 1e-6);  // complementarity: |y| 5e3 times the rounding of the bands
  const std::unique_ptr<QpBackend> dense = make_backend("active_set");
  dense->setup(capacity_, QpOptions{});
  QpSolution d(capacity_);
  ASSERT_EQ(dense->solve(p, d), QpStatus::solved);
  // Within the bands' rounding the objective moves by |y| (5e3) times 1e-9.
  EXPECT_NEAR(s.objective, d.objective, 1e-7 * (1.0 + std::abs(d.objective)));
}

TEST_F(SparseLdlIp, InfeasibleProblemsAreReportedInfeasible) {
  int infeasible = 0;
  int cases = 0;
  for (int kind = 0; kind < 4; ++kind) {
    for (int n : {2, 7, 20}) {
      const CatalogueProblem c = infeasible_problem(n, kind, 500 + 10 * kind + n);
      SCOPED_TRACE(c.name);
      QpSolution s(capacity_);
      const QpStatus status = solver_->solve(c.problem, s);
      // Never usable; at worst numerical_error; the point stays in the box.
      EXPECT_TRUE(status == QpStatus::infeasible || status == QpStatus::numerical_error)
          << to_string(status);
      EXPECT_TRUE(in_box(c.problem, s));
      infeasible += status == QpStatus::infeasible ? 1 : 0;
      ++cases;
    }
  }
  EXPECT_EQ(infeasible, cases);  // every one by a certificate, on these
}

TEST_F(SparseLdlIp, FeasibleProblemsAreNeverReportedInfeasible) {
  // Thin feasible sets, redundant rows and fixed variables: solved, never "infeasible".
  int solved = 0;
  int total = 0;
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    RandomQpSpec spec;
    spec.variables = 5 + static_cast<int>(seed % 20);
    spec.rows = 3 + static_cast<int>((seed * 7) % 30);
    spec.condition = seed % 3 == 0 ? 1e4 : 10.0;
    spec.seed = 900 + seed;
    const CatalogueProblem c = random_known_optimum(spec);
    QpSolution s(capacity_);
    const QpStatus status = solver_->solve(c.problem, s);
    EXPECT_NE(status, QpStatus::infeasible) << c.name;
    solved += status == QpStatus::solved ? 1 : 0;
    ++total;
    // A band of width 1e-7 around the optimum's active rows: still feasible.
    QpProblem thin = c.problem;
    const Eigen::VectorXd cx = c.problem.C() * c.x_star;
    for (int i = 0; i < thin.rows(); ++i) {
      if (std::isfinite(thin.lbC()(i)) && std::isfinite(thin.ubC()(i)) &&
          thin.lbC()(i) == thin.ubC()(i))
        continue;
      thin.lbC()(i) = std::max(thin.lbC()(i), cx(i) - 1e-7);
      thin.ubC()(i) = std::min(thin.ubC()(i), cx(i) + 1e-7);
    }
    EXPECT_NE(solver_->solve(thin, s), QpStatus::infeasible) << c.name << " (thin)";
  }
  EXPECT_EQ(solved, total);
}

TEST_F(SparseLdlIp, InvalidInputIsReportedNotThrown) {
  QpProblem p(QpDims{2, 1});
  p.H().setIdentity();
  p.g()(0) = std::numeric_limits<double>::quiet_NaN();
  QpSolution s(capacity_);
  EXPECT_EQ(solver_->solve(p, s), QpStatus::invalid_problem);
  EXPECT_EQ(s.defect.kind, DefectKind::nonfinite_g);
  EXPECT_TRUE(s.x().allFinite());
  QpProblem big(QpDims{41, 0});
  EXPECT_EQ(solver_->solve(big, s), QpStatus::invalid_problem);
  SparseLdlIpSolver not_set_up;
  EXPECT_EQ(not_set_up.solve(p, s), QpStatus::numerical_error);
}

// Two variables, both fixed (lb = ub), one row that holds at the fixed point.
QpProblem all_fixed_problem() {
  QpProblem p(QpDims{2, 1});
  p.H().setIdentity();
  p.g() << 1, 2;
  p.lb() << 0.5, -0.5;
  p.ub() << 0.5, -0.5;
  p.C() << 1, 1;
  p.lbC() << -1;
  p.ubC() << 1;
  return p;
}

TEST_F(SparseLdlIp, AllVariablesFixedEmptyAndFreeRows) {
  QpProblem p = all_fixed_problem();
  QpSolution s(capacity_);
  ASSERT_EQ(solver_->solve(p, s), QpStatus::solved);
  EXPECT_LE(kkt(p, s), 1e-12);
  QpProblem empty(QpDims{0, 0});
  EXPECT_EQ(solver_->solve(empty, s), QpStatus::solved);
  // One fixed variable among free ones, a row without bounds, an LP-like zero H.
  QpProblem q(QpDims{3, 2});
  q.H().setZero();
  q.g() << 1, -1, 0.5;
  q.C() << 1, 1, 1, 1, -1, 0;
  q.lbC() << -kInf, -kInf;
  q.ubC() << 2, kInf;
  q.lb() << 0, 0, 0.25;
  q.ub() << 1, 1, 0.25;
  ASSERT_EQ(solver_->solve(q, s), QpStatus::solved);
  EXPECT_LE(kkt(q, s), 1e-9);
  EXPECT_NEAR(s.x()(0), 0.0, 1e-8);
  EXPECT_NEAR(s.x()(1), 1.0, 1e-8);
  EXPECT_DOUBLE_EQ(s.x()(2), 0.25);
  EXPECT_EQ(s.row_multipliers()(1), 0.0);
  EXPECT_NEAR(s.objective, -1.0 + 0.125, 1e-8);
}

TEST_F(SparseLdlIp, SettingsOutOfRangeNameTheField) {
  SparseLdlIpSettings bad;
  bad.step_to_boundary = 1.0;
  try {
    SparseLdlIpSolver solver(bad);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("step_to_boundary"), std::string::npos) << e.what();
  }
  SparseLdlIpSettings bad2;
  bad2.refinement_steps = -1;
  EXPECT_THROW(bad2.validate(), InvalidArgument);
  SparseLdlIpSettings bad3;
  bad3.polish_passes = -1;
  try {
    bad3.validate();
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("polish_passes"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(SparseLdlIpSettings{}.validate());
}

// Without the polish the answer is the interior point's, a distance of about sqrt(mu) from
// the vertex; with it, the vertex to rounding.
TEST_F(SparseLdlIp, PolishPutsTheAnswerOnItsActiveConstraints) {
  const CatalogueProblem c = paper_level(7, 6, 3, 0.01, false, 11);
  ASSERT_TRUE(c.unique);
  SparseLdlIpSettings off;
  off.polish_passes = 0;
  SparseLdlIpSolver plain(off);
  plain.setup(capacity_, QpOptions{});
  QpSolution a(capacity_);
  QpSolution b(capacity_);
  ASSERT_EQ(plain.solve(c.problem, a), QpStatus::solved);
  ASSERT_EQ(solver_->solve(c.problem, b), QpStatus::solved);
  EXPECT_FALSE(plain.statistics().polished);
  EXPECT_TRUE(solver_->statistics().polished);
  EXPECT_EQ(plain.statistics().factorizations + 1, solver_->statistics().factorizations)
      << "the right guess settles in one pass";
  const double before = (a.x() - c.x_star).lpNorm<Eigen::Infinity>();
  const double after = (b.x() - c.x_star).lpNorm<Eigen::Infinity>();
  EXPECT_LE(after, 1e-13);
  EXPECT_LT(after, 1e-3 * before);
  EXPECT_LE(kkt(c.problem, b), kkt(c.problem, a));
}

TEST_F(SparseLdlIp, IterationCapIsHonoured) {
  const CatalogueProblem c = anchor_problem(3);
  SparseLdlIpSolver solver;
  QpOptions options;
  options.max_iterations = 2;
  solver.setup(c.problem.dims(), options);
  QpSolution s(c.problem.dims());
  EXPECT_EQ(solver.solve(c.problem, s), QpStatus::iteration_limit);
  EXPECT_EQ(s.iterations, 2);
  EXPECT_TRUE(in_box(c.problem, s));
}

// --- large sparse workcell levels ---------------------------------------------------------

struct WorkcellCase {
  WorkcellSpec spec;
  bool compare_with_active_set;
};

// Workcell levels of 208 to 2002 variables: three of 16 arms (one with singular arms, one with
// rho = 0), then 23, 60 and 154 arms; the dense active set is fast enough below 300 variables.
std::vector<WorkcellCase> workcell_cases() {
  std::vector<WorkcellCase> cases;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    WorkcellSpec spec;
    spec.arms = 16;
    spec.seed = seed;
    spec.singular_arms = seed == 2;
    spec.rho = seed == 3 ? 0.0 : 0.01;
    cases.push_back({spec, true});
  }
  const auto add = [&cases](int arms, bool singular, int duplicates, std::uint32_t seed,
                            bool compare) {
    WorkcellSpec spec;
    spec.arms = arms;
    spec.singular_arms = singular;
    spec.duplicates = duplicates;
    spec.seed = seed;
    cases.push_back({spec, compare});
  };
  add(23, false, 6, 7, true);     // 299 variables
  add(60, true, 10, 8, false);    // 780 variables
  add(154, false, 20, 9, false);  // 2002 variables, 1535 + 20 rows
  return cases;
}

TEST(SparseLdlIpWorkcell, LargeSparseLevelsMeetKktAndAgreeWithActiveSet) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  const std::vector<WorkcellCase> cases = workcell_cases();
  for (const WorkcellCase& wc : cases) {
    const CatalogueProblem c = workcell_level(wc.spec);
    SCOPED_TRACE(c.name);
    SparseLdlIpSolver solver;
    solver.setup(c.problem.dims(), QpOptions{});
    QpSolution s(c.problem.dims());
    const auto start = std::chrono::steady_clock::now();
    ASSERT_EQ(solver.solve(c.problem, s), QpStatus::solved) << s.iterations;
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %d iterations, %.1f ms, KKT nnz %d, L nnz %d\n", c.name.c_str(), s.iterations,
                ms, solver.statistics().kkt_nonzeros, solver.statistics().factor_nonzeros);
    EXPECT_LE(kkt(c.problem, s), 1e-9);
    EXPECT_NEAR(s.objective, c.objective, 1e-8 * (1.0 + std::abs(c.objective)));
    // x: the levels have degenerate rows and bounds (active, multiplier 0) and rho = 0.01 on
    // the joints; the interior point approaches such a vertex only as sqrt(mu), and the polish
    // puts the answer on it.
    EXPECT_TRUE(solver.statistics().polished);
    if (c.unique) {
      EXPECT_LE((s.x() - c.x_star).lpNorm<Eigen::Infinity>(),
                1e-10 * (1.0 + c.x_star.lpNorm<Eigen::Infinity>()));
    }
    if (!wc.compare_with_active_set)
      continue;
    const std::unique_ptr<QpBackend> dense = make_backend("active_set");
    dense->setup(c.problem.dims(), QpOptions{});
    QpSolution d(c.problem.dims());
    ASSERT_EQ(dense->solve(c.problem, d), QpStatus::solved);
    EXPECT_NEAR(s.objective, d.objective, 1e-8 * (1.0 + std::abs(d.objective)));
    if (c.unique) {
      EXPECT_LE((s.x() - d.x()).lpNorm<Eigen::Infinity>(),
                1e-8 * (1.0 + d.x().lpNorm<Eigen::Infinity>()));
    }
  }
}

// --- allocation and the sparsity pattern ---------------------------------------------------

// `p` with an entry off its pattern: row 0 of arm 0 reaches the last variable, and is made free
// so that the optimum stays.
QpProblem with_a_new_entry(const QpProblem& p) {
  QpProblem q = p;
  q.C()(0, q.variables() - 1) = 0.5;
  q.lbC()(0) = -kInf;
  q.ubC()(0) = kInf;
  return q;
}

// Twenty more solves of a pattern already analysed: solved, and no allocation.
void expect_solves_allocate_nothing(SparseLdlIpSolver& solver, const QpProblem& p, QpSolution& s) {
  AllocationScope scope;
  for (int k = 0; k < 20; ++k)
    EXPECT_EQ(solver.solve(p, s), QpStatus::solved);
  EXPECT_EQ(scope.count(), 0u);
}

TEST(SparseLdlIpPattern, ThousandSolvesOfOnePatternAllocateNothingAndAChangeIsAnalysed) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  WorkcellSpec spec;
  spec.arms = 3;  // 39 variables
  spec.seed = 31;
  const CatalogueProblem base = workcell_level(spec);
  const QpDims dims = base.problem.dims();
  const QpDims cap{dims.variables + 5, dims.rows + 5};
  // Same pattern, drifting values: g, the bounds and the nonzeros of C move.
  std::vector<QpProblem> ticks;
  for (int t = 0; t < 10; ++t) {
    QpProblem& p = ticks.emplace_back(cap);
    p.resize(dims);
    p.H() = base.problem.H();
    p.g() = base.problem.g() * (1.0 + 0.01 * t);
    p.C() = base.problem.C();
    for (int j = 0; j < dims.variables; ++j) {
      for (int i = 0; i < dims.rows; ++i) {
        if (p.C()(i, j) != 0.0 && p.C()(i, j) != -1.0)
          p.C()(i, j) *= 1.0 + 0.002 * std::sin(0.7 * t + i + 3 * j);
      }
    }
    p.lbC() = base.problem.lbC();
    p.ubC() = base.problem.ubC();
    p.lb() = base.problem.lb();
    p.ub() = base.problem.ub();
  }
  SparseLdlIpSolver solver;
  solver.setup(cap, QpOptions{});
  QpSolution s(cap);
  ASSERT_EQ(solver.solve(ticks[0], s), QpStatus::solved);
  EXPECT_EQ(solver.statistics().analyses, 1);
  int solved = 0;
  int solves = 0;
  {
    AllocationScope scope;
    for (; solves < 1000; ++solves) {
      const QpProblem& p = ticks[static_cast<std::size_t>(solves) % ticks.size()];
      solved += solver.solve(p, s, solves % 2 == 0 ? &s.active : nullptr) == QpStatus::solved;
    }
    EXPECT_EQ(scope.count(), 0u) << "allocations in " << solves << " solves";
  }
  EXPECT_EQ(solved, solves);
  EXPECT_EQ(solver.statistics().analyses, 1);  // one pattern, one analysis
  EXPECT_LE(kkt(ticks[9], s), 1e-9);

  // An entry of C becomes zero: the stored pattern still holds it, no new analysis.
  QpProblem fewer = ticks[0];
  for (int i = 0; i < dims.rows; ++i) {
    if (fewer.C()(i, 1) != 0.0 && fewer.C()(i, 1) != -1.0) {
      fewer.C()(i, 1) = 0.0;
      break;
    }
  }
  {
    AllocationScope scope;
    EXPECT_NE(solver.solve(fewer, s), QpStatus::infeasible);
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_EQ(solver.statistics().analyses, 1);

  // A new nonzero outside the pattern (a row coupling the first and the last arm) and other
  // dims: analysed again, solved, and then allocation-free again.
  spec.arms = 4;
  spec.seed = 32;
  const CatalogueProblem other = workcell_level(spec);
  QpSolution t(other.problem.dims());
  SparseLdlIpSolver second;
  second.setup(other.problem.dims(), QpOptions{});
  ASSERT_EQ(second.solve(other.problem, t), QpStatus::solved);
  const QpProblem coupled = with_a_new_entry(other.problem);
  const QpStatus first_status = second.solve(coupled, t);
  EXPECT_EQ(first_status, QpStatus::solved);
  EXPECT_EQ(second.statistics().analyses, 2);
  EXPECT_LE(kkt(coupled, t), 1e-9);
  expect_solves_allocate_nothing(second, coupled, t);
  EXPECT_EQ(second.statistics().analyses, 2);
  // And back: the first pattern is a subset of the second, so no new analysis either.
  EXPECT_EQ(second.solve(other.problem, t), QpStatus::solved);
  EXPECT_EQ(second.statistics().analyses, 2);
  EXPECT_NEAR(t.objective, other.objective, 1e-8 * (1.0 + std::abs(other.objective)));
}

// --- the sparse form ---------------------------------------------------------------------

// The largest difference between two solutions' x and multipliers, relative to the first's size.
double solution_distance(const QpSolution& a, const QpSolution& b) {
  const double size = 1.0 + std::max({a.x().lpNorm<Eigen::Infinity>(),
                                      a.row_multipliers().lpNorm<Eigen::Infinity>(),
                                      a.bound_multipliers().lpNorm<Eigen::Infinity>()});
  return std::max({(a.x() - b.x()).lpNorm<Eigen::Infinity>(),
                   (a.row_multipliers() - b.row_multipliers()).lpNorm<Eigen::Infinity>(),
                   (a.bound_multipliers() - b.bound_multipliers()).lpNorm<Eigen::Infinity>()}) /
         size;
}

// A sparse problem without exact zeros on its pattern has the KKT pattern of its dense form, so
// the iteration and the polish are the dense form's; only the residuals that judge the answer
// are summed in another order. 1e-10 leaves room for a judgement that picks the other of two
// candidate answers (iterate or polish), both within the tolerances.
TEST(SparseLdlIpSparseForm, WorkcellLevelsAndRandomQpsAgreeWithTheDenseForm) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  std::vector<CatalogueProblem> cases;
  for (const WorkcellCase& wc : workcell_cases()) {
    if (wc.spec.arms <= 60)  // up to 780 variables
      cases.push_back(workcell_level(wc.spec));
  }
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    RandomQpSpec spec;
    spec.variables = 5 + static_cast<int>(seed % 20);
    spec.rows = 3 + static_cast<int>((seed * 7) % 30);
    spec.condition = seed % 3 == 0 ? 1e4 : 10.0;
    spec.seed = 900 + seed;
    cases.push_back(random_known_optimum(spec));
  }
  for (const CatalogueProblem& c : cases) {
    SCOPED_TRACE(c.name);
    const QpProblem sparse = sparse_form(c.problem);
    SparseLdlIpSolver on_dense;
    SparseLdlIpSolver on_sparse;
    on_dense.setup(c.problem.dims(), QpOptions{});
    on_sparse.setup(c.problem.dims(), QpOptions{});
    QpSolution d(c.problem.dims());
    QpSolution s(c.problem.dims());
    const QpStatus status = on_dense.solve(c.problem, d);
    ASSERT_EQ(status, QpStatus::solved);
    EXPECT_EQ(on_sparse.solve(sparse, s), status);
    EXPECT_LE(solution_distance(d, s), 1e-10);
    EXPECT_LE(kkt(sparse, s), 1e-9);
    EXPECT_LE(kkt(c.problem, s), 1e-9);
    EXPECT_NEAR(s.objective, c.objective, 1e-8 * (1.0 + std::abs(c.objective)));
    // The same pattern, analysed once by each.
    EXPECT_EQ(on_sparse.statistics().analyses, 1);
    EXPECT_EQ(on_sparse.statistics().kkt_nonzeros, on_dense.statistics().kkt_nonzeros);
    EXPECT_EQ(on_sparse.statistics().factor_nonzeros, on_dense.statistics().factor_nonzeros);
  }
}

// A control loop's use: one sparse problem, its values rewritten in place every tick.
TEST(SparseLdlIpSparseForm, OnePatternIsAnalysedOnceAndThousandSolvesAllocateNothing) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  WorkcellSpec spec;
  spec.arms = 3;  // 39 variables
  spec.seed = 31;
  const CatalogueProblem base = workcell_level(spec);
  QpProblem p = sparse_form(base.problem);
  const QpProblem::ConstSparseView C = p.sparse_C();
  // Drifting values on the fixed pattern: g and the entries of C other than the slacks' -1.
  std::vector<Eigen::VectorXd> c_values, g_values;
  for (int t = 0; t < 10; ++t) {
    Eigen::VectorXd c = p.C_values();
    for (int j = 0; j < p.variables(); ++j) {
      for (int k = C.outerIndexPtr()[j]; k < C.outerIndexPtr()[j + 1]; ++k) {
        if (c(k) != -1.0)
          c(k) *= 1.0 + 0.002 * std::sin(0.7 * t + C.innerIndexPtr()[k] + 3 * j);
      }
    }
    c_values.push_back(c);
    g_values.push_back(base.problem.g() * (1.0 + 0.01 * t));
  }
  SparseLdlIpSolver solver;
  const QpDims cap{p.variables() + 5, p.rows() + 5};
  solver.setup(cap, QpOptions{});
  QpSolution s(cap);
  ASSERT_EQ(solver.solve(p, s), QpStatus::solved);
  EXPECT_EQ(solver.statistics().analyses, 1);
  int solved = 0;
  int solves = 0;
  {
    AllocationScope scope;
    for (; solves < 1000; ++solves) {
      const std::size_t t = static_cast<std::size_t>(solves) % c_values.size();
      p.C_values() = c_values[t];
      p.g() = g_values[t];
      solved += solver.solve(p, s) == QpStatus::solved;
    }
    EXPECT_EQ(scope.count(), 0u) << "allocations in " << solves << " solves";
  }
  EXPECT_EQ(solved, solves);
  EXPECT_EQ(solver.statistics().analyses, 1);  // one pattern, one analysis
  EXPECT_LE(kkt(p, s), 1e-9);
  // The last tick in the dense form: the same answer.
  const QpProblem dense = p.to_dense();
  SparseLdlIpSolver on_dense;
  on_dense.setup(cap, QpOptions{});
  QpSolution d(cap);
  ASSERT_EQ(on_dense.solve(dense, d), QpStatus::solved);
  EXPECT_LE(solution_distance(d, s), 1e-10);

  // An explicit zero is an entry: the pattern, and so the analysis, stay.
  p.C_values()(C.outerIndexPtr()[1]) = 0.0;
  {
    AllocationScope scope;
    EXPECT_NE(solver.solve(p, s), QpStatus::infeasible);
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_EQ(solver.statistics().analyses, 1);
  EXPECT_LE(kkt(p, s), 1e-9);

  // A new entry (row 0 reaching the last variable, the row made free): a new pattern, analysed
  // again, then allocation-free again.
  const QpProblem coupled = sparse_form(with_a_new_entry(base.problem));
  ASSERT_EQ(solver.solve(coupled, s), QpStatus::solved);
  EXPECT_EQ(solver.statistics().analyses, 2);
  EXPECT_LE(kkt(coupled, s), 1e-9);
  expect_solves_allocate_nothing(solver, coupled, s);
  EXPECT_EQ(solver.statistics().analyses, 2);
  // Other dims: analysed again.
  spec.arms = 2;
  const QpProblem smaller = sparse_form(workcell_level(spec).problem);
  ASSERT_EQ(solver.solve(smaller, s), QpStatus::solved);
  EXPECT_EQ(solver.statistics().analyses, 3);
}

// One solver fed both forms of two problems in turn: each answer is its form's alone.
TEST(SparseLdlIpSparseForm, FormsInTurnOnOneSolverGiveEachFormsAnswer) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  const CatalogueProblem a = paper_level(7, 6, 3, 0.01, false, 11);
  const CatalogueProblem b = paper_level(7, 6, 3, 0.01, false, 12);
  const std::vector<const QpProblem*> dense{&a.problem, &b.problem};
  const std::vector<QpProblem> sparse{sparse_form(a.problem), sparse_form(b.problem)};
  SparseLdlIpSolver mixed;
  mixed.setup(a.problem.dims(), QpOptions{});
  QpSolution s(a.problem.dims());
  QpSolution alone(a.problem.dims());
  for (int k = 0; k < 8; ++k) {
    const std::size_t which = static_cast<std::size_t>(k / 2) % 2;
    const QpProblem& p = k % 2 == 0 ? *dense[which] : sparse[which];
    SCOPED_TRACE(k);
    ASSERT_EQ(mixed.solve(p, s), QpStatus::solved);
    SparseLdlIpSolver fresh;
    fresh.setup(a.problem.dims(), QpOptions{});
    ASSERT_EQ(fresh.solve(p, alone), QpStatus::solved);
    EXPECT_LE(solution_distance(alone, s), 1e-10);
    EXPECT_LE(kkt(p, s), 1e-9);
  }
}

TEST_F(SparseLdlIp, SparseFormEdgeCasesAndInvalidValues) {
  // All variables fixed, a zero H (no stored Hessian entry: the diagonal is added), a free row.
  QpProblem fixed = all_fixed_problem();
  QpProblem lp(QpDims{3, 2});
  lp.H().setZero();
  lp.g() << 1, -1, 0.5;
  lp.C() << 1, 1, 1, 1, -1, 0;
  lp.lbC() << -kInf, -kInf;
  lp.ubC() << 2, kInf;
  lp.lb() << 0, 0, 0.25;
  lp.ub() << 1, 1, 0.25;
  for (const QpProblem* dense : {&fixed, &lp}) {
    const QpProblem sparse = sparse_form(*dense);
    QpSolution d(capacity_);
    QpSolution s(capacity_);
    ASSERT_EQ(solver_->solve(*dense, d), QpStatus::solved);
    ASSERT_EQ(solver_->solve(sparse, s), QpStatus::solved);
    {
      AllocationScope scope;  // the pattern is analysed: solving it again allocates nothing
      ASSERT_EQ(solver_->solve(sparse, s), QpStatus::solved);
      EXPECT_EQ(scope.count(), 0u);
    }
    EXPECT_LE(kkt(sparse, s), 1e-9);
    EXPECT_LE(solution_distance(d, s), 1e-10);
  }
  // A NaN value of H names its stored entry; x stays finite.
  QpProblem bad = sparse_form(lp);
  ASSERT_EQ(bad.sparse_H().nonZeros(), 0);
  Eigen::MatrixXd h = Eigen::MatrixXd::Identity(3, 3);
  h(0, 2) = h(2, 0) = 0.5;
  QpProblem with_h(QpDims{3, 2}, SparseCapacity{4, 5});
  using Sparse = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  with_h.set_sparse(Sparse(h.sparseView()), Sparse(lp.C().sparseView()));
  with_h.H_values()(2) = std::numeric_limits<double>::quiet_NaN();  // column 2: (0,2), (2,2)
  QpSolution s(capacity_);
  EXPECT_EQ(solver_->solve(with_h, s), QpStatus::invalid_problem);
  EXPECT_EQ(s.defect.kind, DefectKind::nonfinite_H);
  EXPECT_EQ(s.defect.row, 0);
  EXPECT_EQ(s.defect.col, 2);
  EXPECT_TRUE(s.x().allFinite());
}

// --- licence: only LDL, AMD and SuiteSparse_config -----------------------------------------

TEST(SparseLdlIpLicence, NoCholmodUmfpackOrSpqrIsLoaded) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  // Every shared library this process maps, hitask_solvers' dependencies among them.
  std::ifstream maps("/proc/self/maps");
  ASSERT_TRUE(maps.good());
  std::string line;
  bool ldl = false;
  bool amd = false;
  while (std::getline(maps, line)) {
    EXPECT_EQ(line.find("libcholmod"), std::string::npos) << line;
    EXPECT_EQ(line.find("libumfpack"), std::string::npos) << line;
    EXPECT_EQ(line.find("libspqr"), std::string::npos) << line;
    ldl = ldl || line.find("/libldl.so") != std::string::npos;
    amd = amd || line.find("/libamd.so") != std::string::npos;
  }
  EXPECT_TRUE(ldl);
  EXPECT_TRUE(amd);
}

}  // namespace
}  // namespace hitask::test
