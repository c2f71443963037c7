// BlockSplittingBackend: a QP of independent blocks solved block by block gives the whole QP's
// solution, with its statuses, warm starts, validation and no allocation after the first solve.
#include "hitask/core/block_splitting.hpp"

#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"
#include "qp_catalogue.hpp"

namespace hitask::test {
namespace {

// The QPs `parts` side by side, their variables interleaved by a random permutation (and their
// rows too), so that no block is a contiguous range. variable_of[k][j] and row_of[k][i] say
// where part k's variable j and row i went.
struct Assembled {
  QpProblem problem;
  std::vector<std::vector<int>> variable_of;
  std::vector<std::vector<int>> row_of;
};

Assembled assemble(const std::vector<const QpProblem*>& parts, std::uint32_t seed) {
  int n = 0;
  int m = 0;
  for (const QpProblem* p : parts) {
    n += p->variables();
    m += p->rows();
  }
  std::mt19937 rng(seed);
  std::vector<int> vars(static_cast<std::size_t>(n));
  std::vector<int> rows(static_cast<std::size_t>(m));
  std::iota(vars.begin(), vars.end(), 0);
  std::iota(rows.begin(), rows.end(), 0);
  std::shuffle(vars.begin(), vars.end(), rng);
  std::shuffle(rows.begin(), rows.end(), rng);
  Assembled a;
  a.problem.reserve({n, m});
  QpProblem& q = a.problem;
  int next_var = 0;
  int next_row = 0;
  for (const QpProblem* p : parts) {
    std::vector<int> vo;
    std::vector<int> ro;
    for (int j = 0; j < p->variables(); ++j)
      vo.push_back(vars[static_cast<std::size_t>(next_var++)]);
    for (int i = 0; i < p->rows(); ++i)
      ro.push_back(rows[static_cast<std::size_t>(next_row++)]);
    for (int j = 0; j < p->variables(); ++j) {
      for (int k = 0; k < p->variables(); ++k)
        q.H()(vo[k], vo[j]) = p->H()(k, j);
      for (int i = 0; i < p->rows(); ++i)
        q.C()(ro[i], vo[j]) = p->C()(i, j);
      q.g()(vo[j]) = p->g()(j);
      q.lb()(vo[j]) = p->lb()(j);
      q.ub()(vo[j]) = p->ub()(j);
    }
    for (int i = 0; i < p->rows(); ++i) {
      q.lbC()(ro[i]) = p->lbC()(i);
      q.ubC()(ro[i]) = p->ubC()(i);
    }
    a.variable_of.push_back(vo);
    a.row_of.push_back(ro);
  }
  return a;
}

// Two to six parts for trial `trial`: the paper's level shapes of several sizes (even trials) or
// anchor problems (odd ones).
std::vector<CatalogueProblem> mixed_parts(int trial) {
  std::vector<CatalogueProblem> levels;
  const int count = 2 + trial % 5;
  for (int k = 0; k < count; ++k) {
    levels.push_back(trial % 2 == 0 ? paper_level(3 + (k + trial) % 5, 2 + k % 3, k % 3, 0.01,
                                                  k % 2 == 0, 100u * trial + k)
                                    : anchor_problem(100u * trial + k));
  }
  return levels;
}

double scaled_kkt(const QpProblem& p, const QpSolution& s) {
  return kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers()).scaled();
}

TEST(BlockSplitting, CopiesOfOneLevelGiveCopiesOfItsSolution) {
  // The paper's level shape on 7 joints, four copies side by side: each copy's part of the
  // solution is the single level's solution, multipliers and active set included.
  const CatalogueProblem level = paper_level(7, 6, 4, 0.01, false, 11);
  auto whole = make_backend("active_set");
  whole->setup(level.problem.dims(), QpOptions{});
  QpSolution single(level.problem.dims());
  ASSERT_EQ(whole->solve(level.problem, single), QpStatus::solved);

  const int copies = 4;
  const std::vector<const QpProblem*> parts(copies, &level.problem);
  const Assembled a = assemble(parts, 5);
  auto inner = make_backend("active_set");
  BlockSplittingBackend split(*inner);
  split.setup(a.problem.dims(), QpOptions{});
  QpSolution s(a.problem.dims());
  ASSERT_EQ(split.solve(a.problem, s), QpStatus::solved);
  EXPECT_EQ(split.last_block_count(), copies);
  for (int k = 0; k < copies; ++k) {
    for (int j = 0; j < level.problem.variables(); ++j) {
      const int at = a.variable_of[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)];
      EXPECT_NEAR(s.x()(at), single.x()(j), 1e-12);
      EXPECT_NEAR(s.bound_multipliers()(at), single.bound_multipliers()(j), 1e-9);
      EXPECT_EQ(s.active.bound(at), single.active.bound(j));
    }
    for (int i = 0; i < level.problem.rows(); ++i) {
      const int at = a.row_of[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
      EXPECT_NEAR(s.row_multipliers()(at), single.row_multipliers()(i), 1e-9);
      EXPECT_EQ(s.active.row(at), single.active.row(i));
    }
  }
  EXPECT_NEAR(s.objective, copies * single.objective, 1e-9 * (1.0 + std::abs(s.objective)));
  EXPECT_LE(scaled_kkt(a.problem, s), 1e-9);
}

TEST(BlockSplitting, AgreesWithTheWholeSolveAndMergesCoupledBlocks) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    const std::vector<CatalogueProblem> levels = mixed_parts(trial);
    const int count = static_cast<int>(levels.size());
    std::vector<const QpProblem*> parts;
    for (const CatalogueProblem& c : levels)
      parts.push_back(&c.problem);
    Assembled a = assemble(parts, 7u + trial);
    int expected = count;
    if (trial % 3 == 0 && a.problem.rows() > 0) {
      // A row that also touches a variable of the next part joins the two blocks.
      const int row = a.row_of[0].empty() ? a.row_of[1][0] : a.row_of[0][0];
      a.problem.C()(row, a.variable_of[1][0]) += 0.5;
      a.problem.C()(row, a.variable_of[0][0]) += 0.25;
      --expected;
    }
    auto whole = make_backend("active_set");
    whole->setup(a.problem.dims(), QpOptions{});
    QpSolution reference(a.problem.dims());
    const QpStatus ref_status = whole->solve(a.problem, reference);

