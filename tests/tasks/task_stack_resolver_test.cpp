// Copyright (c) hitask contributors. BSD-3-Clause.
// A task-stack file's levels drive the Resolver exactly like the same stack built through the C++
// API: a `level:` entry becomes one level whose QP stacks its tasks' rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dh_robot.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/solvers/active_set_solver.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"

#ifndef HITASK_SOURCE_DIR
#error "HITASK_SOURCE_DIR must point at the source tree"
#endif

namespace hitask {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Level 1: tool height z >= 0.6 m; level 2: tool (x, y) to (0.4, 0.3) m and joint 7 to 0.5 rad;
// level 3: every joint towards 0.
const char* const kStack = R"(robot: lbr4
stiffness: 200
tasks:
  - type: cartesian_pose
    name: height
    axes: [z]
    min: 0.6
    gain: 3
  - level:
      - type: cartesian_pose
        name: reach
        axes: [x, y]
        target: [0.4, 0.3]
        gain: 3
      - type: joint_position
        name: wrist
        joints: [7]
        target: 0.5
        gain: 1
  - type: joint_position
    name: posture
    target: 0
    gain: 0.3
)";

// The same stack through the C++ API (owning its tasks).
struct ApiStack {
  ApiStack() : height("height"), reach("reach"), wrist("wrist", 7), posture("posture", 7) {
    Eigen::MatrixXd z = Eigen::MatrixXd::Zero(1, 6);
    z(0, 2) = 1.0;
    height.set_subspace(z);
    height.set_bounds(Eigen::VectorXd::Constant(1, 0.6), Eigen::VectorXd::Constant(1, kInf));
    height.set_gain(3.0);
    Eigen::MatrixXd xy = Eigen::MatrixXd::Zero(2, 6);
    xy(0, 0) = 1.0;
    xy(1, 1) = 1.0;
    reach.set_subspace(xy);
    reach.set_target(Eigen::Vector2d(0.4, 0.3));
    reach.set_gain(3.0);
    Eigen::MatrixXd j7 = Eigen::MatrixXd::Zero(1, 7);
    j7(0, 6) = 1.0;
    wrist.set_subspace(j7);
    wrist.set_target(Eigen::VectorXd::Constant(1, 0.5));
    wrist.set_gain(1.0);
    posture.set_target(Eigen::VectorXd::Zero(7));
    posture.set_gain(0.3);
  }
  std::vector<TaskLevel> levels() {
    return {{"height", {&height}}, {"reach+wrist", {&reach, &wrist}}, {"posture", {&posture}}};
  }
  CartesianPoseTask height;
  CartesianPoseTask reach;
  JointPositionTask wrist;
  JointPositionTask posture;
};

TaskStack load(const std::string& text, const RobotModel& robot) {
  return build_task_stack(parse_task_stack(text, "test.yaml"), robot.limits(),
                          TaskRegistry::with_builtins());
}

ResolverOptions options_of(const TaskStack& stack) {
  return resolver_options(stack);
}

// Runs both resolvers side by side on the same states (q follows q_v like a stiff arm) and
// requires bit-identical commands in every cycle.
void expect_same_commands(Resolver& a, Resolver& b, int cycles) {
  Eigen::VectorXd q(7);
  q << 0.3, 0.5, 0.0, 1.2, 0.0, -0.6, 0.0;
  Eigen::VectorXd q_v = q;
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(7);
  Eigen::VectorXd qd_a(7), qd_b(7);
  double largest = 0.0;  // the stack must move the arm, or equal commands prove little
  for (int k = 0; k < cycles; ++k) {
    const ResolverReport& ra = a.resolve(q, q_v, prev, qd_a);
    const ResolverReport& rb = b.resolve(q, q_v, prev, qd_b);
    ASSERT_EQ(ra.outcome, ResolveOutcome::ok) << "cycle " << k;
    ASSERT_EQ(rb.outcome, ResolveOutcome::ok) << "cycle " << k;
    for (int j = 0; j < 7; ++j)
      ASSERT_EQ(qd_a(j), qd_b(j)) << "cycle " << k << ", joint " << j + 1;
    largest = std::max(largest, qd_a.lpNorm<Eigen::Infinity>());
    q_v += a.options().period * qd_a;
    q += 0.3 * (q_v - q);
    prev = qd_a;
  }
  EXPECT_GT(largest, 0.01);  // rad/s
}

