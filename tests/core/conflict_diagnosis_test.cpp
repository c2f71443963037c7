// The conflict attribution on constructed conflicts whose answer is known by construction, and
// its invariants (shares in [0, 1] summing to one) on random stacks.
#include "hitask/core/conflict_diagnosis.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "hitask/core/error.hpp"
#include "hitask/core/resolver.hpp"
#include "resolver_test_support.hpp"

namespace hitask {
namespace {

using test::LinearTask;

ResolverOptions diagnosing(double rho = 0.01) {
  ResolverOptions options;
  options.rho = rho;
  options.diagnose_conflicts = true;
  options.measure_time = false;
  return options;
}

// One resolve at q = q_v = `q`, qd_v_prev = 0.
const ResolverReport& resolve_at(Resolver& resolver, const Eigen::VectorXd& q) {
  Eigen::VectorXd qd(q.size());
  return resolver.resolve(q, q, Eigen::VectorXd::Zero(q.size()), qd);
}

// The share of the blocker of this kind / level / index (0 if it is not listed).
double share_of(const TaskConflict& conflict, BlockerKind kind, int level, int index) {
  double share = 0.0;
  for (const Blocker& blocker : conflict.blockers()) {
    if (blocker.kind == kind && blocker.level == level && blocker.index == index)
      share += blocker.share;
  }
  return share;
}

TEST(ConflictDiagnosis, FrozenRowOfAHigherLevelOpposingTheTaskTakesAllOfIt) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 3;
  test::FreeModel model(test::box_limits(n, 10.0, 10.0));
  Eigen::MatrixXd sum(1, n);
  sum << 1.0, 1.0, 0.0;
  LinearTask hold("hold", sum);  // qd1 + qd2 frozen at 0
  hold.set_target(Eigen::VectorXd::Zero(1));
  LinearTask move("move", sum);  // asks for qd1 + qd2 = 0.5
  move.set_target(Eigen::VectorXd::Constant(1, 0.5));
  std::vector<Task*> stack{&hold, &move};
  Resolver resolver(model, 100.0 * Eigen::MatrixXd::Identity(n, n), stack, *backend, diagnosing());
  const ResolverReport& report = resolve_at(resolver, Eigen::VectorXd::Zero(n));
  ASSERT_EQ(report.outcome, ResolveOutcome::ok);
  EXPECT_FALSE(report.levels[0].conflicts[0].unmet);
  const TaskConflict& conflict = report.levels[1].conflicts[0];
  ASSERT_TRUE(conflict.unmet);
  EXPECT_NEAR(share_of(conflict, BlockerKind::higher_task, 0, 0), 1.0, 1e-9);
  EXPECT_NEAR(conflict.regularization, 0.0, 1e-9);
  EXPECT_NEAR(conflict.unreachable, 0.0, 1e-12);
  EXPECT_NEAR(conflict.total_share(), 1.0, 1e-12);
}

// One joint asked to move far beyond what one limit allows; the other limits are loose.
TEST(ConflictDiagnosis, JointLimitThatSetTheBoundTakesAllOfIt) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 2;
  for (const BlockerKind kind : {BlockerKind::joint_velocity, BlockerKind::joint_position,
                                 BlockerKind::joint_torque, BlockerKind::joint_acceleration}) {
    SCOPED_TRACE(std::string(to_string(kind)));
    JointLimits limits = test::box_limits(n, 1.0, 1.0);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
    double stiffness = 100.0;
    switch (kind) {
      case BlockerKind::joint_position:  // 1 mm of range left: (1 - 0.999) / T = 0.5 rad/s
        q(1) = 0.999;
        break;
      case BlockerKind::joint_torque:  // K^-1 tau_max = 0.01 rad around q: 0.5 rad/s left
        limits.torque_max.setConstant(1.0);
        break;
      case BlockerKind::joint_acceleration:  // a T = 0.002 rad/s from rest
        limits.acceleration_max.setConstant(1.0);
        break;
      default:
        break;
    }
    test::FreeModel model(limits);
    LinearTask move("move", Eigen::MatrixXd::Identity(n, n).bottomRows(1));
    move.set_target(Eigen::VectorXd::Constant(1, 5.0));  // sd = 5 rad/s upwards
    std::vector<Task*> stack{&move};
    Eigen::VectorXd q_v = q;
    if (kind == BlockerKind::joint_torque)
      q_v(1) = q(1) + 0.009;
    Resolver resolver(model, stiffness * Eigen::MatrixXd::Identity(n, n), stack, *backend,
                      diagnosing());
    Eigen::VectorXd qd(n);
    const ResolverReport& report = resolver.resolve(q, q_v, Eigen::VectorXd::Zero(n), qd);
    ASSERT_EQ(report.outcome, ResolveOutcome::ok);
    EXPECT_EQ(resolver.shaper().upper_source()[1],
              kind == BlockerKind::joint_velocity   ? BoundSource::velocity
              : kind == BlockerKind::joint_position ? BoundSource::position
              : kind == BlockerKind::joint_torque   ? BoundSource::torque
                                                    : BoundSource::acceleration);
    const TaskConflict& conflict = report.levels[0].conflicts[0];
    ASSERT_TRUE(conflict.unmet);
    ASSERT_EQ(conflict.blockers().size(), 1u);
    EXPECT_EQ(conflict.blockers()[0].kind, kind);
    EXPECT_EQ(conflict.blockers()[0].index, 1);
    EXPECT_EQ(conflict.blockers()[0].side, ActiveSide::upper);
    EXPECT_NEAR(conflict.blockers()[0].share, 1.0, 1e-9);
    EXPECT_NEAR(conflict.total_share(), 1.0, 1e-12);
  }
}

