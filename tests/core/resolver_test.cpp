// The resolver's behaviour: options and setup validation, the QP layout of each level, freezing
// modes, warm starts, the failure policy and the real-time guarantees (no allocation).
#include "hitask/core/resolver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "allocation_counter.hpp"
#include "dh_robot.hpp"
#include "hitask/core/error.hpp"
#include "resolver_test_support.hpp"

namespace hitask {
namespace {

using test::band_violation;
using test::FreeModel;
using test::LinearTask;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Wraps a backend and makes the level solve with index `fail_at` (0-based, counted since arm())
// fail, including the resolver's cold retry of a failed warm-started solve.
class FailingBackend : public QpBackend {
 public:
  explicit FailingBackend(std::unique_ptr<QpBackend> inner) : inner_(std::move(inner)) {}
  std::string_view name() const noexcept override { return "failing"; }
  void setup(QpDims capacity, const QpOptions& options) override {
    inner_->setup(capacity, options);
  }
  QpDims capacity() const noexcept override { return inner_->capacity(); }
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start) noexcept override {
    const QpStatus status = inner_->solve(problem, solution, warm_start);
    bool fail = false;
    if (retry_pending_) {
      retry_pending_ = false;
      fail = true;
    } else {
      fail = calls_ == fail_at_;
      retry_pending_ = fail && warm_start != nullptr;
      ++calls_;
    }
    if (fail) {
      ++failures_;
      solution.x().setConstant(123.0);  // garbage the resolver must not use
      solution.status = QpStatus::numerical_error;
      return solution.status;
    }
    return status;
  }
  void arm(int fail_at) {
    fail_at_ = fail_at;
    calls_ = 0;
    retry_pending_ = false;
  }
  int failures() const { return failures_; }

 private:
  std::unique_ptr<QpBackend> inner_;
  int fail_at_ = -1;
  int calls_ = 0;
  int failures_ = 0;
  bool retry_pending_ = false;
};

ResolverOptions test_options() {
  ResolverOptions options;
  options.period = 0.002;
  options.rho = 0.01;
  return options;
}

TEST(ResolverOptions, DefaultsAreValidAndMisuseIsNamed) {
  ResolverOptions options;
  EXPECT_NO_THROW(options.validate());
  EXPECT_EQ(options.period, 0.002);
  EXPECT_EQ(options.rho, 0.01);
  EXPECT_EQ(options.freeze_mode, FreezeMode::shifted_band);
  EXPECT_TRUE(options.acceleration_step_bound);
  const auto message = [](ResolverOptions o) -> std::string {
    try {
      o.validate();
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "";
  };
  ResolverOptions bad = options;
  bad.rho = -1.0;
  EXPECT_NE(message(bad).find("rho"), std::string::npos);
  bad = options;
  bad.period = 0.0;
  EXPECT_NE(message(bad).find("period"), std::string::npos);
  bad = options;
  bad.qp.max_iterations = -1;
  EXPECT_NE(message(bad).find("qp"), std::string::npos);
  bad = options;
  bad.rho = 0.0;
  EXPECT_NO_THROW(bad.validate());
}

TEST(Resolver, SetupRejectsMisuse) {
  REQUIRE_DEFAULT_BACKEND(backend);
  FreeModel model(test::box_limits(3, 1.0, 1.0));
  LinearTask task("t", Eigen::MatrixXd::Identity(3, 3));
  std::vector<Task*> stack{&task};
  EXPECT_THROW(Resolver(model, Eigen::MatrixXd::Identity(2, 2), stack, *backend), InvalidArgument);
  EXPECT_THROW(Resolver(model, -Eigen::MatrixXd::Identity(3, 3), stack, *backend), InvalidArgument);
  std::vector<Task*> null_stack{nullptr};
  EXPECT_THROW(Resolver(model, Eigen::MatrixXd::Identity(3, 3), null_stack, *backend),
               InvalidArgument);
  std::vector<TaskLevel> empty_level{{"empty", {}}};
  EXPECT_THROW(Resolver(model, Eigen::MatrixXd::Identity(3, 3), empty_level, *backend),
               InvalidArgument);
  ResolverOptions bad;
  bad.rho = std::nan("");
  EXPECT_THROW(Resolver(model, Eigen::MatrixXd::Identity(3, 3), stack, *backend, bad),
               InvalidArgument);
  EXPECT_THROW(
      Resolver(model, Eigen::MatrixXd::Identity(3, 3), stack, std::unique_ptr<QpBackend>{}),
      InvalidArgument);
}

// The hierarchy may be given as levels, as a vector or span of tasks, or as a braced list of
// tasks: every form names each one-task level after its task and resolves the same.
TEST(Resolver, EveryFormOfTheHierarchyBuildsTheSameLevels) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 3;
  FreeModel model(test::box_limits(n, 10.0, 10.0));
  LinearTask first("first", Eigen::MatrixXd::Identity(2, n));
  first.set_target(Eigen::Vector2d(0.1, -0.2));
  LinearTask second("second", Eigen::MatrixXd::Identity(n, n));
  second.set_target(Eigen::Vector3d(0.3, 0.3, 0.3));
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  std::vector<Task*> tasks{&first, &second};
  const std::vector<TaskLevel> levels{{"first", {&first}}, {"second", {&second}}};

  Resolver from_levels(model, K, levels, *backend);
  Resolver from_vector(model, K, tasks, *backend);
  Resolver from_span(model, K, std::span<Task* const>(tasks), *backend);
  Resolver from_list(model, K, {&first, &second}, *backend);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.1);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd expected(n);
  from_levels.resolve(q, q, zero, expected);
  for (Resolver* r : {&from_vector, &from_span, &from_list}) {
    ASSERT_EQ(r->level_count(), 2);
    EXPECT_EQ(r->level(0).name, "first");
    EXPECT_EQ(r->level(1).name, "second");
    Eigen::VectorXd qd(n);
    r->resolve(q, q, zero, qd);
    EXPECT_EQ(qd, expected);
  }
}

