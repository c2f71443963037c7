// The resolver's sparse level QPs (ResolverOptions::sparse_levels): for a backend that takes
// the sparse form, every level QP is the one the dense builder makes, held on the tasks'
// declared pattern; the pattern follows a task's new subspace; a row that breaks its task's
// declared pattern stops the cycle; and the real sparse backend runs the cascade without
// allocating.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hitask/core/block_splitting.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/solvers/active_set_solver.hpp"
#include "hitask/solvers/sparse_ldl_ip_solver.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "support/allocation_counter.hpp"
#include "workcell_cell.hpp"

namespace hitask {
namespace {

using test::Cell;

// Keeps a dense copy of every QP it is given (allocates: a test probe) and solves that copy
// with the active set, so that runs fed the sparse and the dense form solve the same numbers.
struct Seen {
  std::vector<QpProblem> problems;  // dense copies
  std::vector<QpForm> forms;
  std::vector<long> stored;  // entries of C stored in the sparse form (its pattern's size)
};

class FormProbe final : public QpBackend {
 public:
  FormProbe(bool sparse, Seen* seen) : sparse_(sparse), seen_(seen) {}

  std::string_view name() const noexcept override { return "form_probe"; }
  void setup(QpDims capacity, const QpOptions& options) override {
    solver_.setup(capacity, options);
  }
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start) noexcept override {
    seen_->problems.push_back(problem.to_dense());
    seen_->forms.push_back(problem.form());
    seen_->stored.push_back(problem.is_sparse() ? problem.sparse_C().nonZeros() : -1);
    return solver_.solve(seen_->problems.back(), solution, warm_start);
  }
  QpDims capacity() const noexcept override { return solver_.capacity(); }
  bool takes_sparse() const noexcept override { return sparse_; }

 private:
  bool sparse_;
  Seen* seen_;
  ActiveSetSolver solver_;
};

bool same_problem(const QpProblem& a, const QpProblem& b) {
  return a.dims() == b.dims() && a.H() == b.H() && a.g() == b.g() && a.C() == b.C() &&
         a.lbC() == b.lbC() && a.ubC() == b.ubC() && a.lb() == b.lb() && a.ub() == b.ub();
}

// Two cells of `arms`, one whose backend takes the sparse form, driven by the same inputs.
struct ProbedPair {
  Seen dense_seen, sparse_seen;
  Cell dense, sparse;

  ProbedPair(int arms, bool coupled)
      : dense(arms, false, std::make_unique<FormProbe>(false, &dense_seen), coupled),
        sparse(arms, false, std::make_unique<FormProbe>(true, &sparse_seen), coupled) {}

