// Copyright (c) hitask contributors. BSD-3-Clause.
// Fault injection in the closed loop (resolver + active_set + simulated LBR IV): corrupted
// measurements, a sensor spike, a sudden high-speed contact, a stack infeasible at every level,
// a failing QP backend, a singular arm and a far target jump. For each fault: the documented
// outcome (docs/robustness.md), a finite command inside the shaped joint bounds, and recovery
// once the fault clears.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "control_loop.hpp"

namespace hitask::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

using Fault =
    std::function<void(Eigen::VectorXd& q, Eigen::VectorXd& q_v, Eigen::VectorXd& qd_v_prev)>;

/// The controller driving the simulated arm.
struct SimLoop {
  explicit SimLoop(Controller& controller, Environment environment,
                   const Eigen::VectorXd& start = table2_start_pose())
      : c(controller),
        sim(c.robot, c.stack.stiffness, std::move(environment)),
        q_v(start),
        qd_prev(Eigen::VectorXd::Zero(start.size())),
        qd_v(Eigen::VectorXd::Zero(start.size())) {
    sim.reset(start);
  }

  /// One control cycle; `fault` may corrupt what the resolver is given.
  const ResolverReport& step(const Fault& fault = {}) {
    Eigen::VectorXd q = sim.q();
    Eigen::VectorXd q_v_in = q_v;
    Eigen::VectorXd qd_prev_in = qd_prev;
    if (fault)
      fault(q, q_v_in, qd_prev_in);
    const ResolverReport& r = c.resolver->resolve(q, q_v_in, qd_prev_in, qd_v);
    c.check(q, q_v, qd_v, r, limits);
    outcomes.push_back(r.outcome);
    failed_levels.push_back(r.failed_level);
    if (r.outcome != ResolveOutcome::ok && r.failed_level >= 0) {
      ++failures[static_cast<std::size_t>(r.failed_level)][static_cast<std::size_t>(
          r.levels[static_cast<std::size_t>(r.failed_level)].status)];
    }
    const double T = c.resolver->options().period;
    q_v += T * qd_v;
    qd_prev = qd_v;
    sim.set_virtual_setpoint(q_v);
    sim.advance(T);
    peak_force = std::max(peak_force, sim.external_force().norm());
    return r;
  }
  void run(int cycles, const Fault& fault = {}) {
    for (int k = 0; k < cycles; ++k)
      step(fault);
  }
  Eigen::Vector3d tool() const {
    Pose p;
    c.robot.forward_kinematics(sim.q(), p);
    return p.position;
  }
  /// Cycles (from the end) since the outcome was last not ok; -1 if it was ok throughout.
  int first_ok_streak_start() const {
    int k = static_cast<int>(outcomes.size());
    while (k > 0 && outcomes[static_cast<std::size_t>(k - 1)] == ResolveOutcome::ok)
      --k;
    return k;
  }

  /// First cycle from which on every outcome is ok or, as in the fault-free run, a failure of
  /// the lowest level only (level_failed with the command of the level above).
  int recovered_from() const {
    const int lowest = c.resolver->level_count() - 1;
    int k = static_cast<int>(outcomes.size());
    while (k > 0) {
      const auto i = static_cast<std::size_t>(k - 1);
      const bool fine = outcomes[i] == ResolveOutcome::ok ||
                        (outcomes[i] == ResolveOutcome::level_failed && failed_levels[i] == lowest);
      if (!fine)
        break;
      --k;
    }
    return k;
  }

  Controller& c;
  ImpedanceSimulator sim;
  Eigen::VectorXd q_v, qd_prev, qd_v;
  LimitRecord limits;
  std::vector<ResolveOutcome> outcomes;
  std::vector<int> failed_levels;
  double peak_force = 0.0;
  std::array<std::array<long, 8>, 8> failures{};  ///< [level][status] of failed levels

  std::string failure_summary() const {
    std::string out;
    for (std::size_t l = 0; l < failures.size(); ++l)
      for (std::size_t s = 0; s < failures[l].size(); ++s)
        if (failures[l][s] > 0)
          out += "level " + std::to_string(l) + " " +
                 std::string(to_string(static_cast<QpStatus>(s))) + " x" +
                 std::to_string(failures[l][s]) + "; ";
    return out;
  }
};

