// ActiveSetSettings::eliminate_equality_slacks: the in-house solver solves a QP whose free slacks
// each appear in one equality row (a joint task's level in the paper's form) without them, and
// expands the answer. Checked against the same solver on the whole QP and by the KKT conditions
// of the whole QP; the slacks it must keep are kept.
#include <gtest/gtest.h>

#include <limits>

#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/active_set_solver.hpp"
#include "qp_catalogue.hpp"

namespace hitask::test {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

ActiveSetSettings with_elimination(bool on) {
  ActiveSetSettings settings;
  settings.eliminate_equality_slacks = on;
  return settings;
}

double kkt_scaled(const QpProblem& p, const QpSolution& s) {
  return kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers()).scaled();
}

struct Solved {
  QpStatus status;
  QpSolution solution;
  int eliminated;
};

Solved solve(const QpProblem& p, bool eliminate, const ActiveSet* warm = nullptr) {
  ActiveSetSolver solver(with_elimination(eliminate));
  solver.setup(p.dims(), QpOptions{});
  Solved out{QpStatus::not_run, QpSolution(p.dims()), 0};
  out.status = solver.solve(p, out.solution, warm);
  out.eliminated = solver.last_solve().eliminated_slacks;
  return out;
}

TEST(ActiveSetElimination, SameKktPointAsTheWholeQp) {
  int compared = 0;
  for (std::uint32_t seed = 0; seed < 60; ++seed) {
    const int joints = 2 + static_cast<int>(seed % 7);
    const int soft = joints + static_cast<int>(seed % 3) - 1;
    const double rho = seed % 5 == 4 ? 0.0 : 0.01;
    const CatalogueProblem c =
        joint_task_level(joints, soft, static_cast<int>(seed % 8), rho, 7000 + seed);
    const QpProblem& p = c.problem;
    const Solved reduced = solve(p, true);
    const Solved whole = solve(p, false);
    SCOPED_TRACE(c.name);
    ASSERT_EQ(reduced.status, QpStatus::solved);
    ASSERT_EQ(whole.status, QpStatus::solved);
    EXPECT_EQ(reduced.eliminated, soft);
    EXPECT_EQ(whole.eliminated, 0);
    // The multipliers need not be unique (more active constraints than joints), the KKT
    // residuals of the whole QP judge them.
    EXPECT_LE(kkt_scaled(p, reduced.solution), 1e-8);
    EXPECT_NEAR(reduced.solution.objective, c.objective, 1e-8 * (1.0 + std::abs(c.objective)));
    EXPECT_NEAR(reduced.solution.objective, p.objective(reduced.solution.x()),
                1e-10 * (1.0 + std::abs(c.objective)));
    if (c.unique) {
      const double scale = 1.0 + c.x_star.lpNorm<Eigen::Infinity>();
      EXPECT_LE((reduced.solution.x() - whole.solution.x()).lpNorm<Eigen::Infinity>(),
                1e-7 * scale);
      EXPECT_LE((reduced.solution.x() - c.x_star).lpNorm<Eigen::Infinity>(), 1e-6 * scale);
      ++compared;
    }
    // The eliminated rows are reported as equalities, the slacks' bounds inactive.
    for (int i = 0; i < soft; ++i) {
      EXPECT_EQ(reduced.solution.active.row(i), ActiveSide::equality);
      EXPECT_EQ(reduced.solution.active.bound(joints + i), ActiveSide::inactive);
      EXPECT_EQ(reduced.solution.bound_multipliers()(joints + i), 0.0);
    }
  }
  EXPECT_GT(compared, 40);
}

TEST(ActiveSetElimination, ItsOwnAnswerIsAWarmStartThatNeedsNoChange) {
  const CatalogueProblem c = joint_task_level(7, 7, 6, 0.01, 91);
  const Solved cold = solve(c.problem, true);
  ASSERT_EQ(cold.status, QpStatus::solved);
  ASSERT_GT(cold.solution.iterations, 0);
  const Solved warm = solve(c.problem, true, &cold.solution.active);
  ASSERT_EQ(warm.status, QpStatus::solved);
  EXPECT_EQ(warm.eliminated, 7);
  EXPECT_EQ(warm.solution.iterations, 0);
  EXPECT_EQ(warm.solution.active, cold.solution.active);
}