TEST(Resolver, SingleEqualityTaskReachesItsRate) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 3;
  FreeModel model(test::box_limits(n, 10.0, 10.0));
  LinearTask task("x", Eigen::MatrixXd::Identity(n, n));
  Eigen::VectorXd target(n);
  target << 0.3, -0.2, 0.1;
  task.set_target(target);
  task.set_gain(2.0);
  std::vector<Task*> stack{&task};
  ResolverOptions options = test_options();
  options.rho = 1e-8;
  Resolver resolver(model, Eigen::MatrixXd::Identity(n, n) * 200.0, stack, *backend, options);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd(n);
  const ResolverReport& report = resolver.resolve(q, q, Eigen::VectorXd::Zero(n), qd);
  ASSERT_EQ(report.outcome, ResolveOutcome::ok);
  EXPECT_TRUE((qd - 2.0 * target).isZero(1e-6)) << qd.transpose();
  ASSERT_EQ(report.levels.size(), 1u);
  EXPECT_EQ(report.levels[0].rows, n);
  EXPECT_EQ(report.levels[0].qp_rows, n);
  EXPECT_LT(report.levels[0].slack_norm, 1e-6);
  EXPECT_EQ(report.command_level, 0);
  EXPECT_GE(report.total_time_ns, report.qp_time_ns);
  EXPECT_FALSE(report.summary().empty());
}