Environment table2_environment(double wall_x = 0.70, double stiffness = 5000.0) {
  Environment env;
  env.planes.push_back(table2_wall(wall_x, stiffness));
  return env;
}

// Table II converged: the steady state of the fault-free run (tool at the wall, x = 0.702 m,
// y = 0, z = 0.287 m; force 10 N), within 3 mm and the force band.
constexpr int kConverge = 4000;  // cycles (8 s); the fault-free run is settled after 6 s
const Eigen::Vector3d kTable2Steady(0.702, 0.0, 0.2874);
void expect_table2_converged(const SimLoop& loop) {
  const Eigen::Vector3d p = loop.tool();
  EXPECT_LT((p - kTable2Steady).norm(), 3e-3) << p.transpose();
  const double force = -loop.sim.external_force().x();  // the robot pushes +x into the wall
  EXPECT_GE(force, 4.5);
  EXPECT_LE(force, 10.5);
}

void expect_limits_held(const SimLoop& loop) {
  const LimitRecord& r = loop.limits;
  EXPECT_EQ(r.nonfinite_commands, 0);
  EXPECT_EQ(r.invalid_input_nonzero, 0);
  EXPECT_LE(r.worst_box_violation, 1e-9);
  EXPECT_LE(r.worst_velocity_excess, 1e-9);
  EXPECT_LE(r.worst_position_excess, 1e-9);
  EXPECT_LE(r.worst_torque_excess, 1e-6);
}

TEST(FaultInjection, ReferenceRunConvergesWithoutFaults) {
  Controller c(table2_stack_path());
  SimLoop loop(c, table2_environment());
  loop.run(kConverge);
  expect_limits_held(loop);
  // Fault-free, the lowest level (joint centring) sometimes fails (numerical_error); the command
  // is then level 3's solution. Nothing else fails.
  EXPECT_EQ(loop.recovered_from(), 0) << loop.failure_summary();
  const Eigen::Vector3d p = loop.tool();
  std::printf("reference: tool %g %g %g force %g\n", p.x(), p.y(), p.z(),
              -loop.sim.external_force().x());
  expect_table2_converged(loop);
}

TEST(FaultInjection, NonFiniteMeasurementsGiveInvalidInputAndAZeroCommand) {
  struct Case {
    const char* name;
    Fault fault;
  };
  const std::vector<Case> cases = {
      {"NaN in q", [](auto& q, auto&, auto&) { q(2) = kNaN; }},
      {"+inf in q", [](auto& q, auto&, auto&) { q(0) = kInf; }},
      {"-inf in q", [](auto& q, auto&, auto&) { q(6) = -kInf; }},
      {"NaN in q_v", [](auto&, auto& q_v, auto&) { q_v(3) = kNaN; }},
      {"all of q NaN", [](auto& q, auto&, auto&) { q.setConstant(kNaN); }},
  };
  Controller c(table2_stack_path());
  SimLoop loop(c, table2_environment());
  loop.run(800);  // moving towards the wall
  for (const Case& fc : cases) {
    SCOPED_TRACE(fc.name);
    for (int k = 0; k < 25; ++k) {  // 50 ms of corrupted measurements
      const ResolverReport& r = loop.step(fc.fault);
      EXPECT_EQ(r.outcome, ResolveOutcome::invalid_input);
      EXPECT_TRUE(loop.qd_v.isZero(0.0));  // hold the set point
      EXPECT_EQ(r.levels[0].status, QpStatus::not_run);
    }
    // Recovery: the first clean cycle is a normal one.
    const ResolverReport& r = loop.step();
    EXPECT_NE(r.outcome, ResolveOutcome::invalid_input);
    EXPECT_NE(r.outcome, ResolveOutcome::top_level_failed);
    loop.run(100);
  }
  const int cleared = static_cast<int>(loop.outcomes.size()) - 101;
  loop.run(kConverge);
  expect_limits_held(loop);
  EXPECT_LE(loop.recovered_from(), cleared + 1) << loop.failure_summary();
  expect_table2_converged(loop);
}

