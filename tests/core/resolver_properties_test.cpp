// The paper's properties of the cascade, over many random stacks and states:
//  - strict priority: lower levels never worsen a higher level's achieved error;
//  - feasible equality tasks with rho -> 0 give the classical nullspace-projection solution;
//  - an inequality task whose sigma is inside its bounds does not restrict the levels below;
//  - the shaped joint bounds are never violated, whatever the tasks ask;
//  - every compiled-in backend gives the same qd_v.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <iostream>
#include <random>

#include "dh_robot.hpp"
#include "hitask/core/resolver.hpp"
#include "resolver_test_support.hpp"

namespace hitask {
namespace {

using test::band_violation;
using test::FreeModel;
using test::LinearTask;

Eigen::MatrixXd pinv(const Eigen::MatrixXd& M) {
  return Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(M).pseudoInverse();
}

// A resolver with its own backend instance.
struct Rig {
  std::unique_ptr<QpBackend> backend;
  std::unique_ptr<Resolver> resolver;
  Rig(const RobotModel& model, const Eigen::MatrixXd& K, std::vector<Task*> stack,
      const ResolverOptions& options, const std::string& backend_name = "") {
    backend = make_backend(backend_name.empty() ? test::primary_backend_name() : backend_name);
    resolver = std::make_unique<Resolver>(model, K, stack, *backend, options);
  }
  const ResolverReport& run(const Eigen::VectorXd& q, const Eigen::VectorXd& q_v,
                            Eigen::VectorXd& qd) {
    return resolver->resolve(q, q_v, Eigen::VectorXd::Zero(q.size()), qd);
  }
};

#define REQUIRE_A_BACKEND()                                                \
  if (!test::default_backend()) {                                          \
    GTEST_SKIP() << "the default backend cannot be created in this build"; \
  }

// qd = A1^+ sd1 + (A2 N1)^+ (sd2 - A2 A1^+ sd1) + ... (the authors' earlier method).
TEST(ResolverProperties, FeasibleEqualitiesMatchNullspaceProjection) {
  REQUIRE_A_BACKEND();
  const int n = 7;
  FreeModel model(test::box_limits(n, 100.0, 100.0));
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> rows_dist(1, 3);
  double worst = 0.0;
  for (int trial = 0; trial < 60; ++trial) {
    const int levels = 2 + trial % 2;
    std::vector<std::unique_ptr<LinearTask>> tasks;
    std::vector<Task*> stack;
    int total = 0;
    for (int l = 0; l < levels; ++l) {
      const int m = std::min(rows_dist(rng), n - total - 1);
      if (m < 1)
        break;
      total += m;
      tasks.push_back(
          std::make_unique<LinearTask>(test::numbered("t", l), test::random_matrix(rng, m, n)));
      tasks.back()->set_target(test::random_vector(rng, m, 0.5));
      tasks.back()->set_gain(1.0 + l);
      stack.push_back(tasks.back().get());
    }
    const Eigen::VectorXd q_v = test::random_vector(rng, n, 0.3);
    ResolverOptions options;
    options.rho = 1e-8;
    options.freeze_mode =
        trial % 3 == 0 ? FreezeMode::relax_violated_side : FreezeMode::shifted_band;
    Rig rig(model, Eigen::MatrixXd::Identity(n, n), stack, options);
    Eigen::VectorXd qd(n);
    ASSERT_EQ(rig.run(q_v, q_v, qd).outcome, ResolveOutcome::ok);

    Eigen::VectorXd expected = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd N = Eigen::MatrixXd::Identity(n, n);
    for (const auto& task : tasks) {
      const Eigen::MatrixXd& A = task->B();
      const Eigen::VectorXd sd = task->gain().cwiseProduct(task->sigma_min() - A * q_v);
      const Eigen::MatrixXd AN = A * N;
      const Eigen::MatrixXd AN_pinv = pinv(AN);
      expected += AN_pinv * (sd - A * expected);
      N -= AN_pinv * AN;
    }
    const double error = (qd - expected).norm() / (1.0 + expected.norm());
    worst = std::max(worst, error);
    ASSERT_LT(error, 1e-5) << "trial " << trial << "\n"
                           << qd.transpose() << "\n"
                           << expected.transpose();
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

struct RandomStack {
  std::vector<std::unique_ptr<LinearTask>> tasks;
  std::vector<Task*> pointers() const {
    std::vector<Task*> out;
    for (const auto& t : tasks)
      out.push_back(t.get());
    return out;
  }
};

std::unique_ptr<LinearTask> random_task(std::mt19937& rng, int n, const std::string& name) {
  std::uniform_int_distribution<int> rows_dist(1, 4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int m = rows_dist(rng);
  auto task = std::make_unique<LinearTask>(name, test::random_matrix(rng, m, n));
  const Eigen::VectorXd center = test::random_vector(rng, m, 2.0);
  if (u(rng) < 0.5) {
    task->set_target(center);
  } else {
    const Eigen::VectorXd half = 0.5 * test::random_vector(rng, m, 1.0).cwiseAbs();
    task->set_bounds(center - half, center + half);
  }
  task->set_gain(0.5 + 5.0 * u(rng));
  return task;
}

// Strict priority: the full stack's command violates level j's rate bounds no more than the
// command of the stack cut after level j (which is level j's own optimum), for every j, in both
// freeze modes; changing the lowest level changes nothing above it.
TEST(ResolverProperties, LowerLevelsNeverWorsenHigherLevels) {
  REQUIRE_A_BACKEND();
  const int n = 7;
  FreeModel model(test::box_limits(n, 2.0, 1.0));
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  std::mt19937 rng(1234);
  const double tolerance = 1e-6;
  int conflicting = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const int levels = 2 + trial % 3;
    RandomStack stack;
    for (int l = 0; l < levels; ++l)
      stack.tasks.push_back(random_task(rng, n, test::numbered("t", l)));
    const Eigen::VectorXd q_v = test::random_vector(rng, n, 1.5);
    ResolverOptions options;
    options.freeze_mode =
        trial % 2 == 0 ? FreezeMode::shifted_band : FreezeMode::relax_violated_side;
    const std::vector<Task*> all = stack.pointers();
    Rig full(model, K, all, options);
    Eigen::VectorXd qd_full(n);
    ASSERT_EQ(full.run(q_v, q_v, qd_full).outcome, ResolveOutcome::ok)
        << "trial " << trial << "\n"
        << full.resolver->report().summary();

    // A different lowest level.
    RandomStack changed;
    for (int l = 0; l + 1 < levels; ++l)
      changed.tasks.push_back(std::make_unique<LinearTask>(*stack.tasks[l]));
    changed.tasks.push_back(random_task(rng, n, "other"));
    Rig other(model, K, changed.pointers(), options);
    Eigen::VectorXd qd_other(n);
    ASSERT_EQ(other.run(q_v, q_v, qd_other).outcome, ResolveOutcome::ok);

    for (int j = 0; j + 1 < levels; ++j) {
      const std::vector<Task*> cut(all.begin(), all.begin() + j + 1);
      Rig truncated(model, K, cut, options);
      Eigen::VectorXd qd_cut(n);
      ASSERT_EQ(truncated.run(q_v, q_v, qd_cut).outcome, ResolveOutcome::ok);
      const LinearTask& task = *stack.tasks[static_cast<std::size_t>(j)];
      const Eigen::VectorXd lo = task.gain().cwiseProduct(task.sigma_min() - task.B() * q_v);
      const Eigen::VectorXd hi = task.gain().cwiseProduct(task.sigma_max() - task.B() * q_v);
      const double own = band_violation(task.B(), qd_cut, lo, hi);
      const double with_lower = band_violation(task.B(), qd_full, lo, hi);
      const double with_other = band_violation(task.B(), qd_other, lo, hi);
      conflicting += own > 1e-3 ? 1 : 0;
      ASSERT_LE(with_lower, own + tolerance * (1.0 + own)) << "trial " << trial << " level " << j;
      ASSERT_LE(with_other, own + tolerance * (1.0 + own)) << "trial " << trial << " level " << j;
      // The reported slack of the level is the same in all stacks.
      ASSERT_NEAR(full.resolver->report().levels[j].slack_norm,
                  truncated.resolver->report().levels[j].slack_norm, 1e-7);
    }
  }
  EXPECT_GT(conflicting, 10);  // the property was exercised with infeasible levels too
}

// An inequality task with sigma well inside its bounds leaves the levels below free.
TEST(ResolverProperties, InactiveInequalityDoesNotRestrictLowerLevels) {
  REQUIRE_A_BACKEND();
  const int n = 7;
  FreeModel model(test::box_limits(n, 3.0, 2.0));
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  std::mt19937 rng(99);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q_v = test::random_vector(rng, n, 0.5);
    LinearTask inequality("ineq", test::random_matrix(rng, 2, n));
    const Eigen::VectorXd sigma = inequality.B() * q_v;
    inequality.set_bounds(sigma - Eigen::VectorXd::Constant(2, 5.0),
                          sigma + Eigen::VectorXd::Constant(2, 5.0));
    inequality.set_gain(10.0);
    LinearTask lower("lower", test::random_matrix(rng, 3, n));
    lower.set_target(lower.B() * q_v + test::random_vector(rng, 3, 0.05));
    lower.set_gain(1.0);
    for (int mode = 0; mode < 2; ++mode) {
      ResolverOptions options;
      options.freeze_mode = mode == 0 ? FreezeMode::shifted_band : FreezeMode::relax_violated_side;
      Rig with(model, K, {&inequality, &lower}, options);
      Rig without(model, K, {&lower}, options);
      Eigen::VectorXd qd_with(n), qd_without(n);
      ASSERT_EQ(with.run(q_v, q_v, qd_with).outcome, ResolveOutcome::ok);
      ASSERT_EQ(without.run(q_v, q_v, qd_without).outcome, ResolveOutcome::ok);
      EXPECT_LT(with.resolver->report().levels[0].slack_norm, 1e-9);
      ASSERT_LT((qd_with - qd_without).norm(), 1e-8 * (1.0 + qd_without.norm()))
          << "trial " << trial;
    }
  }
  // Contrast: sigma outside the bounds, the task is enforced before the level below.
  const Eigen::VectorXd q_v = Eigen::VectorXd::Zero(n);
  LinearTask inequality("ineq", Eigen::MatrixXd::Identity(n, n).topRows(1));
  inequality.set_bounds(Eigen::VectorXd::Constant(1, 0.1), Eigen::VectorXd::Constant(1, 0.2));
  LinearTask lower("lower", Eigen::MatrixXd::Identity(n, n).topRows(1));
  lower.set_target(Eigen::VectorXd::Constant(1, -1.0));
  ResolverOptions options;
  Rig rig(model, K, {&inequality, &lower}, options);
  Eigen::VectorXd qd(n);
  rig.run(q_v, q_v, qd);
  EXPECT_GT(qd(0), 0.09);  // at least the rate towards the band: Lambda (0.1 - 0)
}

// Whatever the tasks demand, the command stays inside the shaped box (and the torque rows of a
// coupled K), and a set point inside its limits stays inside after the step.
TEST(ResolverProperties, ShapedJointBoundsAreNeverViolated) {
  REQUIRE_A_BACKEND();
  const int n = 7;
  hitask::test::DhRobot robot = hitask::test::lbr4_dh();
  JointLimits limits = robot.limits();
  const double deg = std::acos(-1.0) / 180.0;
  limits.position_min.setConstant(-120 * deg);
  limits.position_max.setConstant(120 * deg);
  limits.velocity_max.setConstant(20 * deg);
  limits.acceleration_max.setConstant(1000 * deg);
  limits.torque_max.setConstant(15.0);
  FreeModel model(limits);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 150; ++trial) {
    RandomStack stack;
    const int levels = 1 + trial % 4;
    for (int l = 0; l < levels; ++l) {
      stack.tasks.push_back(random_task(rng, n, test::numbered("t", l)));
      stack.tasks.back()->set_gain(50.0 + 100.0 * u(rng));  // demanding
    }
    Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
    const bool coupled = trial % 3 == 0;
    if (coupled) {
      for (int i = 0; i + 1 < n; ++i)
        K(i, i + 1) = K(i + 1, i) = 30.0;
    }
    ResolverOptions options;
    options.acceleration_step_bound = trial % 2 == 0;
    Rig rig(model, K, stack.pointers(), options);
    Eigen::VectorXd q = test::random_vector(rng, n, 2.3);        // some outside the limits
    Eigen::VectorXd q_v = q + test::random_vector(rng, n, 0.1);  // some past the torque limit
    Eigen::VectorXd prev = test::random_vector(rng, n, 0.3);
    Eigen::VectorXd qd(n);
    for (int cycle = 0; cycle < 5; ++cycle) {
      const ResolverReport& report = rig.resolver->resolve(q, q_v, prev, qd);
      ASSERT_NE(report.outcome, ResolveOutcome::invalid_input);
      const JointLimitShaper& shaper = rig.resolver->shaper();
      for (int j = 0; j < n; ++j) {
        ASSERT_TRUE(std::isfinite(qd(j)));
        ASSERT_GE(qd(j), shaper.lower()(j)) << "trial " << trial << " joint " << j;
        ASSERT_LE(qd(j), shaper.upper()(j)) << "trial " << trial << " joint " << j;
        const bool inside = q_v(j) >= limits.position_min(j) && q_v(j) <= limits.position_max(j);
        if (inside) {
          ASSERT_GE(q_v(j) + 0.002 * qd(j), limits.position_min(j) - 1e-12);
          ASSERT_LE(q_v(j) + 0.002 * qd(j), limits.position_max(j) + 1e-12);
        }
      }
      if (coupled && report.outcome == ResolveOutcome::ok) {
        const Eigen::VectorXd product = shaper.torque_matrix() * qd;
        for (int i = 0; i < n; ++i) {
          ASSERT_GE(product(i), shaper.torque_lower()(i) - 1e-6);
          ASSERT_LE(product(i), shaper.torque_upper()(i) + 1e-6);
        }
      }
      q_v += 0.002 * qd;
      prev = qd;
    }
  }
}

// The same stack and state give the same qd_v with every compiled-in backend. The default
// backend must solve every trial; a general-purpose NLP backend (NLopt AUGLAG, SLSQP) may fail a
// level now and then (reported, and counted: at least 80% of its trials must succeed); wherever
// a backend solved all levels its qd_v must agree with the default's.
TEST(ResolverProperties, AllBackendsAgree) {
  const std::vector<std::string> names = test::usable_backends();
  if (names.empty())
    GTEST_SKIP() << "no backend can be created in this build";
  const std::string primary = test::primary_backend_name();
  const int n = 7;
  hitask::test::DhRobot robot = hitask::test::lbr4_dh();
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  std::mt19937 rng(2024);
  const int trials = 10;
  std::vector<int> solved(names.size(), 0);
  for (int trial = 0; trial < trials; ++trial) {
    RandomStack stack;
    for (int l = 0; l < 3; ++l) {
      stack.tasks.push_back(random_task(rng, n, test::numbered("t", l)));
    }
    const Eigen::VectorXd q = test::random_vector(rng, n, 1.0);
    const Eigen::VectorXd q_v = q + test::random_vector(rng, n, 0.02);
    ResolverOptions options;
    Rig reference_rig(robot, K, stack.pointers(), options, primary);
    Eigen::VectorXd reference(n);
    ASSERT_EQ(reference_rig.run(q, q_v, reference).outcome, ResolveOutcome::ok)
        << primary << " trial " << trial;
    for (std::size_t b = 0; b < names.size(); ++b) {
      Rig rig(robot, K, stack.pointers(), options, names[b]);
      Eigen::VectorXd qd(n);
      const ResolverReport& report = rig.run(q, q_v, qd);
      if (report.outcome != ResolveOutcome::ok) {
        std::cout << "[ info ] " << names[b] << " trial " << trial << ": " << report.summary();
        continue;
      }
      ++solved[b];
      // Stated tolerance: 1e-5 relative (the NLP backends stop at ~1e-8 KKT residuals and the
      // cascade passes their error down the levels).
      EXPECT_LT((qd - reference).norm(), 1e-5 * (1.0 + reference.norm()))
          << names[b] << " vs " << primary << " trial " << trial << "\n"
          << qd.transpose() << "\n"
          << reference.transpose();
    }
  }
  for (std::size_t b = 0; b < names.size(); ++b) {
    if (names[b] == primary) {
      EXPECT_EQ(solved[b], trials) << names[b];
    } else {
      EXPECT_GE(solved[b], (8 * trials) / 10) << names[b];
    }
  }
}

}  // namespace
}  // namespace hitask