// measure_time off: no times in the report, and the same cycle otherwise (command and levels).
TEST(Resolver, UntimedCyclesReportNoTimesAndTheSameCommand) {
  REQUIRE_DEFAULT_BACKEND(timed_backend);
  REQUIRE_DEFAULT_BACKEND(untimed_backend);
  const int n = 3;
  FreeModel model(test::box_limits(n, 10.0, 10.0));
  LinearTask first("first", Eigen::MatrixXd::Identity(2, n));
  LinearTask second("second", Eigen::MatrixXd::Identity(n, n));
  first.set_target(Eigen::Vector2d(0.3, -0.2));
  second.set_target(Eigen::Vector3d(-0.1, 0.4, 0.2));
  std::vector<Task*> stack{&first, &second};
  ResolverOptions options = test_options();
  const Eigen::MatrixXd K = Eigen::MatrixXd::Identity(n, n) * 200.0;
  Resolver timed(model, K, stack, *timed_backend, options);
  options.measure_time = false;
  Resolver untimed(model, K, stack, *untimed_backend, options);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd_timed = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd_untimed = Eigen::VectorXd::Zero(n);
  std::int64_t timed_total = 0;
  for (int cycle = 0; cycle < 20; ++cycle) {
    const Eigen::VectorXd previous = qd_timed;
    const ResolverReport& a = timed.resolve(q, q, previous, qd_timed);
    timed_total += a.total_time_ns;
    const ResolverReport& b = untimed.resolve(q, q, previous, qd_untimed);
    ASSERT_EQ(a.outcome, ResolveOutcome::ok);
    ASSERT_EQ(b.outcome, a.outcome);
    EXPECT_EQ(qd_untimed, qd_timed) << "cycle " << cycle;
    EXPECT_EQ(b.total_time_ns, 0);
    EXPECT_EQ(b.qp_time_ns, 0);
    for (std::size_t level = 0; level < b.levels.size(); ++level) {
      EXPECT_EQ(b.levels[level].solve_time_ns, 0);
      EXPECT_EQ(b.levels[level].iterations, a.levels[level].iterations);
      EXPECT_EQ(b.levels[level].slack_norm, a.levels[level].slack_norm);
    }
    q += 0.002 * qd_timed;
  }
  EXPECT_GT(timed_total, 0);
}

// Level QP layout: own rows, then frozen rows of the levels above; torque rows for a coupled K.
TEST(Resolver, LevelQpsStackFrozenRowsAndTorqueRows) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 4;
  JointLimits limits = test::box_limits(n, 2.0, 2.0);
  limits.torque_max.setConstant(50.0);
  FreeModel model(limits);
  LinearTask a("a", Eigen::MatrixXd::Identity(2, n));
  LinearTask b("b", Eigen::MatrixXd::Identity(n, n).bottomRows(1));
  LinearTask c("c", Eigen::MatrixXd::Ones(1, n));
  std::vector<TaskLevel> levels{{"first", {&a}}, {"second", {&b, &c}}};
  Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  K(0, 1) = K(1, 0) = 30.0;
  Resolver resolver(model, K, levels, *backend, test_options());
  ASSERT_TRUE(resolver.shaper().has_torque_rows());
  Eigen::VectorXd qd(n);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.1);
  const ResolverReport& report = resolver.resolve(q, q, Eigen::VectorXd::Zero(n), qd);
  ASSERT_EQ(report.outcome, ResolveOutcome::ok);
  EXPECT_EQ(report.levels[0].rows, 2);
  EXPECT_EQ(report.levels[0].qp_rows, 2 + n);
  EXPECT_EQ(report.levels[1].rows, 2);
  EXPECT_EQ(report.levels[1].qp_rows, 2 + 2 + n);
  EXPECT_EQ(resolver.level_solution(1).x().size(), n + 2);
  // The torque rows hold at the command.
  const Eigen::VectorXd product = resolver.shaper().torque_matrix() * qd;
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(product(i), resolver.shaper().torque_lower()(i) - 1e-7);
    EXPECT_LE(product(i), resolver.shaper().torque_upper()(i) + 1e-7);
  }
}