  // `cycles` closed-loop cycles; returns the number of level QPs whose forms differ in content.
  int run(int arms, int cycles) {
    test::ClosedLoop loop(arms, dense.resolver->options().period);
    Eigen::VectorXd qd_dense(7 * arms), qd_sparse(7 * arms);
    int different = 0;
    for (int cycle = 0; cycle < cycles; ++cycle) {
      dense_seen.problems.clear();
      sparse_seen.problems.clear();
      const ResolverReport& a = dense.resolver->resolve(loop.q, loop.q_v, loop.prev, qd_dense);
      const ResolverReport& b = sparse.resolver->resolve(loop.q, loop.q_v, loop.prev, qd_sparse);
      EXPECT_EQ(a.outcome, ResolveOutcome::ok) << "cycle " << cycle;
      EXPECT_EQ(b.outcome, a.outcome) << "cycle " << cycle;
      const auto& d = dense_seen.problems;
      const auto& s = sparse_seen.problems;
      EXPECT_EQ(s.size(), d.size()) << "cycle " << cycle;
      for (std::size_t k = 0; k < std::min(d.size(), s.size()); ++k)
        different += same_problem(d[k], s[k]) ? 0 : 1;
      EXPECT_EQ(qd_sparse, qd_dense) << "cycle " << cycle;
      loop.step(qd_dense);
    }
    return different;
  }
};

TEST(SparseLevels, HoldTheDenseBuildersLevelQpsOnTheTasksPattern) {
  for (const bool coupled : {false, true}) {
    SCOPED_TRACE(coupled ? "coupled" : "decoupled");
    const int arms = 2;
    ProbedPair pair(arms, coupled);
    EXPECT_EQ(pair.run(arms, 200), 0);
    ASSERT_FALSE(pair.sparse_seen.forms.empty());
    for (QpForm form : pair.sparse_seen.forms)
      EXPECT_EQ(form, QpForm::sparse);
    for (QpForm form : pair.dense_seen.forms)
      EXPECT_EQ(form, QpForm::dense);
  }
}

TEST(SparseLevels, StoreOnlyTheEntriesTheTasksCanTouch) {
  // One cycle of a 4-arm cell. Level 1 holds each arm's force row: 7 joints of its arm (K is
  // diagonal) and its slack; no frozen rows; any torque rows K's diagonal (a diagonal K makes
  // the torque limits bounds on qd_v: none here).
  const int arms = 4;
  const int n = 7 * arms;
  Seen seen;
  Cell cell(arms, false, std::make_unique<FormProbe>(true, &seen), false);
  test::ClosedLoop loop(arms, cell.resolver->options().period);
  Eigen::VectorXd qd(n);
  ASSERT_EQ(cell.resolver->resolve(loop.q, loop.q_v, loop.prev, qd).outcome, ResolveOutcome::ok);
  ASSERT_EQ(seen.problems.size(), 4u);
  const int torque_rows = seen.problems[0].rows() - arms;
  EXPECT_EQ(seen.stored[0], arms * 7 + arms + torque_rows);
  for (std::size_t level = 1; level < seen.problems.size(); ++level) {
    const QpProblem& dense = seen.problems[level];
    // Stored entries are the pattern: at least the nonzeros, a small part of m x n.
    EXPECT_GE(seen.stored[level], (dense.C().array() != 0.0).count()) << "level " << level + 1;
    EXPECT_LT(seen.stored[level], dense.rows() * dense.variables() / 4) << "level " << level + 1;
  }
}

TEST(SparseLevels, FollowATasksNewSubspace) {
  // Arm 1's joint task moved from its 7 joints to 3 of them mid-run (fewer rows), then to 3
  // others (the same count, another pattern): both cells rebuild; their QPs stay equal.
  const int arms = 2;
  ProbedPair pair(arms, false);
  EXPECT_EQ(pair.run(arms, 20), 0);
  const auto select = [](std::initializer_list<int> rows) {
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), 7);
    int i = 0;
    for (int r : rows)
      S(i++, r) = 1.0;
    return S;
  };
  const auto set_subspace = [&](const Eigen::MatrixXd& S) {
    for (Cell* cell : {&pair.dense, &pair.sparse}) {
      Task* task = cell->resolver->level(3).tasks[0];
      ASSERT_EQ(task->full_dimension(), 14);  // the joint task of arm 1 selects from all joints
      Eigen::MatrixXd full = Eigen::MatrixXd::Zero(S.rows(), 14);
      full.leftCols(7) = S;
      task->set_subspace(full);
    }
  };
  set_subspace(select({0, 2, 4}));
  EXPECT_EQ(pair.run(arms, 20), 0);
  set_subspace(select({1, 3, 5}));
  EXPECT_EQ(pair.run(arms, 20), 0);
}

// A task that declares a pattern of joint 0 only but whose rows reach joint 1: a sparse level
// would drop that entry.
class UnderdeclaredTask final : public Task {
 public:
  explicit UnderdeclaredTask(double reach) : Task("underdeclared", 1), reach_(reach) {}
  std::string_view type() const override { return "underdeclared"; }
  void jacobian_pattern(const TaskStructureContext&,
                        Eigen::Ref<JacobianPattern> pattern) const override {
    pattern.setConstant(false);
    pattern(0, 0) = true;
  }