TEST(FaultInjection, NonFinitePreviousCommandIsIgnoredByTheShaping) {
  // qd_v_prev only feeds the optional acceleration step bound; a NaN there marks the joint
  // joint_invalid_input and the cycle is otherwise normal.
  Controller c(table2_stack_path(), {},
               [](ResolverOptions& o) { o.acceleration_step_bound = true; });
  SimLoop loop(c, table2_environment());
  loop.run(1000);
  for (int k = 0; k < 5; ++k) {
    const ResolverReport& r = loop.step([](auto&, auto&, auto& qd) { qd(1) = kNaN; });
    EXPECT_NE(r.shaping_flags & joint_invalid_input, 0);
    EXPECT_TRUE(loop.qd_v.allFinite());
  }
  loop.run(kConverge);
  expect_limits_held(loop);
  expect_table2_converged(loop);
}

TEST(FaultInjection, SensorSpikeForOneCycleIsBoundedAndForgotten) {
  Controller c(table2_stack_path());
  SimLoop loop(c, table2_environment());
  for (const int at : {800, 3800}) {  // moving in free space; in contact with the wall
    SCOPED_TRACE("spike at cycle " + std::to_string(at));
    loop.run(at - static_cast<int>(loop.outcomes.size()));
    const Eigen::VectorXd q_v_before = loop.q_v;
    const ResolverReport& r = loop.step([](auto& q, auto&, auto&) {
      q(1) += 0.2;
      q(3) -= 0.2;
    });
    // The spike looks like a 40 Nm deflection: the torque range is exceeded and the box steers
    // q_v back; the set point moves by at most one period at the velocity limit.
    EXPECT_NE(r.shaping_flags & joint_outside_range, 0);
    EXPECT_NE(r.outcome, ResolveOutcome::invalid_input);
    const Eigen::VectorXd step = loop.q_v - q_v_before;
    for (int j = 0; j < 7; ++j)
      EXPECT_LE(std::abs(step(j)), c.stack.period * c.stack.limits.velocity_max(j) + 1e-12);
  }
  loop.run(kConverge);
  expect_limits_held(loop);
  EXPECT_LE(loop.recovered_from(), 3801) << loop.failure_summary();
  expect_table2_converged(loop);
}

TEST(FaultInjection, SuddenStiffContactAtTheVelocityLimit) {
  // A stiff wall (50 kN/m) right in the tool's path: the tool meets it at x = 0.56 m while the
  // joints move at their velocity limit.
  Controller c(table2_stack_path());
  SimLoop loop(c, table2_environment(0.56, 50000.0));
  int impact = -1;
  double speed_at_impact = 0.0;
  for (int k = 0; k < kConverge; ++k) {
    const Eigen::VectorXd qd_before = loop.qd_v;
    loop.step();
    if (impact < 0 && loop.sim.external_force().norm() > 0.0) {
      impact = k;
      speed_at_impact = (qd_before.array().abs() / c.stack.limits.velocity_max.array()).maxCoeff();
    }
  }
  ASSERT_GE(impact, 0);
  EXPECT_GE(speed_at_impact, 0.99);  // some joint was at its velocity limit
  expect_limits_held(loop);
  // The torque bound keeps the contact force limited (15 Nm per joint) ...
  EXPECT_LT(loop.peak_force, 200.0);
  // ... and the force task settles into its band: 1.5 s after impact every cycle is ok.
  EXPECT_LE(loop.recovered_from(), impact + 750) << loop.failure_summary();
  const double force = -loop.sim.external_force().x();
  EXPECT_GE(force, 4.5);
  EXPECT_LE(force, 10.5);
  EXPECT_NEAR(loop.tool().x(), 0.562, 2e-3);  // at the wall
  EXPECT_NEAR(loop.tool().y(), 0.0, 5e-3);
  EXPECT_NEAR(loop.tool().z(), 0.3, 0.03);  // as in the fault-free run, z settles below 0.3
}

const char* kContradictingStack = R"(
robot: lbr4
control_rate: 500
stiffness: 200
limits:
  position_deg: 120
  velocity_deg: 20
  torque: 15
tasks:
  - type: joint_position     # every joint to 3 rad: beyond the 120 deg limit
    name: beyond_limits
    target: 3.0
    gain: 1
  - type: joint_position     # the opposite
    name: opposite
    target: -3.0
    gain: 1
  - type: cartesian_pose     # out of reach
    name: far
    axes: [x, y, z]
    target: [3.0, 3.0, 3.0]
    gain: 3
)";