    auto inner = make_backend("active_set");
    BlockSplittingBackend split(*inner);
    split.setup(a.problem.dims(), QpOptions{});
    QpSolution s(a.problem.dims());
    const QpStatus status = split.solve(a.problem, s);
    EXPECT_EQ(split.last_block_count(), expected) << trial;
    ASSERT_EQ(status, ref_status) << trial;
    if (status != QpStatus::solved)
      continue;
    EXPECT_LE(scaled_kkt(a.problem, s), 1e-9) << trial;
    EXPECT_NEAR(s.objective, reference.objective, 1e-8 * (1.0 + std::abs(reference.objective)));
    // The solution is unique for definite H: the paper's levels with rho > 0, the anchors.
    EXPECT_LE((s.x() - reference.x()).lpNorm<Eigen::Infinity>(), 1e-7) << trial;
  }
}

TEST(BlockSplitting, AFailedBlockGivesItsStatusAndLeavesTheOthersSolved) {
  const CatalogueProblem good = paper_level(7, 6, 2, 0.01, false, 21);
  const CatalogueProblem bad = infeasible_problem(5, 0, 22);
  const Assembled a = assemble({&good.problem, &bad.problem}, 9);
  auto inner = make_backend("active_set");
  BlockSplittingBackend split(*inner);
  split.setup(a.problem.dims(), QpOptions{});
  QpSolution s(a.problem.dims());
  EXPECT_EQ(split.solve(a.problem, s), QpStatus::infeasible);
  EXPECT_TRUE(s.x().allFinite());
  auto whole = make_backend("active_set");
  whole->setup(good.problem.dims(), QpOptions{});
  QpSolution alone(good.problem.dims());
  ASSERT_EQ(whole->solve(good.problem, alone), QpStatus::solved);
  for (int j = 0; j < good.problem.variables(); ++j)
    EXPECT_NEAR(s.x()(a.variable_of[0][static_cast<std::size_t>(j)]), alone.x()(j), 1e-12);
}