 protected:
  void evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override {
    sigma(0) = context.q_v(0);
    jacobian.setZero();
    jacobian(0, 0) = 1.0;
    jacobian(0, 1) = reach_;
  }

 private:
  double reach_;
};

TEST(SparseLevels, RefuseACycleWhoseRowsLeaveTheirDeclaredPattern) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  const KdlRobot robot = KdlRobot::builtin("lbr4");
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(7, 7);
  for (const double reach : {0.0, 0.5}) {
    UnderdeclaredTask task(reach);
    JointPositionTask centre("centre", 7);
    centre.set_target(Eigen::VectorXd::Zero(7));
    Task* tasks[] = {&task, &centre};
    Resolver resolver(robot, K, TaskHierarchy(tasks), std::make_unique<SparseLdlIpSolver>());
    ASSERT_TRUE(resolver.level_backend(0).takes_sparse());
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.3);
    Eigen::VectorXd qd = Eigen::VectorXd::Constant(7, 7.0);
    const ResolverReport& report = resolver.resolve(q, q, Eigen::VectorXd::Zero(7), qd);
    if (reach == 0.0) {
      EXPECT_EQ(report.outcome, ResolveOutcome::ok);
      continue;
    }
    EXPECT_EQ(report.outcome, ResolveOutcome::invalid_input);
    EXPECT_EQ(report.failed_level, 0);
    EXPECT_TRUE(qd.allFinite());
    EXPECT_LE(qd.lpNorm<Eigen::Infinity>(), 1e-12);  // the safe command at rest
    // The same task behind a dense-form backend is solved: only a sparse level needs the
    // declared pattern.
    ResolverOptions dense;
    dense.sparse_levels = false;
    Resolver plain(robot, K, TaskHierarchy(tasks), std::make_unique<SparseLdlIpSolver>(), dense);
    EXPECT_EQ(plain.resolve(q, q, Eigen::VectorXd::Zero(7), qd).outcome, ResolveOutcome::ok);
  }
}

TEST(SparseLevels, SparseAndDenseFormsGiveTheSparseBackendTheSameCommands) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  const int arms = 2;
  for (const bool coupled : {false, true}) {
    SCOPED_TRACE(coupled ? "coupled" : "decoupled");
    Cell sparse(arms, false, "sparse_ldl_ip", coupled);
    Cell dense(arms, false, std::make_unique<SparseLdlIpSolver>(), coupled);
    // The same backend, fed dense level QPs.
    ResolverOptions options = dense.resolver->options();
    options.sparse_levels = false;
    dense.resolver =
        std::make_unique<Resolver>(dense.robot, dense.stack.stiffness, dense.stack.levels,
                                   std::make_unique<SparseLdlIpSolver>(), options);
    ASSERT_TRUE(sparse.resolver->level_backend(0).takes_sparse());
    test::ClosedLoop loop(arms, sparse.resolver->options().period);
    Eigen::VectorXd a(7 * arms), b(7 * arms);
    double largest_solved = 0.0;  // cycles whose levels are all `solved` in both
    double largest_other = 0.0;
    int other = 0;
    const int cycles = 200;
    for (int cycle = 0; cycle < cycles; ++cycle) {
      const ResolverReport& ra = sparse.resolver->resolve(loop.q, loop.q_v, loop.prev, a);
      const ResolverReport& rb = dense.resolver->resolve(loop.q, loop.q_v, loop.prev, b);
      ASSERT_EQ(ra.outcome, ResolveOutcome::ok);
      ASSERT_EQ(rb.outcome, ResolveOutcome::ok);
      bool all_solved = true;
      for (std::size_t l = 0; l < ra.levels.size(); ++l) {
        all_solved = all_solved && ra.levels[l].status == QpStatus::solved &&
                     rb.levels[l].status == QpStatus::solved;
      }
      const double gap = (a - b).lpNorm<Eigen::Infinity>();
      (all_solved ? largest_solved : largest_other) =
          std::max(all_solved ? largest_solved : largest_other, gap);
      other += all_solved ? 0 : 1;
      loop.step(a);
    }
    // The two forms differ in the entries that happen to be zero in a cycle (the dense form's
    // pattern is its nonzeros): another ordering of the same KKT system. Where the polish puts
    // both answers on their vertex they agree to rounding; the lowest level of the coupled cell
    // at its degenerate vertex (solved_inaccurate, docs/solvers.md) keeps the iteration's answer,
    // within about mu of the vertex in either form.
    EXPECT_LE(largest_solved, 1e-8);
    EXPECT_LE(largest_other, 1e-5);
    if (!coupled) {
      EXPECT_EQ(other, 0);  // every level solved: the commands agree to rounding throughout
    }
  }
}