TEST(FaultInjection, StackInfeasibleAtEveryLevelKeepsPriorities) {
  Controller c = Controller::from_text(kContradictingStack);
  SimLoop loop(c, Environment{});
  loop.run(6000);  // 12 s: the joints need up to 10 s at 20 deg/s
  expect_limits_held(loop);
  // Every level's QP stays solvable (soft rows), so the outcome is ok; the task errors are in
  // the slacks, and the top level wins: q_v ends at the position limit nearest to its target.
  EXPECT_EQ(loop.recovered_from(), 0) << loop.failure_summary();
  const ResolverReport& r = c.resolver->report();
  for (const LevelReport& level : r.levels) {
    EXPECT_TRUE(is_usable(level.status));
    EXPECT_GT(level.slack_norm, 1e-3);
  }
  for (int j = 0; j < 7; ++j)
    EXPECT_NEAR(loop.q_v(j), c.stack.limits.position_max(j), 1e-3);
  // Recovery: consistent targets again; all three converge.
  const Eigen::VectorXd q_goal = Eigen::VectorXd::Constant(7, 0.3);
  Pose goal;
  c.robot.forward_kinematics(q_goal, goal);
  c.task("beyond_limits").set_target(q_goal);
  c.task("opposite").set_target(q_goal);
  c.task("far").set_target(goal.position);
  loop.run(6000);
  expect_limits_held(loop);
  EXPECT_LE((loop.q_v - q_goal).lpNorm<Eigen::Infinity>(), 2e-3);
  EXPECT_LE((loop.tool() - goal.position).norm(), 2e-3);
  for (const LevelReport& level : c.resolver->report().levels)
    EXPECT_LT(level.slack_norm, 1e-3);
}

/// active_set behind a switch: while `fail_level` >= 0 that level reports `status` with a
/// poisoned x (NaN), as a broken third-party backend might.
class FaultyBackend final : public QpBackend {
 public:
  FaultyBackend() : inner_(make_backend("active_set")) {}
  std::string_view name() const noexcept override { return "faulty"; }
  void setup(QpDims capacity, const QpOptions& options) override {
    inner_->setup(capacity, options);
  }
  QpDims capacity() const noexcept override { return inner_->capacity(); }
  void begin_cycle() {
    level_ = 0;
    retry_possible_ = false;
  }
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start) noexcept override {
    // The resolver retries a failed warm-started solve cold: that call is the same level.
    const bool retry = retry_possible_ && warm_start == nullptr;
    const int level = retry ? level_ - 1 : level_++;
    const QpStatus s = inner_->solve(problem, solution, warm_start);
    retry_possible_ = warm_start != nullptr && (level == fail_level || !is_usable(s));
    if (level != fail_level)
      return s;
    solution.x().setConstant(kNaN);
    solution.status = status;
    return status;
  }
  int fail_level = -1;
  QpStatus status = QpStatus::numerical_error;

 private:
  std::unique_ptr<QpBackend> inner_;
  int level_ = 0;
  bool retry_possible_ = false;
};

