// solve() after setup() never allocates: counted over many cold and warm solves of varied
// sizes, including semi-definite and infeasible problems and QPs solved without their equality
// slacks, and badly scaled QPs solved again equilibrated or without their fixed variables.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "hitask/solvers/active_set_solver.hpp"
#include "qp_catalogue.hpp"
#include "qp_hard_problems.hpp"

namespace hitask::test {
namespace {

TEST(ActiveSetAllocation, TenThousandSolvesAllocateNothing) {
  std::vector<CatalogueProblem> pool = qp_catalogue();  // sizes 0..40, PSD, infeasible
  for (const ScaledProblem& sp : scaled_catalogue())    // solved again equilibrated
    pool.push_back(sp.scaled);
  const QpDims cap = catalogue_capacity(pool);
  // Each problem copied into capacity-sized storage, as a control loop would hold it.
  std::vector<QpProblem> problems;
  for (const CatalogueProblem& c : pool) {
    QpProblem& p = problems.emplace_back(cap);
    p.resize(c.problem.dims());
    p.H() = c.problem.H();
    p.g() = c.problem.g();
    p.C() = c.problem.C();
    p.lbC() = c.problem.lbC();
    p.ubC() = c.problem.ubC();
    p.lb() = c.problem.lb();
    p.ub() = c.problem.ub();
  }
  const DriftingQp drift(anchor_problem(3), 0.02, 100.0, 4);
  QpProblem drifting(cap);
  ActiveSetSolver solver;
  solver.setup(cap, QpOptions{});
  QpSolution s(cap);
  ActiveSet previous(cap);
  int solves = 0;
  int solved = 0;
  int infeasible = 0;
  int proximal = 0;
  int eliminated = 0;
  int equilibrated = 0;
  int fixed_taken_out = 0;
  {
    AllocationScope scope;
    for (int round = 0; solves < 10000; ++round) {
      for (QpProblem& p : problems) {
        const QpStatus st = solver.solve(p, s, (round % 2 == 1) ? &s.active : nullptr);
        solved += st == QpStatus::solved ? 1 : 0;
        infeasible += st == QpStatus::infeasible ? 1 : 0;
        proximal += solver.last_solve().proximal ? 1 : 0;
        eliminated += solver.last_solve().eliminated_slacks > 0 ? 1 : 0;
        equilibrated += solver.last_solve().equilibrated ? 1 : 0;
        fixed_taken_out += solver.last_solve().fixed_taken_out ? 1 : 0;
        ++solves;
      }
      for (int tick = 0; tick < 100; ++tick) {
        drift.write(round * 100 + tick, tick % 2 == 0, drifting);
        solved += solver.solve(drifting, s, &s.active) == QpStatus::solved ? 1 : 0;
        ++solves;
      }
    }
    EXPECT_EQ(scope.count(), 0u) << "allocations in " << solves << " solves";
  }
  EXPECT_GE(solves, 10000);
  EXPECT_GT(solved, 5000);
  EXPECT_GT(infeasible, 100);
  EXPECT_GT(proximal, 100);
  EXPECT_GT(eliminated, 100);  // the reduced QPs of equality slacks were solved too
  EXPECT_GT(equilibrated, 100);
  EXPECT_GT(fixed_taken_out, 100);
}

}  // namespace
}  // namespace hitask::test