TEST(ConflictDiagnosis, TwoTasksOfOneLevelAskingForOppositeMotionsBlockEachOther) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 2;
  test::FreeModel model(test::box_limits(n, 10.0, 10.0));
  const Eigen::MatrixXd first = Eigen::MatrixXd::Identity(n, n).topRows(1);
  LinearTask up("up", first);
  LinearTask down("down", first);
  up.set_target(Eigen::VectorXd::Constant(1, 0.3));
  down.set_target(Eigen::VectorXd::Constant(1, -0.3));
  std::vector<TaskLevel> levels{{"both", {&up, &down}}};
  Resolver resolver(model, 100.0 * Eigen::MatrixXd::Identity(n, n), levels, *backend, diagnosing());
  const ResolverReport& report = resolve_at(resolver, Eigen::VectorXd::Zero(n));
  ASSERT_EQ(report.outcome, ResolveOutcome::ok);
  for (int t = 0; t < 2; ++t) {
    const TaskConflict& conflict = report.levels[0].conflicts[static_cast<std::size_t>(t)];
    ASSERT_TRUE(conflict.unmet);
    ASSERT_EQ(conflict.blockers().size(), 1u);
    EXPECT_EQ(conflict.blockers()[0].kind, BlockerKind::same_level_task);
    EXPECT_EQ(conflict.blockers()[0].index, 1 - t);
    EXPECT_NEAR(conflict.blockers()[0].share, 1.0, 1e-9);
  }
}

TEST(ConflictDiagnosis, RegularizationAloneTakesAllOfIt) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 3;
  test::FreeModel model(test::box_limits(n, 10.0, 10.0));
  LinearTask move("move", Eigen::MatrixXd::Identity(2, n));
  move.set_target(Eigen::Vector2d(0.2, -0.1));
  std::vector<Task*> stack{&move};
  Resolver resolver(model, 100.0 * Eigen::MatrixXd::Identity(n, n), stack, *backend,
                    diagnosing(0.05));
  const ResolverReport& report = resolve_at(resolver, Eigen::VectorXd::Zero(n));
  const TaskConflict& conflict = report.levels[0].conflicts[0];
  ASSERT_TRUE(conflict.unmet);  // |s| = rho / (1 + rho) |sd|
  EXPECT_EQ(conflict.blockers().size(), 0u);
  EXPECT_NEAR(conflict.regularization, 1.0, 1e-12);
  EXPECT_NEAR(conflict.unreachable, 0.0, 1e-12);
}

TEST(ConflictDiagnosis, ErrorAlongADirectionNoJointMovesIsUnreachable) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 2;
  test::FreeModel model(test::box_limits(n, 10.0, 10.0));
  // Both rows read qd1 + qd2: the error (1, -1) lies outside the rows' range.
  LinearTask split("split", Eigen::MatrixXd::Ones(2, n));
  split.set_target(Eigen::Vector2d(0.2, -0.2));
  std::vector<Task*> stack{&split};
  Resolver resolver(model, 100.0 * Eigen::MatrixXd::Identity(n, n), stack, *backend, diagnosing());
  const ResolverReport& report = resolve_at(resolver, Eigen::VectorXd::Zero(n));
  const TaskConflict& conflict = report.levels[0].conflicts[0];
  ASSERT_TRUE(conflict.unmet);
  EXPECT_NEAR(conflict.unreachable, 1.0, 1e-9);
  EXPECT_NEAR(conflict.total_share(), 1.0, 1e-12);
}