TEST(TaskStackResolver, ALevelEntryIsOneLevelWithItsTasksRows) {
  const test::DhRobot robot = test::lbr4_dh();
  const TaskStack stack = load(kStack, robot);
  Resolver resolver(robot, stack.stiffness, stack.levels, make_backend("active_set"),
                    options_of(stack));
  ASSERT_EQ(resolver.level_count(), 3);
  ASSERT_EQ(resolver.level(1).tasks.size(), 2u);
  EXPECT_EQ(resolver.level(1).tasks[0]->name(), "reach");
  EXPECT_EQ(resolver.level(1).tasks[1]->name(), "wrist");

  Eigen::VectorXd q(7), qd(7);
  q << 0.3, 0.5, 0.0, 1.2, 0.0, -0.6, 0.0;
  const ResolverReport& report = resolver.resolve(q, q, Eigen::VectorXd::Zero(7), qd);
  ASSERT_EQ(report.outcome, ResolveOutcome::ok);
  EXPECT_EQ(report.levels[0].rows, 1);
  EXPECT_EQ(report.levels[1].rows, 2 + 1);  // reach (x, y) + wrist (joint 7)
  EXPECT_EQ(report.levels[2].rows, 7);
  EXPECT_EQ(resolver.task_matrix(1).rows(), 3);
  // The wrist row is the level's third: A = e_7^T, sigma = q_v(7).
  EXPECT_EQ(resolver.task_matrix(1).row(2), Eigen::RowVectorXd::Unit(7, 6));
  EXPECT_EQ(resolver.sigma(1)(2), q(6));
}

TEST(TaskStackResolver, CommandsEqualTheCppApiStack) {
  const test::DhRobot robot = test::lbr4_dh();
  const TaskStack stack = load(kStack, robot);
  ApiStack api;
  Resolver from_file(robot, stack.stiffness, stack.levels, make_backend("active_set"),
                     options_of(stack));
  Resolver from_api(robot, stack.stiffness, api.levels(), make_backend("active_set"),
                    options_of(stack));
  ASSERT_EQ(from_api.level_count(), from_file.level_count());
  expect_same_commands(from_file, from_api, 300);
}

// Existing files: the levels give the commands of the one-task-per-level constructor.
TEST(TaskStackResolver, OneTaskPerLevelFileMatchesTheSpanConstructor) {
  const test::DhRobot robot = test::lbr4_dh();
  const std::string path = std::string(HITASK_SOURCE_DIR) + "/scenarios/table2_point_to_point.yaml";
  const TaskStackFile file = read_task_stack_file(path);
  const TaskStack a = build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
  const TaskStack b = build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
  std::vector<Task*> flat;
  for (const auto& t : b.tasks)
    flat.push_back(t.get());
  Resolver by_levels(robot, a.stiffness, a.levels, make_backend("active_set"), options_of(a));
  Resolver by_span(robot, b.stiffness, std::span<Task* const>(flat), make_backend("active_set"),
                   options_of(b));
  ASSERT_EQ(by_levels.level_count(), 4);
  for (int l = 0; l < 4; ++l)
    EXPECT_EQ(by_levels.level(l).name, by_span.level(l).name);
  expect_same_commands(by_levels, by_span, 300);
}

// A level's frozen rows hold the levels above within bands (their achieved values widened by the
// primal tolerance), and the two resolvers' bands differ by rounding: the active-set solver
// holds narrow bands at their midpoints unless it retries them two-sided, so either form may
// end anywhere in a band. To first order that moves a level's optimal objective by at most
// sum |y_i| (width_i + |db_i|) over its frozen rows (y: the paper form's multipliers), and as
// the objective is rho-strongly convex in qd_v, the minimizer by at most sqrt(2 / rho) times the
// square root of that. Rows of a level's QP: its own, then the levels above, nearest first.
double frozen_band_sensitivity(const Resolver& a, const Resolver& b) {
  double sum = 0.0;
  for (int l = 1; l < a.level_count(); ++l) {
    const auto y = a.level_solution(l).row_multipliers();
    auto row = a.task_matrix(l).rows();
    for (int above = l - 1; above >= 0; --above) {
      const auto lo_a = a.frozen_lower(above), lo_b = b.frozen_lower(above);
      const auto hi_a = a.frozen_upper(above), hi_b = b.frozen_upper(above);
      for (Eigen::Index r = 0; r < lo_a.size() && row < y.size(); ++r, ++row) {
        const double shift = std::max(std::abs(lo_a(r) - lo_b(r)), std::abs(hi_a(r) - hi_b(r)));
        sum += std::abs(y(row)) * (hi_a(r) - lo_a(r) + shift);
      }
    }
  }
  return sum;
}