TEST(Resolver, FreezeModesKeepTheLevelErrorAndRelaxGivesMoreRoom) {
  REQUIRE_DEFAULT_BACKEND(backend);
  // Level 1: x in [1, 2] rate band with rho = 1 -> s* = -0.5 (qd = 0.5). Level 2 wants qd = 5.
  // Shifted band: [0.5, 1.5]; relaxed: [0.5, 2].
  FreeModel model(test::box_limits(1, 100.0, 100.0));
  LinearTask first("first", Eigen::MatrixXd::Identity(1, 1));
  first.set_bounds(Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Constant(1, 2.0));
  LinearTask second("second", Eigen::MatrixXd::Identity(1, 1));
  second.set_target(Eigen::VectorXd::Constant(1, 5.0));
  std::vector<Task*> stack{&first, &second};
  double qd_of[2];
  double slack_of[2];
  for (int mode = 0; mode < 2; ++mode) {
    ResolverOptions options = test_options();
    options.rho = 1.0;
    options.freeze_mode = mode == 0 ? FreezeMode::shifted_band : FreezeMode::relax_violated_side;
    Resolver resolver(model, Eigen::MatrixXd::Identity(1, 1), stack, *backend, options);
    Eigen::VectorXd qd(1);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
    const ResolverReport& report = resolver.resolve(zero, zero, zero, qd);
    ASSERT_EQ(report.outcome, ResolveOutcome::ok);
    EXPECT_NEAR(report.levels[0].slack_norm, 0.5, 1e-6);
    EXPECT_NEAR(resolver.frozen_lower(0)(0), 0.5, 1e-6);
    EXPECT_NEAR(resolver.frozen_upper(0)(0), mode == 0 ? 1.5 : 2.0, 1e-6);
    qd_of[mode] = qd(0);
    slack_of[mode] = report.levels[1].slack_norm;
    // The level's achieved error is never worse than its own optimum.
    const double violation = std::max({1.0 - qd(0), qd(0) - 2.0, 0.0});
    EXPECT_LE(violation, 0.5 + 1e-6);
  }
  EXPECT_NEAR(qd_of[0], 1.5, 1e-6);
  EXPECT_NEAR(qd_of[1], 2.0, 1e-6);
  EXPECT_LT(slack_of[1], slack_of[0]);
}

TEST(Resolver, WarmStartsFromThePreviousCycleAndTheLevelAbove) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 7;
  hitask::test::DhRobot robot = hitask::test::lbr4_dh();
  std::mt19937 rng(7);
  LinearTask a("a", test::random_matrix(rng, 2, n));
  LinearTask b("b", test::random_matrix(rng, 3, n));
  a.set_target(Eigen::VectorXd::Constant(2, 0.2));
  b.set_target(Eigen::VectorXd::Constant(3, -0.1));
  std::vector<Task*> stack{&a, &b};
  Resolver warm(robot, 200.0 * Eigen::MatrixXd::Identity(n, n), stack, *backend, test_options());
  std::unique_ptr<QpBackend> cold_backend = test::default_backend();
  ResolverOptions cold_options = test_options();
  cold_options.warm_start = WarmStartMode::none;
  Resolver cold(robot, 200.0 * Eigen::MatrixXd::Identity(n, n), stack, *cold_backend, cold_options);
  Eigen::VectorXd q_v = Eigen::VectorXd::Constant(n, 0.3);
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd_warm(n), qd_cold(n);
  for (int cycle = 0; cycle < 50; ++cycle) {
    const ResolverReport& rw = warm.resolve(q_v, q_v, prev, qd_warm);
    ASSERT_EQ(rw.outcome, ResolveOutcome::ok);
    if (cycle == 0) {
      EXPECT_EQ(rw.levels[0].warm_start_source, 0);
      EXPECT_EQ(rw.levels[1].warm_start_source, 2);  // from the level above
    } else {
      EXPECT_EQ(rw.levels[0].warm_start_source, 1);
      EXPECT_EQ(rw.levels[1].warm_start_source, 1);
    }
    const ResolverReport& rc = cold.resolve(q_v, q_v, prev, qd_cold);
    ASSERT_EQ(rc.outcome, ResolveOutcome::ok);
    EXPECT_EQ(rc.levels[1].warm_start_source, 0);
    ASSERT_TRUE((qd_warm - qd_cold).isZero(1e-7)) << "cycle " << cycle;
    q_v += 0.002 * qd_warm;
    prev = qd_warm;
  }
  warm.reset_warm_start();
  EXPECT_EQ(warm.resolve(q_v, q_v, prev, qd_warm).levels[0].warm_start_source, 0);
}

