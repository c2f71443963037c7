// The paper's level QPs in the cascade, with and without the in-house solver's elimination of
// equality slacks (ActiveSetSettings::eliminate_equality_slacks, on by default): a level's
// equality rows on at most one joint leave the solver's QP, the resolver's QP and its results
// stay the paper's. The minimizer is the same, so the command and every level's slack must
// match the solve of the whole QP.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "dh_robot.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/solvers/active_set_solver.hpp"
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

ActiveSetSettings with_elimination(bool on) {
  ActiveSetSettings settings;
  settings.eliminate_equality_slacks = on;
  return settings;
}

ResolverOptions options_with(double rho) {
  ResolverOptions options;
  options.rho = rho;
  return options;
}

// The mixed stack on the LBR IV model (K = 200 I), its levels solved by the in-house solver with
// or without the elimination. Owns what its resolver points to.
struct MixedCascade {
  MixedCascade(bool eliminate, double rho)
      : robot(test::lbr4_dh()),
        backend(with_elimination(eliminate)),
        resolver(robot, 200.0 * Eigen::MatrixXd::Identity(kDof, kDof), stack.levels(), backend,
                 options_with(rho)) {}
  // The slacks the solver of level i eliminated in the last cycle.
  int eliminated(int level) {
    const auto* solver = dynamic_cast<const ActiveSetSolver*>(&resolver.level_backend(level));
    return solver != nullptr ? solver->last_solve().eliminated_slacks : -1;
  }
  test::DhRobot robot;
  MixedStack stack;
  ActiveSetSolver backend;
  Resolver resolver;
};

// Runs both on the same states (the arm follows the whole QP's command) and compares commands
// and slacks cycle by cycle.
void expect_same_cascade(double rho, double command_tolerance, int cycles) {
  MixedCascade whole_form(false, rho);
  MixedCascade eliminated_form(true, rho);
  Resolver& whole = whole_form.resolver;
  Resolver& eliminated = eliminated_form.resolver;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(kDof, 0.2);
  Eigen::VectorXd q_v = q;
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(kDof);
  Eigen::VectorXd qd_whole(kDof), qd_eliminated(kDof);
  double largest = 0.0;
  int eliminated_cycles = 0;
  for (int cycle = 0; cycle < cycles; ++cycle) {
    const ResolverReport& a = whole.resolve(q, q_v, prev, qd_whole);
    const ResolverReport& b = eliminated.resolve(q, q_v, prev, qd_eliminated);
    ASSERT_EQ(a.outcome, ResolveOutcome::ok) << "cycle " << cycle << "\n" << a.summary();
    ASSERT_EQ(b.outcome, ResolveOutcome::ok) << "cycle " << cycle << "\n" << b.summary();
    ASSERT_EQ(whole_form.eliminated(3), 0);
    eliminated_cycles += eliminated_form.eliminated(3) == kDof ? 1 : 0;
    if (command_tolerance > 0.0) {
      ASSERT_LE((qd_whole - qd_eliminated).lpNorm<Eigen::Infinity>(), command_tolerance)
          << "cycle " << cycle;
    }
    for (std::size_t i = 0; i < a.levels.size(); ++i) {
      // The optimal slack is unique (the objective is strictly convex in s) even when qd_v is
      // not (rho = 0).
      ASSERT_EQ(a.levels[i].rows, b.levels[i].rows);
      ASSERT_LE((a.levels[i].slack() - b.levels[i].slack()).lpNorm<Eigen::Infinity>(), 1e-6)
          << "cycle " << cycle << ", level " << i + 1;
    }
    largest = std::max(largest, qd_whole.lpNorm<Eigen::Infinity>());
    q_v += 0.002 * qd_whole;
    q += 0.5 * (q_v - q);
    prev = qd_whole;
  }
  EXPECT_GT(largest, 0.01);  // the stack moves the arm: equal commands of a still arm prove little
  EXPECT_GT(eliminated_cycles, cycles / 2);  // the posture level was solved reduced
}

TEST(ResolverEqualitySlacks, SameCommandAndSlacksAsTheWholeQp) {
  expect_same_cascade(0.01, 1e-7, 500);
}

TEST(ResolverEqualitySlacks, SameSlacksWithoutRegularization) {
  // rho = 0: both forms are only semi-definite (the proximal iterations); qd_v is not unique.
  expect_same_cascade(0.0, 0.0, 200);
}

TEST(ResolverEqualitySlacks, OnlySingleJointEqualityRowsLeaveTheSolversQp) {
  MixedCascade cascade(true, 0.01);
  Resolver& resolver = cascade.resolver;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(kDof, 0.2);
  Eigen::VectorXd qd(kDof);
  const ResolverReport& report = resolver.resolve(q, q, Eigen::VectorXd::Zero(kDof), qd);
  ASSERT_EQ(report.outcome, ResolveOutcome::ok) << report.summary();
  // The band is no equality; the random rows are on every joint; the posture rows (one joint
  // each) are.
  EXPECT_EQ(cascade.eliminated(0), 0);
  EXPECT_EQ(cascade.eliminated(1), 0);
  EXPECT_EQ(cascade.eliminated(2), 0);
  EXPECT_EQ(cascade.eliminated(3), kDof);
  // The resolver's QP and solution stay the paper's: w = [qd_v; s], every row with its slack.
  EXPECT_EQ(resolver.level_solution(3).x().size(), 2 * kDof);
  EXPECT_EQ(report.levels[3].qp_rows, kDof + 1 + 3 + 2);
  const Eigen::VectorXd slack =
      resolver.task_matrix(3) * resolver.level_solution(3).x().head(kDof) - resolver.rate_lower(3);
  EXPECT_LE((report.levels[3].slack() - slack).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_GT(slack.norm(), 1e-3);  // posture conflicts with the levels above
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

TEST(ResolverEqualitySlacks, TheBackendsGetTheResolversQpOptionsUnchanged) {
  ActiveSetSolver solver;
  OptionsRecorder recorder(solver);
  test::DhRobot robot = test::lbr4_dh();
  MixedStack stack;
  ResolverOptions options = options_with(0.01);
  options.qp.primal_tolerance = 2e-9;
  options.qp.max_iterations = 77;
  Resolver resolver(robot, 200.0 * Eigen::MatrixXd::Identity(kDof, kDof), stack.levels(), recorder,
                    options);
  EXPECT_EQ(recorder.options().primal_tolerance, 2e-9);
  EXPECT_EQ(recorder.options().max_iterations, 77);
  EXPECT_EQ(recorder.options().validate_problem, options.qp.validate_problem);
}

TEST(ResolverEqualitySlacks, CyclesDoNotAllocate) {
  MixedCascade cascade(true, 0.01);
  Resolver& resolver = cascade.resolver;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(kDof, 0.2);
  Eigen::VectorXd q_v = q;
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(kDof);
  Eigen::VectorXd qd(kDof);
  resolver.resolve(q, q_v, prev, qd);
  int failures = 0;
  int eliminated = 0;
  test::AllocationScope scope;
  for (int cycle = 0; cycle < 10000; ++cycle) {
    failures += resolver.resolve(q, q_v, prev, qd).outcome == ResolveOutcome::ok ? 0 : 1;
    eliminated += cascade.eliminated(3);
    q_v += 0.002 * qd;
    q += 0.5 * (q_v - q);
    prev = qd;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(failures, 0);
  EXPECT_GT(eliminated, 0);
}

}  // namespace
}  // namespace hitask