TEST(ActiveSetElimination, KeepsTheSlacksItMustKeep) {
  const CatalogueProblem base = joint_task_level(4, 4, 2, 0.01, 17);
  ASSERT_EQ(solve(base.problem, true).eliminated, 4);

  // A bounded slack, a slack in a two-sided row, a row with two other variables, and a slack
  // coupled to another in H each stay in the QP.
  QpProblem p = base.problem;
  p.ub()(4) = 10.0;               // the slack of row 0
  p.ubC()(1) = p.lbC()(1) + 1.0;  // row 1 becomes a band
  p.C()(2, 1) = 0.5;              // row 2 (joint 2) now holds joint 1 as well
  const Solved kept = solve(p, true);
  ASSERT_EQ(kept.status, QpStatus::solved);
  EXPECT_EQ(kept.eliminated, 1);  // only row 3's slack
  EXPECT_LE(kkt_scaled(p, kept.solution), 1e-8);

  QpProblem coupled = base.problem;
  coupled.H()(4, 5) = coupled.H()(5, 4) = 0.1;
  const Solved dense_h = solve(coupled, true);
  ASSERT_EQ(dense_h.status, QpStatus::solved);
  EXPECT_EQ(dense_h.eliminated, 0);

  // The paper's Cartesian rows are dense: eliminating their slacks would make H dense.
  const CatalogueProblem cartesian = paper_level(7, 3, 4, 0.01, false, 5);
  EXPECT_EQ(solve(cartesian.problem, true).eliminated, 0);
}

TEST(ActiveSetElimination, AFailedReducedSolveFallsBackToTheWholeQp) {
  // One working-set change allowed: the reduced QP stops at the cap, and so does the whole one,
  // which returns its own finite iterate inside the bounds.
  const CatalogueProblem c = joint_task_level(6, 6, 6, 0.01, 33);
  ASSERT_GT(solve(c.problem, true).solution.iterations, 1);
  QpOptions options;
  options.max_iterations = 1;
  ActiveSetSolver solver(with_elimination(true));
  solver.setup(c.problem.dims(), options);
  QpSolution s(c.problem.dims());
  const QpStatus status = solver.solve(c.problem, s);
  EXPECT_EQ(status, QpStatus::iteration_limit);
  EXPECT_EQ(solver.last_solve().eliminated_slacks, 0);
  EXPECT_TRUE(s.x().allFinite());
  for (int j = 0; j < c.problem.variables(); ++j) {
    EXPECT_GE(s.x()(j), c.problem.lb()(j));
    EXPECT_LE(s.x()(j), c.problem.ub()(j));
  }
  EXPECT_EQ(c.problem.ub()(6), kInf);  // the slacks stay free
}

// One solver over a sequence of changes to a QP's structure: each solve is checked (status,
// KKT residuals, the count a fresh solver eliminates) before its count of eliminated slacks is
// returned.
class SolverOverChanges {
 public:
  SolverOverChanges(QpDims dims, bool warm)
      : solver_(with_elimination(true)), solution_(dims), warm_(warm) {
    solver_.setup(dims, QpOptions{});
  }

  int eliminated_in(const QpProblem& p) {
    EXPECT_EQ(solver_.solve(p, solution_, warm_ ? &solution_.active : nullptr), QpStatus::solved);
    EXPECT_LE(kkt_scaled(p, solution_), 1e-8);
    EXPECT_EQ(solver_.last_solve().eliminated_slacks, solve(p, true).eliminated);
    return solver_.last_solve().eliminated_slacks;
  }

  const QpSolution& solution() const { return solution_; }

 private:
  ActiveSetSolver solver_;
  QpSolution solution_;
  bool warm_;
};

