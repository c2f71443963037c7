// The in-house solver's own guarantees beyond the shared catalogue: option and input
// validation, warm starts, factor reuse, the iteration cap and semi-definite H.
#include "hitask/solvers/active_set_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"
#include "qp_catalogue.hpp"

namespace hitask::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double kkt_scaled(const QpProblem& p, const QpSolution& s) {
  return kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers()).scaled();
}

std::string setup_error(const QpOptions& options) {
  ActiveSetSolver solver;
  try {
    solver.setup({3, 3}, options);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(ActiveSetSolver, IsTheRegistryDefault) {
  const auto backend = make_backend(default_backend_name());
  EXPECT_EQ(backend->name(), "active_set");
}

TEST(ActiveSetSolver, SetupNamesTheBadOption) {
  QpOptions o;
  o.max_iterations = -1;
  EXPECT_NE(setup_error(o).find("max_iterations"), std::string::npos);
  o = QpOptions{};
  o.primal_tolerance = -1.0;
  EXPECT_NE(setup_error(o).find("primal_tolerance"), std::string::npos);
  o = QpOptions{};
  o.dual_tolerance = kNaN;
  EXPECT_NE(setup_error(o).find("dual_tolerance"), std::string::npos);
  ActiveSetSolver solver;
  EXPECT_THROW(solver.setup({-1, 2}, QpOptions{}), InvalidArgument);
}

std::string settings_error(const ActiveSetSettings& settings) {
  try {
    ActiveSetSolver solver(settings);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(ActiveSetSolver, ConstructionNamesTheBadSetting) {
  EXPECT_EQ(settings_error(ActiveSetSettings{}), "");
  ActiveSetSettings s;
  s.proximal_weight = 0.0;
  EXPECT_NE(settings_error(s).find("proximal_weight"), std::string::npos);
  s = ActiveSetSettings{};
  s.max_proximal_iterations = 0;
  EXPECT_NE(settings_error(s).find("max_proximal_iterations"), std::string::npos);
  s = ActiveSetSettings{};
  s.dependence_tolerance = kNaN;
  EXPECT_NE(settings_error(s).find("dependence_tolerance"), std::string::npos);
  s = ActiveSetSettings{};
  s.max_entries = 0;
  EXPECT_NE(settings_error(s).find("max_entries"), std::string::npos);
  s = ActiveSetSettings{};
  s.inaccurate_factor = 0.5;
  EXPECT_NE(settings_error(s).find("inaccurate_factor"), std::string::npos);
  s = ActiveSetSettings{};
  s.sparse_rows_from = 0;
  EXPECT_NE(settings_error(s).find("sparse_rows_from"), std::string::npos);
}

TEST(ActiveSetSolver, FreshInstancesKeepTheSettings) {
  ActiveSetSettings s;
  s.eliminate_equality_slacks = false;
  s.proximal_weight = 1e-4;
  const ActiveSetSolver solver(s);
  const std::unique_ptr<QpBackend> fresh = solver.fresh_instance();
  const auto* same = dynamic_cast<const ActiveSetSolver*>(fresh.get());
  ASSERT_NE(same, nullptr);
  EXPECT_FALSE(same->settings().eliminate_equality_slacks);
  EXPECT_EQ(same->settings().proximal_weight, 1e-4);
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    problem_ = hand_problems()[1].problem;  // 2 variables, 1 row
    solver_.setup({4, 4}, QpOptions{});
    solution_.reserve({4, 4});
    solution_.x().setConstant(7.0);
  }
  void expect_invalid(DefectKind kind) {
    EXPECT_EQ(solver_.solve(problem_, solution_), QpStatus::invalid_problem);
    EXPECT_EQ(solution_.defect.kind, kind);
    EXPECT_TRUE((solution_.x().array() == 0.0).all());
  }
  QpProblem problem_;
  ActiveSetSolver solver_;
  QpSolution solution_;
};

TEST_F(BadInput, NaNInH) {
  problem_.H()(0, 1) = kNaN;
  expect_invalid(DefectKind::nonfinite_H);
}
TEST_F(BadInput, NaNInG) {
  problem_.g()(1) = kNaN;
  expect_invalid(DefectKind::nonfinite_g);
  EXPECT_EQ(solution_.defect.row, 1);
}
TEST_F(BadInput, NaNInC) {
  problem_.C()(0, 0) = kNaN;
  expect_invalid(DefectKind::nonfinite_C);
}
TEST_F(BadInput, CrossedRowBounds) {
  problem_.lbC()(0) = 2.0;
  problem_.ubC()(0) = 1.0;
  expect_invalid(DefectKind::crossed_row_bounds);
}
TEST_F(BadInput, CrossedVariableBounds) {
  problem_.lb()(1) = 1.0;
  problem_.ub()(1) = 0.0;
  expect_invalid(DefectKind::crossed_bounds);
  EXPECT_EQ(solution_.defect.row, 1);
}
TEST_F(BadInput, AsymmetricH) {
  problem_.H()(0, 1) = 0.5;
  expect_invalid(DefectKind::asymmetric_H);
}
TEST_F(BadInput, EntryAboveTheSupportedRangeIsRefusedBeforeSolving) {
  problem_.C()(0, 0) = 1e150;
  expect_invalid(DefectKind::out_of_range_C);
}

// Entries below the supported range are not looked for before a solve; a solve that fails on
// such a problem names the entry (the failure is the input's).
TEST(OutsideTheSupportedRange, AFailedSolveNamesTheTinyEntry) {
  QpProblem p({3, 1});
  p.H().setIdentity();
  p.g().setConstant(-5.0);  // every upper bound becomes active: three working-set changes
  p.C() << 1.0, 0.5, 0.0;
  p.lbC() << -kInfinity;
  p.ubC() << kInfinity;
  p.lb().setConstant(-1.0);
  p.ub().setConstant(1.0);
  QpOptions capped;
  capped.max_iterations = 1;
  ActiveSetSolver solver;
  solver.setup({3, 1}, capped);
  QpSolution s({3, 1});
  EXPECT_EQ(solver.solve(p, s), QpStatus::iteration_limit);  // inside the range: the cap's status
  p.C()(0, 1) = 1e-200;
  EXPECT_EQ(solver.solve(p, s), QpStatus::invalid_problem);
  EXPECT_EQ(s.defect.kind, DefectKind::out_of_range_C);
  EXPECT_EQ(s.defect.col, 1);
  EXPECT_TRUE(s.x().isZero(0.0));
  // Solved, the same problem is an answer like any other.
  ActiveSetSolver uncapped;
  uncapped.setup({3, 1}, QpOptions{});
  EXPECT_EQ(uncapped.solve(p, s), QpStatus::solved);
  EXPECT_TRUE(s.x().isApprox(Eigen::Vector3d::Ones()));
}

TEST_F(BadInput, DimsBeyondCapacity) {
  QpProblem big({5, 1});
  big.H().setIdentity();
  EXPECT_EQ(solver_.solve(big, solution_), QpStatus::invalid_problem);
  EXPECT_EQ(solution_.defect.kind, DefectKind::dims_exceed_capacity);
}
TEST_F(BadInput, SolveBeforeSetup) {
  ActiveSetSolver fresh;
  EXPECT_EQ(fresh.solve(problem_, solution_), QpStatus::invalid_problem);
  EXPECT_EQ(solution_.defect.kind, DefectKind::dims_exceed_capacity);
}
TEST_F(BadInput, SolutionTooSmall) {
  QpSolution tiny({1, 0});
  EXPECT_EQ(solver_.solve(problem_, tiny), QpStatus::invalid_problem);
}

TEST(ActiveSetSolver, ReportsResidualsAndTheActiveSet) {
  const CatalogueProblem c = random_known_optimum({12, 10, 100.0, false, 0.6, true, true, true, 7});
  ActiveSetSolver solver;
  solver.setup(c.problem.dims(), QpOptions{});
  QpSolution s(c.problem.dims());
  ASSERT_EQ(solver.solve(c.problem, s), QpStatus::solved);
  const KktResiduals r =
      kkt_residuals(c.problem, s.x(), s.row_multipliers(), s.bound_multipliers());
  EXPECT_LE(s.primal_residual, 1e-9);
  EXPECT_LE(s.dual_residual, 1e-9);
  EXPECT_NEAR(s.primal_residual, r.primal, 1e-12);
  EXPECT_NEAR(s.dual_residual, std::max(r.stationarity, r.dual), 1e-12);
  EXPECT_GT(s.iterations, 0);
  // Every nonzero multiplier belongs to an active entry of the right side.
  for (int i = 0; i < c.problem.rows(); ++i) {
    const double y = s.row_multipliers()(i);
    const ActiveSide side = s.active.row(i);
    if (y > 0.0) {
      EXPECT_TRUE(side == ActiveSide::upper || side == ActiveSide::equality);
    }
    if (y < 0.0) {
      EXPECT_TRUE(side == ActiveSide::lower || side == ActiveSide::equality);
    }
    if (side == ActiveSide::equality) {
      EXPECT_EQ(c.problem.lbC()(i), c.problem.ubC()(i));
    }
  }
  for (int j = 0; j < c.problem.variables(); ++j) {
    const double z = s.bound_multipliers()(j);
    if (z != 0.0) {
      EXPECT_NE(s.active.bound(j), ActiveSide::inactive);
    }
  }
}

// A drifting sequence solved twice: cold every tick, and warm from the previous tick.
TEST(ActiveSetSolver, WarmStartsTakeFewerIterationsOnDriftingProblems) {
  for (bool matrices_change : {true, false}) {
    SCOPED_TRACE(matrices_change ? "matrices change" : "only vectors change");
    const DriftingQp drift(anchor_problem(11), 0.02, 300.0, 12);
    const QpDims dims = drift.base().dims();
    ActiveSetSolver cold_solver;
    ActiveSetSolver warm_solver;
    cold_solver.setup(dims, QpOptions{});
    warm_solver.setup(dims, QpOptions{});
    QpProblem p(dims);
    QpSolution cold(dims);
    QpSolution warm(dims);
    int cold_iterations = 0;
    int warm_iterations = 0;
    int reused = 0;
    for (int tick = 0; tick < 200; ++tick) {
      drift.write(tick, matrices_change, p);
      ASSERT_EQ(cold_solver.solve(p, cold), QpStatus::solved);
      ASSERT_EQ(warm_solver.solve(p, warm, tick > 0 ? &warm.active : nullptr), QpStatus::solved);
      cold_iterations += cold.iterations;
      warm_iterations += warm.iterations;
      reused += warm_solver.last_solve().reused_working_set ? 1 : 0;
      EXPECT_LE((cold.x() - warm.x()).lpNorm<Eigen::Infinity>(), 1e-8);
      EXPECT_LE(kkt_scaled(p, warm), 1e-8);
    }
    EXPECT_LT(warm_iterations * 5, cold_iterations);
    if (!matrices_change) {
      EXPECT_GT(reused, 100);
    }
    EXPECT_GT(cold_iterations / 200, 8);  // the shape really has many active constraints
  }
}

TEST(ActiveSetSolver, VectorsOnlyPathMatchesAColdSolve) {
  const DriftingQp drift(anchor_problem(21), 0.05, 50.0, 22);
  const QpDims dims = drift.base().dims();
  ActiveSetSolver reusing;
  reusing.setup(dims, QpOptions{});
  QpProblem p(dims);
  QpSolution s(dims);
  QpSolution fresh(dims);
  drift.write(0, false, p);
  ASSERT_EQ(reusing.solve(p, s), QpStatus::solved);
  EXPECT_FALSE(reusing.last_solve().reused_matrices);
  for (int tick = 1; tick < 40; ++tick) {
    drift.write(tick, false, p);
    ASSERT_EQ(reusing.solve(p, s, &s.active), QpStatus::solved);
    EXPECT_TRUE(reusing.last_solve().reused_matrices);
    ActiveSetSolver cold;  // a new solver has no cache
    cold.setup(dims, QpOptions{});
    ASSERT_EQ(cold.solve(p, fresh), QpStatus::solved);
    EXPECT_LE((s.x() - fresh.x()).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_NEAR(s.objective, fresh.objective, 1e-9 * (1.0 + std::abs(fresh.objective)));
    EXPECT_TRUE(s.active == fresh.active);
  }
}

TEST(ActiveSetSolver, DetectsChangedMatricesWithoutFlags) {
  CatalogueProblem c = anchor_problem(31);
  ActiveSetSolver solver;
  solver.setup(c.problem.dims(), QpOptions{});
  QpSolution s(c.problem.dims());
  ASSERT_EQ(solver.solve(c.problem, s), QpStatus::solved);
  // One entry of C changes in place: the cached factor must not be used.
  c.problem.C()(3, 4) += 0.25;
  ASSERT_EQ(solver.solve(c.problem, s, &s.active), QpStatus::solved);
  EXPECT_FALSE(solver.last_solve().reused_matrices);
  EXPECT_TRUE(solver.last_solve().reused_hessian);  // H's factor survives a new C
  EXPECT_LE(kkt_scaled(c.problem, s), 1e-8);
  // A C entry becomes NaN with H unchanged: still rejected, naming the entry.
  const double kept = c.problem.C()(6, 2);
  c.problem.C()(6, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.solve(c.problem, s, &s.active), QpStatus::invalid_problem);
  EXPECT_EQ(s.defect.kind, DefectKind::nonfinite_C);
  EXPECT_EQ(s.defect.row, 6);
  EXPECT_EQ(s.defect.col, 2);
  c.problem.C()(6, 2) = kept;
  ASSERT_EQ(solver.solve(c.problem, s), QpStatus::solved);
  // One off-diagonal pair of H changes: likewise.
  c.problem.H()(2, 5) += 0.01;
  c.problem.H()(5, 2) += 0.01;
  ASSERT_EQ(solver.solve(c.problem, s, &s.active), QpStatus::solved);
  EXPECT_FALSE(solver.last_solve().reused_matrices);
  EXPECT_FALSE(solver.last_solve().reused_hessian);
  EXPECT_LE(kkt_scaled(c.problem, s), 1e-8);
  // Nothing changes: reused.
  ASSERT_EQ(solver.solve(c.problem, s, &s.active), QpStatus::solved);
  EXPECT_TRUE(solver.last_solve().reused_matrices);
  EXPECT_TRUE(solver.last_solve().reused_working_set);
  EXPECT_EQ(s.iterations, 0);
  // The number of rows changes: refactored.
  c.problem.resize({c.problem.variables(), c.problem.rows() - 2});
  ActiveSet guess = s.active;
  guess.resize(c.problem.dims());
  ASSERT_EQ(solver.solve(c.problem, s, &guess), QpStatus::solved);
  EXPECT_FALSE(solver.last_solve().reused_matrices);
  EXPECT_TRUE(solver.last_solve().reused_hessian);
  EXPECT_LE(kkt_scaled(c.problem, s), 1e-8);
}

TEST(ActiveSetSolver, RecoversFromRandomWarmStarts) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> side(0, 3);
  const auto catalogue = qp_catalogue();
  const QpDims cap = catalogue_capacity(catalogue);
  ActiveSetSolver solver;
  solver.setup(cap, QpOptions{});
  QpSolution s(cap);
  ActiveSet guess(cap);
  for (const CatalogueProblem& c : catalogue) {
    if (c.expect != Expect::optimal)
      continue;
    SCOPED_TRACE(c.name);
    for (int trial = 0; trial < 3; ++trial) {
      guess.resize(c.problem.dims());
      for (int i = 0; i < c.problem.rows(); ++i)
        guess.set_row(i, ActiveSide(side(rng)));
      for (int j = 0; j < c.problem.variables(); ++j)
        guess.set_bound(j, ActiveSide(side(rng)));
      ASSERT_EQ(solver.solve(c.problem, s, &guess), QpStatus::solved);
      EXPECT_LE(kkt_scaled(c.problem, s), 1e-8);
      EXPECT_NEAR(s.objective, c.objective, 1e-8 * (1.0 + std::abs(c.objective)));
    }
  }
}

TEST(ActiveSetSolver, AutomaticIterationCapGrowsWithTheProblem) {
  QpOptions options;
  EXPECT_EQ(options.max_iterations, 0);  // automatic by default
  EXPECT_EQ(options.iteration_cap({250, 300}), 5500);
  EXPECT_EQ(options.iteration_cap({2, 1}, 100), 100);
  EXPECT_EQ(options.iteration_cap({1 << 30, 1 << 30}), std::numeric_limits<int>::max());
  options.max_iterations = 7;
  EXPECT_EQ(options.iteration_cap({250, 300}), 7);  // an explicit cap is kept
  options = QpOptions{};
  options.iterations_per_size = 0;
  EXPECT_NE(setup_error(options).find("iterations_per_size"), std::string::npos);

  // 1050 bounds that all end up active: a cold start adds one per iteration, beyond the fixed
  // cap of 1000 this solver used to have.
  const int n = 1050;
  QpProblem p({n, 0});
  p.H().setIdentity();
  p.g().setConstant(-2.0);
  p.lb().setConstant(-1.0);
  p.ub().setConstant(1.0);
  ActiveSetSolver solver;
  solver.setup(p.dims(), QpOptions{});
  QpSolution s(p.dims());
  ASSERT_EQ(solver.solve(p, s), QpStatus::solved);
  EXPECT_GE(s.iterations, 1000);
  EXPECT_LE(kkt_scaled(p, s), 1e-9);
  EXPECT_TRUE(s.x().isApproxToConstant(1.0));
  QpOptions fixed;
  fixed.max_iterations = 1000;
  solver.setup(p.dims(), fixed);
  EXPECT_EQ(solver.solve(p, s), QpStatus::iteration_limit);
}

TEST(ActiveSetSolver, IterationCapReturnsAProjectedIterate) {
  const CatalogueProblem c = anchor_problem(41);
  QpOptions options;
  options.max_iterations = 3;
  ActiveSetSolver solver;
  solver.setup(c.problem.dims(), options);
  QpSolution s(c.problem.dims());
  EXPECT_EQ(solver.solve(c.problem, s), QpStatus::iteration_limit);
  EXPECT_EQ(s.iterations, 3);
  EXPECT_TRUE(s.x().allFinite());
  EXPECT_TRUE((s.x().array() >= c.problem.lb().array()).all());
  EXPECT_TRUE((s.x().array() <= c.problem.ub().array()).all());
  // The working set reached is returned: continuing from it finishes the job.
  EXPECT_GT(s.active.count(), 0);
  ActiveSetSolver uncapped;
  uncapped.setup(c.problem.dims(), QpOptions{});
  QpSolution full(c.problem.dims());
  ASSERT_EQ(uncapped.solve(c.problem, full), QpStatus::solved);
  QpSolution resumed(c.problem.dims());
  ASSERT_EQ(uncapped.solve(c.problem, resumed, &s.active), QpStatus::solved);
  EXPECT_LT(resumed.iterations, full.iterations);
}

TEST(ActiveSetSolver, InfeasibleProblemsGiveAFiniteBoxedX) {
  for (int kind = 0; kind < 4; ++kind) {
    const CatalogueProblem c = infeasible_problem(9, kind, 77 + kind);
    ActiveSetSolver solver;
    solver.setup(c.problem.dims(), QpOptions{});
    QpSolution s(c.problem.dims());
    EXPECT_EQ(solver.solve(c.problem, s), QpStatus::infeasible) << kind;
    EXPECT_TRUE(s.x().allFinite());
    EXPECT_LT(s.x().lpNorm<Eigen::Infinity>(), 1e6);
  }
}

// Thin problems at a corner of a wide box: rows of 1e9 to 1e12 whose bands (often equalities)
// are built around the rounded values C x0 at a corner x0, so the problem is feasible exactly
// or up to that rounding. `gap` > 0 moves one equality row's value away by gap times the row's
// magnitude instead, which no point of the box can then meet.
QpProblem box_corner_problem(std::mt19937& rng, double gap) {
  std::uniform_int_distribution<int> size(3, 7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = size(rng);
  const int m = std::min(n - 1, size(rng));
  QpProblem p({n, m});
  Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return unit(rng); });
  p.H() = a * a.transpose() + 1e-3 * Eigen::MatrixXd::Identity(n, n);
  p.g() = Eigen::VectorXd::NullaryExpr(n, [&] { return unit(rng); });
  Eigen::VectorXd x0(n);
  for (int j = 0; j < n; ++j) {
    const double width = std::pow(10.0, 4.5 * (unit(rng) + 1.0) - 3.0);
    p.lb()(j) = -1e6;
    p.ub()(j) = -1e6 + width;
    x0(j) = unit(rng) < 0.0 ? p.lb()(j) : p.ub()(j);
  }
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      p.C()(i, j) = std::pow(10.0, 3.0 + 3.0 * (unit(rng) + 1.0) / 2.0) * unit(rng);
  const Eigen::VectorXd v = p.C() * x0;
  for (int i = 0; i < m; ++i) {
    const double band = unit(rng) < 0.0 ? 0.0 : 1e-6 * std::abs(v(i)) * (unit(rng) + 1.0);
    p.lbC()(i) = v(i) - band;
    p.ubC()(i) = v(i) + band;
  }
  if (gap > 0.0) {
    // Beyond the largest value row 0 takes on the box.
    double reach = 0.0;
    for (int j = 0; j < n; ++j)
      reach += std::max(p.C()(0, j) * p.lb()(j), p.C()(0, j) * p.ub()(j));
    p.lbC()(0) = p.ubC()(0) = reach + gap * p.C().row(0).cwiseAbs().sum() * 1e6;
  }
  return p;
}

TEST(ActiveSetSolver, FeasibleUpToRoundingAtABoxCornerIsNeverReportedInfeasible) {
  // The class in which a rounded certificate alone gave false verdicts: a verdict must now be
  // proven in the problem's own units, and the proof must still take the certificates of the
  // truly infeasible neighbours.
  std::mt19937 rng(2024);
  int usable = 0;
  int infeasible_proven = 0;
  const int count = 2000;
  for (int k = 0; k < count; ++k) {
    const QpProblem p = box_corner_problem(rng, 0.0);
    ActiveSetSolver solver;
    solver.setup(p.dims(), QpOptions{});
    QpSolution s(p.dims());
    const QpStatus status = solver.solve(p, s);
    ASSERT_NE(status, QpStatus::infeasible) << "problem " << k;
    ASSERT_TRUE(s.x().allFinite());
    usable += is_usable(status) ? 1 : 0;
    const QpProblem q = box_corner_problem(rng, 1e-6);
    QpSolution t(q.dims());
    solver.setup(q.dims(), QpOptions{});
    infeasible_proven += solver.solve(q, t) == QpStatus::infeasible ? 1 : 0;
  }
  // Most are solved (many only to solved_inaccurate: C x is rounded at 1e12); the shifted ones
  // are still proven infeasible, so the proof does not reject the certificates it should take.
  EXPECT_GT(usable, count * 8 / 10);
  EXPECT_GT(infeasible_proven, count * 9 / 10);
}

TEST(ActiveSetSolver, RowsBeyondTheSquareRootOfTheLargestDoubleStillBind) {
  // |C(i, :)|^2 overflows for entries above ~1e154; the row must keep its weight, not be
  // scaled to zero and dropped. Such entries are outside the supported range, so validation
  // refuses them; without validation the solver still handles them.
  for (const double big : {1e160, 1e200, 1e300}) {
    QpProblem p({3, 2});
    p.H().setIdentity();
    p.g().setZero();
    p.C() << big, big, 0.0, 0.0, -big, big;
    p.lbC() << 2.0 * big, -std::numeric_limits<double>::infinity();
    p.ubC() << 2.0 * big, -0.5 * big;  // x0 + x1 = 2 and x2 - x1 <= -0.5
    p.lb().setConstant(-10.0);
    p.ub().setConstant(10.0);
    ActiveSetSolver validating;
    validating.setup(p.dims(), QpOptions{});
    QpSolution s(p.dims());
    ASSERT_EQ(validating.solve(p, s), QpStatus::invalid_problem) << big;
    EXPECT_EQ(s.defect.kind, DefectKind::out_of_range_C);
    QpOptions trusted;
    trusted.validate_problem = false;
    ActiveSetSolver solver;
    solver.setup(p.dims(), trusted);
    ASSERT_EQ(solver.solve(p, s), QpStatus::solved) << big;
    // min |x|^2 with x0 + x1 = 2: x = (1, 1, 0), where the second row holds with room.
    EXPECT_NEAR(s.x()(0), 1.0, 1e-12) << big;
    EXPECT_NEAR(s.x()(1), 1.0, 1e-12) << big;
    EXPECT_NEAR(s.x()(2), 0.0, 1e-12) << big;
    EXPECT_EQ(s.active.row(0), ActiveSide::equality);
    EXPECT_EQ(s.active.row(1), ActiveSide::inactive);
    EXPECT_TRUE(s.row_multipliers().allFinite());
  }
}

TEST(ActiveSetSolver, SemidefiniteHUsesProximalIterations) {
  for (bool zero_g : {true, false}) {
    const CatalogueProblem c = paper_level(7, 6, 3, 0.0, zero_g, 99);
    ActiveSetSolver solver;
    solver.setup(c.problem.dims(), QpOptions{});
    QpSolution s(c.problem.dims());
    ASSERT_EQ(solver.solve(c.problem, s), QpStatus::solved);
    EXPECT_TRUE(solver.last_solve().proximal);
    EXPECT_GE(solver.last_solve().outer_iterations, 1);
    EXPECT_LE(kkt_scaled(c.problem, s), 1e-8);
    EXPECT_NEAR(s.objective, c.objective, 1e-8 * (1.0 + std::abs(c.objective)));
    // Positive definite H does not take the proximal path.
    const CatalogueProblem pd = paper_level(7, 6, 3, 0.01, zero_g, 99);
    ASSERT_EQ(solver.solve(pd.problem, s), QpStatus::solved);
    EXPECT_FALSE(solver.last_solve().proximal);
  }
}

TEST(ActiveSetSolver, ProximalCapGivesIterationLimitOrInaccurate) {
  // An unbounded semi-definite problem (min -x, x free) cannot converge.
  QpProblem p({1, 0});
  p.H() << 0.0;
  p.g() << -1.0;
  ActiveSetSettings settings;
  settings.max_proximal_iterations = 5;
  ActiveSetSolver solver(settings);
  solver.setup(p.dims(), QpOptions{});
  QpSolution s(p.dims());
  EXPECT_EQ(solver.solve(p, s), QpStatus::iteration_limit);
  EXPECT_TRUE(s.x().allFinite());
}

TEST(ActiveSetSolver, ValidationCanBeTurnedOff) {
  const CatalogueProblem c = anchor_problem(51);
  QpOptions options;
  options.validate_problem = false;
  ActiveSetSolver solver;
  solver.setup(c.problem.dims(), options);
  QpSolution s(c.problem.dims());
  EXPECT_EQ(solver.solve(c.problem, s), QpStatus::solved);
  EXPECT_LE(kkt_scaled(c.problem, s), 1e-8);
}

}  // namespace
}  // namespace hitask::test