TEST(BlockSplitting, ADefectIsNamedInTheWholeProblem) {
  const CatalogueProblem one = paper_level(5, 3, 2, 0.01, false, 31);
  Assembled a = assemble({&one.problem, &one.problem, &one.problem}, 4);
  const int row = a.row_of[2][1];
  const int col = a.variable_of[2][3];
  a.problem.C()(row, col) = std::nan("");
  auto inner = make_backend("active_set");
  BlockSplittingBackend split(*inner);
  split.setup(a.problem.dims(), QpOptions{});
  QpSolution s(a.problem.dims());
  EXPECT_EQ(split.solve(a.problem, s), QpStatus::invalid_problem);
  const ProblemDefect expected = find_defect(a.problem);
  EXPECT_EQ(s.defect.kind, expected.kind);
  EXPECT_EQ(s.defect.row, row);
  EXPECT_EQ(s.defect.col, col);
  EXPECT_TRUE(s.x().isZero(0.0));
}

// The blocks are found in the dense C: a sparse problem is refused, also over a backend that
// takes the sparse form, and the dense form of it is still split.
TEST(BlockSplitting, FindsTheSparseFormsBlocksInItsPattern) {
  // The same QPs as in AgreesWithTheWholeSolve..., in the sparse form: the blocks come from the
  // pattern and each is solved as its dense copy, so the answers are those of the dense form.
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<CatalogueProblem> levels = mixed_parts(trial);
    std::vector<const QpProblem*> parts;
    for (const CatalogueProblem& c : levels)
      parts.push_back(&c.problem);
    const Assembled a = assemble(parts, 7u + trial);
    const QpProblem sparse = sparse_form(a.problem);
    auto dense_inner = make_backend("active_set");
    auto sparse_inner = make_backend("active_set");
    BlockSplittingBackend dense_split(*dense_inner);
    BlockSplittingBackend sparse_split(*sparse_inner);
    EXPECT_TRUE(sparse_split.takes_sparse());
    dense_split.setup(a.problem.dims(), QpOptions{});
    sparse_split.setup(a.problem.dims(), QpOptions{});
    QpSolution d(a.problem.dims());
    QpSolution s(a.problem.dims());
    const QpStatus expected = dense_split.solve(a.problem, d);
    EXPECT_EQ(sparse_split.solve(sparse, s), expected) << trial;
    EXPECT_EQ(sparse_split.last_block_count(), dense_split.last_block_count()) << trial;
    EXPECT_EQ(s.x(), d.x()) << trial;
    EXPECT_EQ(s.row_multipliers(), d.row_multipliers()) << trial;
    if (is_usable(expected)) {
      EXPECT_LE(scaled_kkt(a.problem, s), 1e-9) << trial;
    }
  }
}