TEST(Resolver, FailedLowerLevelKeepsTheLevelsAbove) {
  REQUIRE_DEFAULT_BACKEND(inner);
  FailingBackend backend(std::move(inner));
  const int n = 3;
  FreeModel model(test::box_limits(n, 10.0, 10.0));
  LinearTask a("a", Eigen::MatrixXd::Identity(1, n));
  a.set_target(Eigen::VectorXd::Constant(1, 0.5));
  LinearTask b("b", Eigen::MatrixXd::Identity(n, n).middleRows(1, 1));
  b.set_target(Eigen::VectorXd::Constant(1, 0.5));
  LinearTask c("c", Eigen::MatrixXd::Identity(n, n).bottomRows(1));
  c.set_target(Eigen::VectorXd::Constant(1, 0.5));
  std::vector<Task*> stack{&a, &b, &c};
  Resolver resolver(model, Eigen::MatrixXd::Identity(n, n), stack, backend, test_options());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd(n);
  backend.arm(2);  // the third level fails
  const ResolverReport& report = resolver.resolve(zero, zero, zero, qd);
  EXPECT_EQ(report.outcome, ResolveOutcome::level_failed);
  EXPECT_EQ(report.failed_level, 2);
  EXPECT_EQ(report.command_level, 1);
  EXPECT_EQ(report.levels[2].status, QpStatus::numerical_error);
  EXPECT_TRUE(qd.isApprox(resolver.level_solution(1).x().head(n)));
  EXPECT_NEAR(qd(0), 0.5, 1e-2);
  EXPECT_NEAR(qd(1), 0.5, 1e-2);
  EXPECT_NEAR(qd(2), 0.0, 1e-6);
  backend.arm(1);  // the second fails: the third is not run
  const ResolverReport& second = resolver.resolve(zero, zero, zero, qd);
  EXPECT_EQ(second.failed_level, 1);
  EXPECT_EQ(second.levels[2].status, QpStatus::not_run);
  EXPECT_EQ(second.command_level, 0);
  backend.arm(-1);
  EXPECT_EQ(resolver.resolve(zero, zero, zero, qd).outcome, ResolveOutcome::ok);
}

TEST(Resolver, FailedTopLevelCommandsZeroClampedIntoTheBox) {
  REQUIRE_DEFAULT_BACKEND(inner);
  FailingBackend backend(std::move(inner));
  const int n = 2;
  FreeModel model(test::box_limits(n, 1.0, 0.5));
  LinearTask a("a", Eigen::MatrixXd::Identity(n, n));
  a.set_target(Eigen::VectorXd::Constant(n, 0.5));
  std::vector<Task*> stack{&a};
  Resolver resolver(model, Eigen::MatrixXd::Identity(n, n), stack, backend, test_options());
  Eigen::VectorXd qd(n);
  backend.arm(0);
  const Eigen::VectorXd inside = Eigen::VectorXd::Zero(n);
  const ResolverReport& report = resolver.resolve(inside, inside, inside, qd);
  EXPECT_EQ(report.outcome, ResolveOutcome::top_level_failed);
  EXPECT_EQ(report.failed_level, 0);
  EXPECT_EQ(report.command_level, -1);
  EXPECT_TRUE(qd.isZero());
  // Outside the position range zero is not in the box: the box's nearest point (steer back).
  Eigen::VectorXd outside(n);
  outside << 1.2, 0.0;
  backend.arm(0);
  resolver.resolve(outside, outside, inside, qd);
  EXPECT_DOUBLE_EQ(qd(0), -0.5);
  EXPECT_DOUBLE_EQ(qd(1), 0.0);
}