TEST(SparseLevels, SplitIntoTheArmsFromThePattern) {
  // With split_blocks the block splitter takes the sparse form: it finds the arms from the
  // pattern (no pass over a dense m x n) and solves each arm's dense copy, as from dense levels.
  const int arms = 4;
  Cell sparse(arms, true);
  Cell dense(arms, true);
  ResolverOptions options = dense.resolver->options();
  options.sparse_levels = false;
  dense.resolver = std::make_unique<Resolver>(
      dense.robot, dense.stack.stiffness, dense.stack.levels, make_backend("active_set"), options);
  ASSERT_TRUE(sparse.resolver->level_backend(0).takes_sparse());
  test::ClosedLoop loop(arms, sparse.resolver->options().period);
  Eigen::VectorXd a(7 * arms), b(7 * arms);
  for (int cycle = 0; cycle < 200; ++cycle) {
    ASSERT_EQ(sparse.resolver->resolve(loop.q, loop.q_v, loop.prev, a).outcome, ResolveOutcome::ok);
    ASSERT_EQ(dense.resolver->resolve(loop.q, loop.q_v, loop.prev, b).outcome, ResolveOutcome::ok);
    for (int level = 0; level < sparse.resolver->level_count(); ++level) {
      const auto& split =
          dynamic_cast<BlockSplittingBackend&>(sparse.resolver->level_backend(level));
      EXPECT_EQ(split.last_block_count(), arms) << "cycle " << cycle << " level " << level + 1;
    }
    ASSERT_EQ(a, b) << "cycle " << cycle;  // the same blocks, the same dense copies
    loop.step(a);
  }
  test::AllocationScope scope;
  for (int cycle = 0; cycle < 500; ++cycle) {
    sparse.resolver->resolve(loop.q, loop.q_v, loop.prev, a);
    loop.step(a);
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(SparseLevels, RunTheSparseBackendsCascadeWithoutAllocating) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  const int arms = 2;
  Cell cell(arms, false, "sparse_ldl_ip", true);
  ASSERT_TRUE(cell.resolver->level_backend(0).takes_sparse());
  test::ClosedLoop loop(arms, cell.resolver->options().period);
  Eigen::VectorXd qd(7 * arms);
  for (int cycle = 0; cycle < 5; ++cycle) {  // the first solve of each pattern analyses it
    ASSERT_EQ(cell.resolver->resolve(loop.q, loop.q_v, loop.prev, qd).outcome, ResolveOutcome::ok);
    loop.step(qd);
  }
  test::AllocationScope scope;
  int ok = 0;
  for (int cycle = 0; cycle < 2000; ++cycle) {
    ok += cell.resolver->resolve(loop.q, loop.q_v, loop.prev, qd).outcome == ResolveOutcome::ok;
    loop.step(qd);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(ok, 2000);
}

}  // namespace
}  // namespace hitask