// The in-house solver's elimination of equality slacks (ActiveSetSettings, on by default) on the
// paper's stacks and the LBR IV model: the same commands and slacks as the whole level QPs along
// a closed-loop run from the paper's start pose (the arm follows q_v with a lag).
void expect_eliminated_slacks_match(const std::string& scenario) {
  const TaskStackFile file =
      read_task_stack_file(std::string(HITASK_SOURCE_DIR) + "/scenarios/" + scenario);
  KdlRobot robot = KdlRobot::builtin(file.robot.value);
  TaskStack paper_stack = build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
  TaskStack eliminated_stack =
      build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
  robot.set_limits(paper_stack.limits);
  ResolverOptions options = options_of(paper_stack);
  ActiveSetSettings whole_qp;
  whole_qp.eliminate_equality_slacks = false;
  Resolver paper(robot, paper_stack.stiffness, paper_stack.levels,
                 std::make_unique<ActiveSetSolver>(whole_qp), options);
  Resolver eliminated(robot, eliminated_stack.stiffness, eliminated_stack.levels,
                      make_backend("active_set"), options);
  const double d = std::acos(-1.0) / 180.0;
  Eigen::VectorXd q(7);
  q << 45 * d, -50 * d, 0, 60 * d, 0, -70 * d, 0;
  Eigen::VectorXd q_v = q;
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(7);
  Eigen::VectorXd qd_a(7), qd_b(7);
  double largest = 0.0;
  double worst = 0.0;  // largest difference of a command or slack entry
  int tight = 0;       // cycles that agree to 1e-6
  const int cycles = 1000;
  for (int k = 0; k < cycles; ++k) {
    const ResolverReport& a = paper.resolve(q, q_v, prev, qd_a);
    const ResolverReport& b = eliminated.resolve(q, q_v, prev, qd_b);
    ASSERT_EQ(a.outcome, ResolveOutcome::ok) << scenario << " cycle " << k << "\n" << a.summary();
    ASSERT_EQ(b.outcome, ResolveOutcome::ok) << scenario << " cycle " << k << "\n" << b.summary();
    double difference = (qd_a - qd_b).lpNorm<Eigen::Infinity>();
    for (std::size_t l = 0; l < a.levels.size(); ++l) {
      difference = std::max(difference,
                            (a.levels[l].slack() - b.levels[l].slack()).lpNorm<Eigen::Infinity>());
    }
    // 1e-7: the solvers' own tolerance, amplified a little by the cascade.
    const double allowed =
        1e-7 + std::sqrt(2.0 / options.rho * frozen_band_sensitivity(paper, eliminated));
    ASSERT_LE(difference, allowed) << scenario << " cycle " << k;
    worst = std::max(worst, difference);
    tight += difference <= 1e-6 ? 1 : 0;
    largest = std::max(largest, qd_a.lpNorm<Eigen::Infinity>());
    q_v += options.period * qd_a;
    q += 0.3 * (q_v - q);
    prev = qd_a;
  }
  EXPECT_GT(largest, 0.05);  // rad/s: the arm moves
  // Table II nears a singular pose at the end of these 2 s: from cycle ~964 the multipliers of
  // level 4's frozen rows reach 1e5 to 4e6 and the forms differ by up to ~1e-2 rad/s, within the
  // bound above. Everywhere else they agree to rounding.
  EXPECT_GE(tight, cycles - 50) << scenario << ", largest difference " << worst;
}

TEST(TaskStackResolver, EliminatedEqualitySlacksMatchTheWholeQpOnTableTwo) {
  expect_eliminated_slacks_match("table2_point_to_point.yaml");
}

TEST(TaskStackResolver, EliminatedEqualitySlacksMatchTheWholeQpOnTableThree) {
  expect_eliminated_slacks_match("table3_cup_holding.yaml");
}

}  // namespace
}  // namespace hitask