TEST(ActiveSetElimination, ASlackKeptOnceIsEliminatedWhenItsRowAllowsItAgain) {
  // The same solver over a changing structure: what kept a slack in one solve (a second row,
  // a band, two other variables) must not keep it in the next once it is gone.
  const CatalogueProblem base = joint_task_level(4, 4, 2, 0.01, 23);
  SolverOverChanges solver(base.problem.dims(), false);
  QpProblem p = base.problem;
  p.C()(4, 4) = 0.3;                // slack of row 0 also in hard row 4
  p.ubC()(1) = p.lbC()(1) + 0.5;    // row 1 a band
  p.C()(2, 0) = p.C()(2, 1) = 0.7;  // row 2 holds joints 0, 1 and 2
  EXPECT_EQ(solver.eliminated_in(p), 1);
  EXPECT_EQ(solver.eliminated_in(p), 1);  // the same structure again
  p.C()(4, 4) = 0.0;
  EXPECT_EQ(solver.eliminated_in(p), 2);
  p.ubC()(1) = p.lbC()(1);
  EXPECT_EQ(solver.eliminated_in(p), 3);
  p.C()(2, 0) = 0.0;
  p.C()(2, 1) = 0.0;
  EXPECT_EQ(solver.eliminated_in(p), 4);
}

TEST(ActiveSetElimination, ASlackEliminatedOnceIsKeptWhenItsRowNoLongerAllowsIt) {
  // The other way round: a warm-started solver takes the last solve's slacks again without
  // searching while the structure stays the same, so each change that makes a slack no slack
  // must be seen.
  const CatalogueProblem base = joint_task_level(4, 4, 2, 0.01, 29);
  SolverOverChanges solver(base.problem.dims(), true);
  QpProblem p = base.problem;
  EXPECT_EQ(solver.eliminated_in(p), 4);
  p.C()(0, 0) *= 1.5;  // new values, the same structure
  p.lbC()(1) += 0.2;
  p.ubC()(1) = p.lbC()(1);
  EXPECT_EQ(solver.eliminated_in(p), 4);
  p.C()(4, 4) = 0.3;  // the slack of row 0 also in hard row 4
  EXPECT_EQ(solver.eliminated_in(p), 3);
  p.C()(4, 4) = 0.0;
  EXPECT_EQ(solver.eliminated_in(p), 4);
  p.C()(1, 0) = 0.7;  // row 1 holds joints 0 and 1
  EXPECT_EQ(solver.eliminated_in(p), 3);
  p.C()(1, 0) = 0.0;
  EXPECT_EQ(solver.eliminated_in(p), 4);
  p.ubC()(2) = p.lbC()(2) + 0.5;  // row 2 a band
  EXPECT_EQ(solver.eliminated_in(p), 3);
  p.ubC()(2) = p.lbC()(2);
  EXPECT_EQ(solver.eliminated_in(p), 4);
  // The slack of row 3 with too small a coefficient against the row's joint entry to divide by.
  const double joint_entry = p.C()(3, 3);
  p.C()(3, 3) = 1e7 * joint_entry;
  EXPECT_EQ(solver.eliminated_in(p), 3);
  p.C()(3, 3) = joint_entry;
  EXPECT_EQ(solver.eliminated_in(p), 4);
  p.ub()(7) = std::abs(solver.solution().x()(7)) + 1.0;  // the slack of row 3 bounded
  EXPECT_EQ(solver.eliminated_in(p), 3);
}

TEST(ActiveSetElimination, AQpItCannotReduceStillSeesEveryChangeOfH) {
  // The paper's Cartesian level: free slacks, none eliminated. One copy of H answers for the
  // elimination and the factor while H stays the same; a changed entry must be seen.
  const CatalogueProblem c = paper_level(7, 3, 4, 0.01, false, 8);
  QpProblem p = c.problem;
  ActiveSetSolver solver(with_elimination(true));
  solver.setup(p.dims(), QpOptions{});
  QpSolution s(p.dims());
  ASSERT_EQ(solver.solve(p, s), QpStatus::solved);
  EXPECT_EQ(solver.last_solve().eliminated_slacks, 0);
  EXPECT_FALSE(solver.last_solve().reused_hessian);
  ASSERT_EQ(solver.solve(p, s, &s.active), QpStatus::solved);
  EXPECT_TRUE(solver.last_solve().reused_hessian);
  p.H()(0, 0) *= 2.0;
  ASSERT_EQ(solver.solve(p, s, &s.active), QpStatus::solved);
  EXPECT_FALSE(solver.last_solve().reused_hessian);
  EXPECT_LE(kkt_scaled(p, s), 1e-8);
  ASSERT_EQ(solver.solve(p, s, &s.active), QpStatus::solved);
  EXPECT_TRUE(solver.last_solve().reused_hessian);
  EXPECT_LE(kkt_scaled(p, s), 1e-8);
}

}  // namespace
}  // namespace hitask::test