TEST(Resolver, NonFiniteTaskRowsFailThatLevelOnly) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 2;
  FreeModel model(test::box_limits(n, 10.0, 10.0));
  LinearTask a("a", Eigen::MatrixXd::Identity(1, n));
  a.set_target(Eigen::VectorXd::Constant(1, 0.5));
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(1, n);
  bad(0, 1) = std::nan("");
  LinearTask b("b", bad);
  std::vector<Task*> stack{&a, &b};
  Resolver resolver(model, Eigen::MatrixXd::Identity(n, n), stack, *backend, test_options());
  Eigen::VectorXd qd(n);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const ResolverReport& report = resolver.resolve(zero, zero, zero, qd);
  EXPECT_EQ(report.outcome, ResolveOutcome::level_failed);
  EXPECT_EQ(report.failed_level, 1);
  EXPECT_TRUE(qd.allFinite());
  EXPECT_NEAR(qd(0), 0.5, 1e-2);
}

TEST(Resolver, InvalidStateGivesZeroAndNoSolve) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 2;
  FreeModel model(test::box_limits(n, 1.0, 1.0));
  LinearTask a("a", Eigen::MatrixXd::Identity(n, n));
  std::vector<Task*> stack{&a};
  Resolver resolver(model, Eigen::MatrixXd::Identity(n, n), stack, *backend, test_options());
  Eigen::VectorXd qd = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  q(1) = std::nan("");
  const ResolverReport& report =
      resolver.resolve(q, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), qd);
  EXPECT_EQ(report.outcome, ResolveOutcome::invalid_input);
  EXPECT_TRUE(qd.isZero());
  EXPECT_EQ(report.levels[0].status, QpStatus::not_run);
  Eigen::VectorXd wrong(3);
  EXPECT_EQ(resolver
                .resolve(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n),
                         Eigen::VectorXd::Zero(n), wrong)
                .outcome,
            ResolveOutcome::invalid_input);
}

TEST(Resolver, EmptyStackCommandsTheSafePoint) {
  REQUIRE_DEFAULT_BACKEND(backend);
  FreeModel model(test::box_limits(2, 1.0, 0.5));
  std::vector<Task*> stack;
  Resolver resolver(model, Eigen::MatrixXd::Identity(2, 2), stack, *backend, test_options());
  Eigen::VectorXd qd(2);
  Eigen::VectorXd q(2);
  q << 0.0, -1.5;
  const ResolverReport& report = resolver.resolve(q, q, Eigen::VectorXd::Zero(2), qd);
  EXPECT_EQ(report.outcome, ResolveOutcome::ok);
  EXPECT_DOUBLE_EQ(qd(0), 0.0);
  EXPECT_DOUBLE_EQ(qd(1), 0.5);
}

// >= 10,000 cycles along a trajectory on the LBR IV model: no allocation at all.
// Forwards to a backend but cannot be duplicated, so the resolver shares it between levels.
class SharedOnlyBackend final : public QpBackend {
 public:
  explicit SharedOnlyBackend(std::unique_ptr<QpBackend> inner) : inner_(std::move(inner)) {}
  std::string_view name() const noexcept override { return inner_->name(); }
  void setup(QpDims capacity, const QpOptions& options) override {
    inner_->setup(capacity, options);
  }
  QpDims capacity() const noexcept override { return inner_->capacity(); }
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start) noexcept override {
    return inner_->solve(problem, solution, warm_start);
  }

 private:
  std::unique_ptr<QpBackend> inner_;
};

