// ResolverOptions::equality_slacks: a level's equality rows (all of them, or those on a single
// joint) move into the objective (their slack is a_r qd_v - sd_r), the rest of the level's QP is
// the paper's. The minimizer is the same, so the command and every level's slack must match the
// paper's form, on a smaller QP.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "dh_robot.hpp"
#include "hitask/core/resolver.hpp"
#include "resolver_test_support.hpp"

namespace hitask {
namespace {

using test::LinearTask;

constexpr int kDof = 7;

// Level 1: a one-row band (inequality); level 2: three targets; level 3: a target row and a band
// row together (mixed); level 4: every joint to zero. The tasks' rows are random but fixed.
struct MixedStack {
  MixedStack()
      : band("band", random(1, 1)),
        targets("targets", random(2, 3)),
        mixed_target("mixed_target", random(3, 1)),
        mixed_band("mixed_band", random(4, 1)),
        posture("posture", Eigen::MatrixXd::Identity(kDof, kDof)) {
    band.set_bounds(Eigen::VectorXd::Constant(1, -0.05), Eigen::VectorXd::Constant(1, 0.05));
    band.set_gain(100.0);
    targets.set_target(Eigen::VectorXd::Constant(3, 0.3));
    targets.set_gain(3.0);
    mixed_target.set_target(Eigen::VectorXd::Constant(1, -0.2));
    mixed_target.set_gain(3.0);
    mixed_band.set_bounds(Eigen::VectorXd::Constant(1, 0.1), Eigen::VectorXd::Constant(1, 0.4));
    mixed_band.set_gain(3.0);
    posture.set_target(Eigen::VectorXd::Zero(kDof));
    posture.set_gain(0.3);
  }
  static Eigen::MatrixXd random(unsigned seed, int rows) {
    std::mt19937 rng(seed);
    return test::random_matrix(rng, rows, kDof);
  }
  std::vector<TaskLevel> levels() {
    return {{"band", {&band}},
            {"targets", {&targets}},
            {"mixed", {&mixed_target, &mixed_band}},
            {"posture", {&posture}}};
  }
  LinearTask band, targets, mixed_target, mixed_band, posture;
};

ResolverOptions options_with(EqualitySlacks mode, double rho) {
  ResolverOptions options;
  options.rho = rho;
  options.equality_slacks = mode;
  return options;
}

// The mixed stack on the LBR IV model (K = 200 I), in the paper's form or without the equality
// rows' slacks. Owns what its resolver points to.
struct MixedCascade {
  MixedCascade(QpBackend& backend, EqualitySlacks mode, double rho)
      : robot(test::lbr4_dh()),
        resolver(robot, 200.0 * Eigen::MatrixXd::Identity(kDof, kDof), stack.levels(), backend,
                 options_with(mode, rho)) {}
  test::DhRobot robot;
  MixedStack stack;
  Resolver resolver;
};

// Runs the paper's form and the eliminated form on the same states (the arm follows the paper
// form's command) and compares commands and slacks cycle by cycle.
void expect_same_cascade(EqualitySlacks mode, double rho, double command_tolerance, int cycles) {
  REQUIRE_DEFAULT_BACKEND(backend_paper);
  REQUIRE_DEFAULT_BACKEND(backend_eliminated);
  MixedCascade paper_form(*backend_paper, EqualitySlacks::keep, rho);
  MixedCascade eliminated_form(*backend_eliminated, mode, rho);
  Resolver& paper = paper_form.resolver;
  Resolver& eliminated = eliminated_form.resolver;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(kDof, 0.2);
  Eigen::VectorXd q_v = q;
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(kDof);
  Eigen::VectorXd qd_paper(kDof), qd_eliminated(kDof);
  double largest = 0.0;
  for (int cycle = 0; cycle < cycles; ++cycle) {
    const ResolverReport& a = paper.resolve(q, q_v, prev, qd_paper);
    const ResolverReport& b = eliminated.resolve(q, q_v, prev, qd_eliminated);
    ASSERT_EQ(a.outcome, ResolveOutcome::ok) << "cycle " << cycle << "\n" << a.summary();
    ASSERT_EQ(b.outcome, ResolveOutcome::ok) << "cycle " << cycle << "\n" << b.summary();
    if (command_tolerance > 0.0) {
      ASSERT_LE((qd_paper - qd_eliminated).lpNorm<Eigen::Infinity>(), command_tolerance)
          << "cycle " << cycle;
    }
    for (std::size_t i = 0; i < a.levels.size(); ++i) {
      // The optimal slack is unique (the objective is strictly convex in s) even when qd_v is
      // not (rho = 0).
      ASSERT_EQ(a.levels[i].rows, b.levels[i].rows);
      ASSERT_LE((a.levels[i].slack() - b.levels[i].slack()).lpNorm<Eigen::Infinity>(), 1e-6)
          << "cycle " << cycle << ", level " << i + 1;
    }
    largest = std::max(largest, qd_paper.lpNorm<Eigen::Infinity>());
    q_v += 0.002 * qd_paper;
    q += 0.5 * (q_v - q);
    prev = qd_paper;
  }
  EXPECT_GT(largest, 0.01);  // the stack moves the arm: equal commands of a still arm prove little
}

TEST(ResolverEqualitySlacks, SameCommandAndSlacksAsThePapersForm) {
  expect_same_cascade(EqualitySlacks::all, 0.01, 1e-7, 500);
  expect_same_cascade(EqualitySlacks::single_joint, 0.01, 1e-7, 500);
}

TEST(ResolverEqualitySlacks, SameSlacksWithoutRegularization) {
  // rho = 0: both forms are only semi-definite (the proximal iterations); qd_v is not unique.
  expect_same_cascade(EqualitySlacks::all, 0.0, 0.0, 200);
  expect_same_cascade(EqualitySlacks::single_joint, 0.0, 0.0, 200);
}

TEST(ResolverEqualitySlacks, EqualityRowsLeaveTheLevelQp) {
  REQUIRE_DEFAULT_BACKEND(backend);
  MixedCascade cascade(*backend, EqualitySlacks::all, 0.01);
  Resolver& resolver = cascade.resolver;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(kDof, 0.2);
  Eigen::VectorXd qd(kDof);
  const ResolverReport& report = resolver.resolve(q, q, Eigen::VectorXd::Zero(kDof), qd);
  ASSERT_EQ(report.outcome, ResolveOutcome::ok) << report.summary();
  // Variables: qd_v plus one slack per inequality row.
  EXPECT_EQ(resolver.level_solution(0).x().size(), kDof + 1);
  EXPECT_EQ(resolver.level_solution(1).x().size(), kDof);
  EXPECT_EQ(resolver.level_solution(2).x().size(), kDof + 1);
  EXPECT_EQ(resolver.level_solution(3).x().size(), kDof);
  // Rows: the inequality rows, then every row of the levels above (frozen).
  EXPECT_EQ(report.levels[0].qp_rows, 1);
  EXPECT_EQ(report.levels[1].qp_rows, 1);
  EXPECT_EQ(report.levels[2].qp_rows, 1 + 3 + 1);
  EXPECT_EQ(report.levels[3].qp_rows, 2 + 3 + 1);
  // The report still carries every row's slack; an eliminated row's is a_r qd_v - sd_r.
  ASSERT_EQ(report.levels[3].slack().size(), kDof);
  const Eigen::VectorXd slack =
      resolver.task_matrix(3) * resolver.level_solution(3).x().head(kDof) - resolver.rate_lower(3);
  EXPECT_LE((report.levels[3].slack() - slack).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_GT(slack.norm(), 1e-3);  // posture conflicts with the levels above
}

TEST(ResolverEqualitySlacks, SingleJointRowsAloneLeaveTheLevelQp) {
  REQUIRE_DEFAULT_BACKEND(backend);
  MixedCascade cascade(*backend, EqualitySlacks::single_joint, 0.01);
  Resolver& resolver = cascade.resolver;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(kDof, 0.2);
  Eigen::VectorXd qd(kDof);
  const ResolverReport& report = resolver.resolve(q, q, Eigen::VectorXd::Zero(kDof), qd);
  ASSERT_EQ(report.outcome, ResolveOutcome::ok) << report.summary();
  // The random rows are on every joint and keep their slacks, equality or not; the posture
  // rows (one joint each) give theirs up.
  EXPECT_EQ(resolver.level_solution(0).x().size(), kDof + 1);
  EXPECT_EQ(resolver.level_solution(1).x().size(), kDof + 3);
  EXPECT_EQ(resolver.level_solution(2).x().size(), kDof + 2);
  EXPECT_EQ(resolver.level_solution(3).x().size(), kDof);
  EXPECT_EQ(report.levels[3].qp_rows, 1 + 3 + 2);
  const Eigen::VectorXd slack =
      resolver.task_matrix(3) * resolver.level_solution(3).x().head(kDof) - resolver.rate_lower(3);
  EXPECT_LE((report.levels[3].slack() - slack).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_GT(slack.norm(), 1e-3);
}

// Forwards to a backend and keeps the options it was set up with (no fresh_instance(): the
// resolver sets this one backend up for every level).
class OptionsRecorder final : public QpBackend {
 public:
  explicit OptionsRecorder(QpBackend& inner) : inner_(inner) {}
  std::string_view name() const noexcept override { return inner_.name(); }
  void setup(QpDims capacity, const QpOptions& options) override {
    options_ = options;
    inner_.setup(capacity, options);
  }
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start) noexcept override {
    return inner_.solve(problem, solution, warm_start);
  }
  QpDims capacity() const noexcept override { return inner_.capacity(); }
  const QpOptions& options() const { return options_; }

 private:
  QpBackend& inner_;
  QpOptions options_;
};

TEST(ResolverEqualitySlacks, FoldedLevelsSetTheBackendUpWithoutItsSlackSearch) {
  REQUIRE_DEFAULT_BACKEND(backend);
  for (const EqualitySlacks mode :
       {EqualitySlacks::keep, EqualitySlacks::single_joint, EqualitySlacks::all}) {
    OptionsRecorder recorder(*backend);
    MixedCascade cascade(recorder, mode, 0.01);
    // Only the backend's copy changes; the resolver's options stay as given.
    EXPECT_TRUE(cascade.resolver.options().qp.eliminate_equality_slacks);
    EXPECT_EQ(recorder.options().eliminate_equality_slacks, mode == EqualitySlacks::keep);
    Eigen::VectorXd q = Eigen::VectorXd::Constant(kDof, 0.2);
    Eigen::VectorXd qd(kDof);
    const ResolverReport& report = cascade.resolver.resolve(q, q, Eigen::VectorXd::Zero(kDof), qd);
    EXPECT_EQ(report.outcome, ResolveOutcome::ok) << report.summary();
  }
}

// A level whose equality row leaves its subspace keeps the same QP size (qd_v and the one band
// row's slack): the folded objective of the earlier cycle must not stay in H.
TEST(ResolverEqualitySlacks, AFoldedRowThatLeavesItsLevelLeavesHToo) {
  REQUIRE_DEFAULT_BACKEND(backend_paper);
  REQUIRE_DEFAULT_BACKEND(backend_folded);
  const int n = 3;
  test::FreeModel model(test::box_limits(n, 10.0, 10.0));
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(2, n);
  B(0, 0) = 1.0;               // on joint 1 alone: folded with single_joint
  B.row(1) << 0.5, -1.0, 0.3;  // a band on every joint
  LinearTask paper_task("task", B);
  LinearTask folded_task("task", B);
  const Eigen::Vector2d lower(0.4, -0.1);
  const Eigen::Vector2d upper(0.4, 0.1);
  for (LinearTask* task : {&paper_task, &folded_task}) {
    task->set_bounds(lower, upper);
    task->set_gain(2.0);
  }
  std::vector<Task*> paper_stack{&paper_task};
  std::vector<Task*> folded_stack{&folded_task};
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  Resolver paper(model, K, paper_stack, *backend_paper, options_with(EqualitySlacks::keep, 0.01));
  Resolver folded(model, K, folded_stack, *backend_folded,
                  options_with(EqualitySlacks::single_joint, 0.01));
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd_paper(n), qd_folded(n);
  ASSERT_EQ(paper.resolve(q, q, none, qd_paper).outcome, ResolveOutcome::ok);
  ASSERT_EQ(folded.resolve(q, q, none, qd_folded).outcome, ResolveOutcome::ok);
  EXPECT_EQ(folded.level_solution(0).x().size(), n + 1);  // the target row was folded
  EXPECT_LE((qd_paper - qd_folded).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_GT(qd_paper(0), 0.1);  // the target pulls joint 1

  // Only the band row is left: the same QP size, nothing to fold.
  const Eigen::RowVector2d second(0.0, 1.0);
  for (LinearTask* task : {&paper_task, &folded_task}) {
    task->set_subspace(second);
    task->set_bounds(Eigen::VectorXd::Constant(1, -0.1), Eigen::VectorXd::Constant(1, 0.1));
    task->set_gain(2.0);
  }
  ASSERT_EQ(paper.resolve(q, q, none, qd_paper).outcome, ResolveOutcome::ok);
  ASSERT_EQ(folded.resolve(q, q, none, qd_folded).outcome, ResolveOutcome::ok);
  EXPECT_EQ(folded.level_solution(0).x().size(), n + 1);
  EXPECT_LE((qd_paper - qd_folded).lpNorm<Eigen::Infinity>(), 1e-7)
      << qd_paper.transpose() << " / " << qd_folded.transpose();
  EXPECT_LT(qd_folded.norm(), 1e-6);  // the band holds at rest: nothing pulls any more
}

TEST(ResolverEqualitySlacks, CyclesDoNotAllocate) {
  for (const EqualitySlacks mode : {EqualitySlacks::all, EqualitySlacks::single_joint}) {
    REQUIRE_DEFAULT_BACKEND(backend);
    MixedCascade cascade(*backend, mode, 0.01);
    Resolver& resolver = cascade.resolver;
    Eigen::VectorXd q = Eigen::VectorXd::Constant(kDof, 0.2);
    Eigen::VectorXd q_v = q;
    Eigen::VectorXd prev = Eigen::VectorXd::Zero(kDof);
    Eigen::VectorXd qd(kDof);
    resolver.resolve(q, q_v, prev, qd);
    int failures = 0;
    test::AllocationScope scope;
    for (int cycle = 0; cycle < 10000; ++cycle) {
      failures += resolver.resolve(q, q_v, prev, qd).outcome == ResolveOutcome::ok ? 0 : 1;
      q_v += 0.002 * qd;
      q += 0.5 * (q_v - q);
      prev = qd;
    }
    EXPECT_EQ(scope.count(), 0u) << static_cast<int>(mode);
    EXPECT_EQ(failures, 0) << static_cast<int>(mode);
  }
}

}  // namespace
}  // namespace hitask
