// Copyright (c) hitask contributors. BSD-3-Clause.
// The in-house solver on large QPs with a diagonal H and sparse rows (a workcell's levels):
// there the products of rows run over their nonzeros, the warm start is loaded in the order of
// the members' first columns, and the working set's factor skips the zeros of its profile
// (ActiveSetSettings::sparse_rows_from). The answers must be those of the dense products: the
// known optimum, the KKT conditions, the same x on warm-started drifting sequences, and no
// allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "allocation_counter.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/active_set_solver.hpp"
#include "qp_catalogue.hpp"
#include "qp_workcell.hpp"

namespace hitask::test {
namespace {

ActiveSetSettings dense_products() {
  ActiveSetSettings s;
  s.sparse_rows_from = 1 << 30;  // never: every product over whole rows
  return s;
}

double kkt(const QpProblem& p, const QpSolution& s) {
  return kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers()).scaled();
}

std::vector<WorkcellSpec> specs() {
  std::vector<WorkcellSpec> out;
  const auto add = [&out](int arms, bool coupling, bool singular, double rho, int duplicates,
                          std::uint32_t seed) {
    WorkcellSpec spec;
    spec.arms = arms;
    spec.coupling = coupling;
    spec.singular_arms = singular;
    spec.rho = rho;
    spec.duplicates = duplicates;
    spec.seed = seed;
    out.push_back(spec);
  };
  add(4, true, false, 0.01, 2, 1);   // 52 variables: just past the default threshold
  add(8, false, false, 0.01, 0, 2);  // independent arms
  add(8, true, true, 0.01, 3, 3);    // singular arms: proximal iterations
  add(16, true, false, 0.0, 2, 4);   // rho = 0 everywhere
  add(16, true, false, 0.01, 6, 5);  // rank-deficient C
  // One row per arm, like a level of force tasks: every joint column is in one row only, and
  // only the bounds on the joints link it to other constraints.
  add(16, false, false, 0.01, 0, 6);
  out.back().task_rows = 1;
  out.back().hard_rows = 0;
  return out;
}

TEST(ActiveSetSparseRows, WorkcellLevelsReachTheirOptimumAndAgreeWithDenseProducts) {
  for (const WorkcellSpec& spec : specs()) {
    const CatalogueProblem c = workcell_level(spec);
    SCOPED_TRACE(c.name);
    ASSERT_GE(c.problem.variables(), ActiveSetSettings{}.sparse_rows_from);
    ActiveSetSolver sparse;
    ActiveSetSolver dense(dense_products());
    sparse.setup(c.problem.dims(), QpOptions{});
    dense.setup(c.problem.dims(), QpOptions{});
    QpSolution s(c.problem.dims());
    QpSolution d(c.problem.dims());
    ASSERT_EQ(sparse.solve(c.problem, s), QpStatus::solved);
    ASSERT_EQ(dense.solve(c.problem, d), QpStatus::solved);
    EXPECT_LE(kkt(c.problem, s), 1e-9);
    EXPECT_NEAR(s.objective, c.objective, 1e-8 * (1.0 + std::abs(c.objective)));
    EXPECT_NEAR(s.objective, d.objective, 1e-9 * (1.0 + std::abs(d.objective)));
    if (c.unique) {
      const double scale = 1.0 + c.x_star.lpNorm<Eigen::Infinity>();
      EXPECT_LE((s.x() - c.x_star).lpNorm<Eigen::Infinity>(), 1e-8 * scale);
      EXPECT_LE((s.x() - d.x()).lpNorm<Eigen::Infinity>(), 1e-9 * scale);
    }
    // A warm start from the optimum's own active set is loaded in column order and is optimal
    // as it stands.
    QpSolution w(c.problem.dims());
    ASSERT_EQ(sparse.solve(c.problem, w, &s.active), QpStatus::solved);
    EXPECT_LE(kkt(c.problem, w), 1e-9);
    EXPECT_LE(w.iterations, 1);
  }
}

TEST(ActiveSetSparseRows, WarmStartedDriftingSequencesMatchDenseProductsAndAllocateNothing) {
  for (WorkcellSpec spec : specs()) {
    spec.duplicates = 0;  // drifting bounds would part a row from its copy: infeasible
    const CatalogueProblem c = workcell_level(spec);
    SCOPED_TRACE(c.name);
    const QpDims dims = c.problem.dims();
    // Drifting g, and on two ticks of three rows of C rescaled with their bounds (the same
    // feasible set, new matrices): the working set changes from tick to tick, so members enter
    // and leave the factor (its profile kept through removals).
    std::vector<QpProblem> ticks;
    for (int t = 0; t < 60; ++t) {
      QpProblem& p = ticks.emplace_back(c.problem);
      for (int j = 0; j < dims.variables; ++j)
        p.g()(j) += 0.3 * std::sin(0.15 * t + 0.7 * j) * (1.0 + std::abs(p.g()(j)));
      if (t % 3 == 0)
        continue;
      for (int i = 0; i < dims.rows; ++i) {
        const double f = 1.0 + 0.2 * std::sin(0.1 * t + 1.3 * i);
        p.C().row(i) *= f;
        p.lbC()(i) *= f;
        p.ubC()(i) *= f;
      }
    }
    ActiveSetSolver sparse;
    ActiveSetSolver dense(dense_products());
    sparse.setup(dims, QpOptions{});
    dense.setup(dims, QpOptions{});
    QpSolution s(dims);
    QpSolution d(dims);
    ActiveSet previous_sparse(dims);
    ActiveSet previous_dense(dims);
    int compared = 0;
    int changes = 0;
    int dense_changes = 0;
    for (int round = 0; round < 2; ++round) {
      AllocationScope scope;
      for (const QpProblem& p : ticks) {
        const QpStatus st = sparse.solve(p, s, compared > 0 ? &previous_sparse : nullptr);
        const QpStatus sd = dense.solve(p, d, compared > 0 ? &previous_dense : nullptr);
        ASSERT_EQ(st, QpStatus::solved) << "tick " << compared;
        ASSERT_EQ(sd, QpStatus::solved) << "tick " << compared;
        {
          EXPECT_LE(kkt(p, s), 1e-8);
          EXPECT_NEAR(s.objective, d.objective, 1e-8 * (1.0 + std::abs(d.objective)));
          if (c.unique) {
            EXPECT_LE((s.x() - d.x()).lpNorm<Eigen::Infinity>(),
                      1e-8 * (1.0 + d.x().lpNorm<Eigen::Infinity>()));
          }
        }
        changes += s.iterations;
        dense_changes += d.iterations;
        previous_sparse = s.active;
        previous_dense = d.active;
        ++compared;
      }
      // The first round sizes nothing either: setup() did.
      EXPECT_EQ(scope.count(), 0u) << "round " << round;
    }
    EXPECT_GT(changes, 0);  // the working set did move
    // The warm start loaded in column order, with the products it skips, is as good as the one
    // loaded in index order: a wrong product would cost the iteration many more changes.
    EXPECT_LE(changes, dense_changes + dense_changes / 10);
  }
}

}  // namespace
}  // namespace hitask::test