TEST(Resolver, OneBackendPerLevelGivesTheCommandOfOneSharedBackend) {
  REQUIRE_DEFAULT_BACKEND(backend);
  REQUIRE_DEFAULT_BACKEND(inner);
  if (!backend->fresh_instance())
    GTEST_SKIP() << "the default backend cannot be duplicated";
  SharedOnlyBackend shared(std::move(inner));
  const int n = 7;
  hitask::test::DhRobot robot = hitask::test::lbr4_dh();
  std::mt19937 rng(5);
  LinearTask a("a", test::random_matrix(rng, 1, n));
  a.set_bounds(Eigen::VectorXd::Constant(1, -0.05), Eigen::VectorXd::Constant(1, 0.05));
  LinearTask b("b", test::random_matrix(rng, 3, n));
  b.set_target(Eigen::VectorXd::Constant(3, 0.3));
  LinearTask c("c", test::random_matrix(rng, 3, n));
  c.set_target(Eigen::VectorXd::Constant(3, -0.2));
  LinearTask d("d", Eigen::MatrixXd::Identity(n, n));
  std::vector<Task*> stack{&a, &b, &c, &d};
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  Resolver per_level(robot, K, stack, *backend, test_options());
  Resolver one(robot, K, stack, shared, test_options());
  for (int i = 1; i < 4; ++i) {
    EXPECT_NE(&per_level.level_backend(i), &per_level.level_backend(0));
    EXPECT_EQ(per_level.level_backend(i).capacity().variables, n + (i == 3 ? n : (i == 0 ? 1 : 3)));
    EXPECT_EQ(&one.level_backend(i), &one.backend());
  }
  EXPECT_EQ(&per_level.level_backend(0), &per_level.backend());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.2);
  Eigen::VectorXd q_v = q;
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd(n), qd_shared(n);
  for (int cycle = 0; cycle < 300; ++cycle) {
    ASSERT_EQ(per_level.resolve(q, q_v, prev, qd).outcome, ResolveOutcome::ok);
    ASSERT_EQ(one.resolve(q, q_v, prev, qd_shared).outcome, ResolveOutcome::ok);
    ASSERT_LE((qd - qd_shared).lpNorm<Eigen::Infinity>(), 1e-9) << "cycle " << cycle;
    for (int i = 0; i < 4; ++i) {
      ASSERT_EQ(per_level.report().levels[static_cast<std::size_t>(i)].status,
                one.report().levels[static_cast<std::size_t>(i)].status);
    }
    q_v += 0.002 * qd;
    q += 0.5 * (q_v - q);
    prev = qd;
  }
}

TEST(Resolver, CyclesDoNotAllocate) {
  REQUIRE_DEFAULT_BACKEND(backend);
  const int n = 7;
  hitask::test::DhRobot robot = hitask::test::lbr4_dh();
  std::mt19937 rng(11);
  LinearTask a("a", test::random_matrix(rng, 1, n));
  a.set_bounds(Eigen::VectorXd::Constant(1, -0.1), Eigen::VectorXd::Constant(1, 0.1));
  a.set_gain(100.0);
  LinearTask b("b", test::random_matrix(rng, 3, n));
  b.set_target(Eigen::VectorXd::Constant(3, 0.4));
  b.set_gain(3.0);
  LinearTask c("c", test::random_matrix(rng, 3, n));
  c.set_target(Eigen::VectorXd::Constant(3, -0.4));
  LinearTask d("d", Eigen::MatrixXd::Identity(n, n));
  d.set_gain(0.3);
  std::vector<Task*> stack{&a, &b, &c, &d};
  ResolverOptions options = test_options();
  options.acceleration_step_bound = true;
  Resolver resolver(robot, 200.0 * Eigen::MatrixXd::Identity(n, n), stack, *backend, options);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.2);
  Eigen::VectorXd q_v = q;
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd(n);
  resolver.resolve(q, q_v, prev, qd);  // first cycle outside the scope (reference capture)
  int failures = 0;
  test::AllocationScope scope;
  for (int cycle = 0; cycle < 10000; ++cycle) {
    const ResolverReport& report = resolver.resolve(q, q_v, prev, qd);
    failures += report.outcome == ResolveOutcome::ok ? 0 : 1;
    q_v += 0.002 * qd;
    q += 0.5 * (q_v - q);  // the arm lags the set point
    prev = qd;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(failures, 0);
}

}  // namespace
}  // namespace hitask