TEST(ConflictDiagnosis, ARowTouchingItsBoundWithZeroMultiplierIsNotBlamed) {
  // The higher task is met exactly by the lower task's own optimum: its frozen row is active
  // in the lower level but holds nothing back.
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 2;
  test::FreeModel model(test::box_limits(n, 10.0, 10.0));
  LinearTask first("first", Eigen::MatrixXd::Identity(n, n).topRows(1));
  first.set_target(Eigen::VectorXd::Constant(1, 0.0));
  LinearTask both("both", Eigen::MatrixXd::Identity(n, n));
  both.set_target(Eigen::Vector2d(0.0, 0.3));
  std::vector<Task*> stack{&first, &both};
  Resolver resolver(model, 100.0 * Eigen::MatrixXd::Identity(n, n), stack, *backend, diagnosing());
  const ResolverReport& report = resolve_at(resolver, Eigen::VectorXd::Zero(n));
  const TaskConflict& conflict = report.levels[1].conflicts[0];
  ASSERT_TRUE(conflict.unmet);
  EXPECT_NEAR(share_of(conflict, BlockerKind::higher_task, 0, 0), 0.0, 1e-9);
  EXPECT_NEAR(conflict.regularization, 1.0, 1e-9);
}

// Random stacks with a coupled stiffness (torque rows), active limits and several tasks per
// level: every unmet task's shares lie in [0, 1] and sum to one; with rho = 0 nothing is left
// for the regularization beyond the solver's tolerance.
TEST(ConflictDiagnosis, SharesAreAPartitionOfOneOnRandomStacks) {
  REQUIRE_DEFAULT_BACKEND(backend);
  std::mt19937 rng(11);
  const int n = 6;
  int unmet = 0;
  for (int trial = 0; trial < 40; ++trial) {
    JointLimits limits = test::box_limits(n, 1.0, 0.5);
    limits.torque_max.setConstant(20.0);
    limits.acceleration_max.setConstant(50.0);
    test::FreeModel model(limits);
    LinearTask a("a", test::random_matrix(rng, 3, n));
    LinearTask b("b", test::random_matrix(rng, 2, n));
    LinearTask c("c", test::random_matrix(rng, 4, n));
    a.set_target(test::random_vector(rng, 3, 1.0));
    b.set_target(test::random_vector(rng, 2, 1.0));
    const Eigen::VectorXd low = test::random_vector(rng, 4, 0.5);
    c.set_bounds(low, low + Eigen::VectorXd::Constant(4, 0.2));
    std::vector<TaskLevel> levels{{"one", {&a}}, {"two", {&b, &c}}};
    Eigen::MatrixXd K = 300.0 * Eigen::MatrixXd::Identity(n, n);
    K(0, 1) = K(1, 0) = 40.0;
    const double rho = trial % 2 == 0 ? 0.0 : 0.01;
    Resolver resolver(model, K, levels, *backend, diagnosing(rho));
    const Eigen::VectorXd q = test::random_vector(rng, n, 0.9);
    Eigen::VectorXd q_v = q + test::random_vector(rng, n, 0.05);
    Eigen::VectorXd qd(n);
    const ResolverReport& report = resolver.resolve(q, q_v, test::random_vector(rng, n, 0.3), qd);
    for (const LevelReport& level : report.levels) {
      for (const TaskConflict& conflict : level.conflicts) {
        if (!conflict.unmet)
          continue;
        ++unmet;
        EXPECT_NEAR(conflict.total_share(), 1.0, 1e-9);
        EXPECT_GE(conflict.unreachable, 0.0);
        EXPECT_GE(conflict.regularization, 0.0);
        for (const Blocker& blocker : conflict.blockers()) {
          EXPECT_GE(blocker.share, 0.0);
          EXPECT_LE(blocker.share, 1.0 + 1e-12);
        }
        if (rho == 0.0) {
          EXPECT_LT(conflict.regularization, 1e-6);
        }
      }
    }
  }
  EXPECT_GT(unmet, 20);
}

TEST(ConflictDiagnosis, SettingsAreValidated) {
  ConflictSettings settings;
  settings.rank_tolerance = 0.0;
  EXPECT_THROW(settings.validate(), InvalidArgument);
  ResolverOptions options;
  options.conflict.slack_tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(options.validate(), InvalidArgument);
}

}  // namespace
}  // namespace hitask