TEST(FaultInjection, FailingBackendFallsBackToTheLastGoodLevelOrTheSafeCommand) {
  struct Case {
    int level;
    QpStatus status;
    ResolveOutcome outcome;
  };
  const std::vector<Case> cases = {
      {0, QpStatus::numerical_error, ResolveOutcome::top_level_failed},
      {0, QpStatus::iteration_limit, ResolveOutcome::top_level_failed},
      {2, QpStatus::infeasible, ResolveOutcome::level_failed},
      {3, QpStatus::numerical_error, ResolveOutcome::level_failed},
      // A backend that claims success with a NaN x: the resolver must not command it.
      {1, QpStatus::solved, ResolveOutcome::level_failed},
  };
  auto owned = std::make_unique<FaultyBackend>();
  FaultyBackend* backend = owned.get();
  Controller c(table2_stack_path(), std::move(owned));
  SimLoop loop(c, table2_environment());
  const auto step = [&] {
    backend->begin_cycle();
    return &loop.step();
  };
  for (int k = 0; k < 800; ++k)
    step();
  for (const Case& fc : cases) {
    SCOPED_TRACE("level " + std::to_string(fc.level) + " " + std::string(to_string(fc.status)));
    backend->fail_level = fc.level;
    backend->status = fc.status;
    for (int k = 0; k < 50; ++k) {
      const ResolverReport& r = *step();
      EXPECT_EQ(r.outcome, fc.outcome);
      EXPECT_EQ(r.failed_level, fc.level);
      EXPECT_EQ(r.command_level, fc.level - 1);
      EXPECT_TRUE(loop.qd_v.allFinite());
      if (fc.level == 0) {
        EXPECT_EQ(loop.qd_v, c.resolver->shaper().safe_command());
      }
    }
    backend->fail_level = -1;
    // Recovery: the next cycle solves every level above the lowest again.
    const ResolverReport& r = *step();
    EXPECT_TRUE(r.outcome == ResolveOutcome::ok ||
                (r.outcome == ResolveOutcome::level_failed && r.failed_level == 3));
    for (int k = 0; k < 200; ++k)
      step();
  }
  const int cleared = static_cast<int>(loop.outcomes.size()) - 201;
  for (int k = 0; k < kConverge; ++k)
    step();
  expect_limits_held(loop);
  EXPECT_LE(loop.recovered_from(), cleared) << loop.failure_summary();
  expect_table2_converged(loop);
}

const char* kSingularityStack = R"(
robot: lbr4
control_rate: 500
stiffness: 200
limits:
  position_deg: 120
  velocity_deg: 20
  torque: 15
tasks:
  - type: wrench             # an inequality on the estimated force, ill-conditioned when stretched
    name: force_band
    axes: [x, y, z]
    min: -20
    max: 20
    gain: 10
  - type: cartesian_pose     # straight up, beyond the reach: the arm stretches
    name: position
    axes: [x, y, z]
    target: [0.0, 0.0, 1.6]
    gain: 3
  - type: joint_position
    name: joint_centre
    target: 0
    gain: 0.3
)";

TEST(FaultInjection, StretchedArmNearSingularityStaysBounded) {
  Controller c = Controller::from_text(kSingularityStack);
  SimLoop loop(c, Environment{});
  loop.step();
  const double start_conditioning = c.resolver->wrench_estimator().conditioning();
  double min_conditioning = start_conditioning;
  double max_wrench = 0.0;
  for (int k = 0; k < 5000; ++k) {
    loop.step();
    min_conditioning = std::min(min_conditioning, c.resolver->wrench_estimator().conditioning());
    ASSERT_TRUE(c.resolver->wrench_estimator().wrench().allFinite());
    max_wrench = std::max(max_wrench, c.resolver->wrench_estimator().wrench().norm());
  }
  expect_limits_held(loop);
  EXPECT_LT(min_conditioning, 0.05 * start_conditioning);
  EXPECT_LT(min_conditioning, 0.01);
  EXPECT_LT(max_wrench, 1e4);
  EXPECT_GT(loop.tool().z(), 1.1);  // stretched upwards
  // Recovery: a reachable target again.
  const Eigen::Vector3d goal(0.4, 0.2, 0.6);
  c.task("position").set_target(goal);
  loop.run(5000);
  expect_limits_held(loop);
  EXPECT_LT((loop.tool() - goal).norm(), 2e-3);
  EXPECT_GT(c.resolver->wrench_estimator().conditioning(), 0.05);
  EXPECT_EQ(c.resolver->report().outcome, ResolveOutcome::ok);
}

TEST(FaultInjection, TargetJumpingTwoMetresAwayIsVelocityLimited) {
  Controller c(table2_stack_path());
  SimLoop loop(c, table2_environment());
  loop.run(1500);
  Task& position = c.task("position");
  const Eigen::Vector3d target(0.8, 0.0, 0.3);
  position.set_target(target + Eigen::Vector3d(0.0, 2.0, 0.0));
  loop.run(1000);
  expect_limits_held(loop);
  EXPECT_EQ(loop.recovered_from(), 0) << loop.failure_summary();
  position.set_target(target);
  loop.run(kConverge);
  expect_limits_held(loop);
  EXPECT_EQ(loop.recovered_from(), 0) << loop.failure_summary();
  expect_table2_converged(loop);
}

}  // namespace
}  // namespace hitask::test