TEST(BlockSplitting, JoinsBlocksThatAnExplicitZeroOfThePatternLinks) {
  // A stored zero links two parts in the sparse form (the pattern is what can be nonzero); the
  // answer is still the dense form's, from one block instead of two.
  const CatalogueProblem one = paper_level(5, 3, 2, 0.01, false, 31);
  const Assembled a = assemble({&one.problem, &one.problem}, 5);
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> H = a.problem.H().sparseView();
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> C = a.problem.C().sparseView();
  const int row = a.row_of[0][0];
  const int col = a.variable_of[1][0];
  C.coeffRef(row, col) = 0.0;  // an explicit zero of the pattern
  C.makeCompressed();
  QpProblem sparse(a.problem.dims(),
                   SparseCapacity{static_cast<int>(H.nonZeros()), static_cast<int>(C.nonZeros())});
  sparse.set_sparse(H, C);
  sparse.g() = a.problem.g();
  sparse.lbC() = a.problem.lbC();
  sparse.ubC() = a.problem.ubC();
  sparse.lb() = a.problem.lb();
  sparse.ub() = a.problem.ub();
  for (const std::string& name : available_backends()) {
    if (name != "active_set" && name != "sparse_ldl_ip")
      continue;  // the backends with fresh instances
    SCOPED_TRACE(name);
    auto inner = make_backend(name);
    auto reference = make_backend("active_set");
    BlockSplittingBackend split(*inner);
    split.setup(a.problem.dims(), QpOptions{});
    reference->setup(a.problem.dims(), QpOptions{});
    QpSolution s(a.problem.dims());
    QpSolution whole(a.problem.dims());
    ASSERT_EQ(reference->solve(a.problem, whole), QpStatus::solved);
    ASSERT_EQ(split.solve(sparse, s), QpStatus::solved);
    EXPECT_EQ(split.last_block_count(), 1);
    EXPECT_LE((s.x() - whole.x()).lpNorm<Eigen::Infinity>(), 1e-8);
    EXPECT_LE(scaled_kkt(a.problem, s), 1e-8);
  }
}

TEST(BlockSplitting, GivesASparseQpToAWholeWithoutFreshInstancesOnlyIfItTakesIt) {
  // Ipopt and NLopt have no fresh instances: they solve the QP whole, as it is, and refuse
  // its sparse form like any dense-only backend does.
  const CatalogueProblem one = paper_level(5, 3, 2, 0.01, false, 31);
  const Assembled a = assemble({&one.problem, &one.problem}, 5);
  const QpProblem sparse = sparse_form(a.problem);
  for (const std::string& name : available_backends()) {
    SCOPED_TRACE(name);
    auto inner = make_backend(name);
    BlockSplittingBackend split(*inner);
    split.setup(a.problem.dims(), QpOptions{});
    QpSolution s(a.problem.dims());
    const QpStatus status = split.solve(sparse, s);
    if (inner->fresh_instance() != nullptr || inner->takes_sparse()) {
      EXPECT_TRUE(is_usable(status)) << to_string(status);
    } else {
      EXPECT_EQ(status, QpStatus::invalid_problem);
      EXPECT_EQ(s.defect.kind, DefectKind::form_not_taken);
      EXPECT_TRUE(s.x().isZero(0.0));
    }
  }
}

TEST(BlockSplitting, WarmStartsAndNoAllocationAfterTheFirstSolve) {
  // A drifting cell of three levels: after the first solve (which sets up the blocks'
  // solvers) thousands of warm-started solves allocate nothing and stay solved.
  const CatalogueProblem level = paper_level(7, 6, 4, 0.01, false, 41);
  Assembled a = assemble({&level.problem, &level.problem, &level.problem}, 8);
  auto inner = make_backend("active_set");
  BlockSplittingBackend split(*inner);
  split.setup(a.problem.dims(), QpOptions{});
  QpSolution s(a.problem.dims());
  ASSERT_EQ(split.solve(a.problem, s), QpStatus::solved);
  const int cold_iterations = s.iterations;
  ASSERT_EQ(split.solve(a.problem, s, &s.active), QpStatus::solved);
  EXPECT_LT(s.iterations, cold_iterations);  // the warm start is the answer

  const Eigen::VectorXd lbC = a.problem.lbC();
  const Eigen::VectorXd ubC = a.problem.ubC();
  int solved = 0;
  const int solves = 3000;
  {
    AllocationScope scope;
    for (int k = 0; k < solves; ++k) {
      const double shift = 0.05 * std::sin(0.01 * k);
      for (int i = 0; i < a.problem.rows(); ++i) {
        a.problem.lbC()(i) = lbC(i) + shift;
        a.problem.ubC()(i) = ubC(i) + shift;
      }
      solved += split.solve(a.problem, s, &s.active) == QpStatus::solved ? 1 : 0;
    }
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_EQ(split.last_block_count(), 3);
  EXPECT_GT(solved, solves * 9 / 10);
}

}  // namespace
}  // namespace hitask::test
