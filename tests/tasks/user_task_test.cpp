// Copyright (c) hitask contributors. BSD-3-Clause.
// User-defined task types plug in through the Task interface and the registry without touching
// the library: a tool-height task and an elbow-height task (the elbow point from a model of the
// upper arm only), registered under their own names and used from a task-stack file.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "allocation_counter.hpp"
#include "dh_robot.hpp"
#include "hitask/core/error.hpp"
#include "hitask/tasks/parameters.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"
#include "tasks/task_test_support.hpp"

namespace hitask {
namespace {

/// sigma = z of the tool point (m), A = third row of J(q_v).
class ToolHeightTask : public Task {
 public:
  explicit ToolHeightTask(std::string name) : Task(std::move(name), 1) {}
  std::string_view type() const override { return "tool_height"; }

 protected:
  void evaluate(const TaskContext& c, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override {
    sigma(0) = c.tool_v.position.z();
    jacobian = c.jacobian_v.row(2);
  }
};

/// sigma = z of the elbow (the origin of the frame after the first `joints` joints of the arm),
/// evaluated with the user's own model of that sub-chain; A has zeros for the joints beyond it.
class ElbowHeightTask : public Task {
 public:
  ElbowHeightTask(std::string name, const RobotModel& upper_arm)
      : Task(std::move(name), 1), upper_arm_(upper_arm), jacobian_(6, upper_arm.dof()) {}
  std::string_view type() const override { return "elbow_height"; }
  void prepare(int dof) override {
    if (dof < upper_arm_.dof())
      throw InvalidArgument("elbow_height: robot too short");
    Task::prepare(dof);
  }

 protected:
  void evaluate(const TaskContext& c, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override {
    const int k = upper_arm_.dof();
    upper_arm_.pose_and_jacobian(c.q_v.head(k), pose_, jacobian_);
    sigma(0) = pose_.position.z();
    jacobian.setZero();
    jacobian.leftCols(k) = jacobian_.row(2);
  }

 private:
  const RobotModel& upper_arm_;
  Pose pose_;
  Jacobian jacobian_;
};

/// The first three DH joints of the LBR IV: the "tool" of this chain is the elbow.
test::DhRobot lbr4_upper_arm() {
  const double h = std::numbers::pi / 2;
  return test::DhRobot({{0, h, 0.3105, 0}, {0, -h, 0, 0}, {0, -h, 0.400, 0}},
                       JointLimits::unlimited(3));
}

TEST(UserTask, ElbowHeightValueAndJacobian) {
  const test::DhRobot robot = test::lbr4_dh();
  const test::DhRobot upper_arm = lbr4_upper_arm();
  test::CycleState state(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7));
  ElbowHeightTask task("elbow", upper_arm);
  task.set_bounds(Eigen::VectorXd::Constant(1, 0.6), Eigen::VectorXd::Constant(1, 2.0));
  task.set_gain(1.0);
  task.prepare(7);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    state.q_v = test::random_configuration(rng, 7);
    const test::Rows r = test::fill(task, state);
    // Shoulder at z = 0.3105, upper arm of 0.4 m tilted by q2 (joints 1 and 3 turn about it).
    EXPECT_NEAR(r.sigma(0), 0.3105 + 0.4 * std::cos(state.q_v(1)), 1e-12);
    EXPECT_LT((r.A - test::numeric_jacobian(task, state)).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_TRUE(r.A.rightCols(4).isZero());
    EXPECT_DOUBLE_EQ(r.sd_min(0), 0.6 - r.sigma(0));
  }
  // No allocation in the cycle for the user task either.
  Eigen::MatrixXd A(1, 7);
  Eigen::VectorXd lo(1), hi(1), s(1);
  state.update();
  const TaskContext context = state.context();
  test::AllocationScope scope;
  for (int k = 0; k < 200; ++k)
    task.fill_rows(context, A, lo, hi, s);
  EXPECT_EQ(scope.count(), 0u);
}

TEST(UserTask, ToolHeightJacobian) {
  const test::DhRobot robot = test::lbr4_dh();
  test::CycleState state(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7));
  ToolHeightTask task("height");
  task.prepare(7);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    state.q_v = test::random_configuration(rng, 7);
    const test::Rows r = test::fill(task, state);
    EXPECT_DOUBLE_EQ(r.sigma(0), state.tool_v.position.z());
    EXPECT_LT((r.A - test::numeric_jacobian(task, state)).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(UserTask, RegisteredTypesLoadFromATaskStackFile) {
  const test::DhRobot robot = test::lbr4_dh();
  const test::DhRobot upper_arm = lbr4_upper_arm();
  TaskRegistry registry = TaskRegistry::with_builtins();
  registry.add(
      "elbow_height",
      [&upper_arm](const TaskParameters& p, const TaskSetup&) -> std::unique_ptr<Task> {
        auto task = std::make_unique<ElbowHeightTask>(p.name(), upper_arm);
        apply_common_parameters(*task, p, std::vector<std::string_view>{"z"});
        return task;
      },
      "height of the elbow point, m");
  registry.add("tool_height", [](const TaskParameters& p, const TaskSetup&) {
    auto task = std::make_unique<ToolHeightTask>(p.name());
    apply_common_parameters(*task, p, std::vector<std::string_view>{"z"});
    return std::unique_ptr<Task>(std::move(task));
  });
  EXPECT_TRUE(registry.contains("elbow_height"));
  EXPECT_EQ(registry.description("elbow_height"), "height of the elbow point, m");

  const std::string yaml = R"(robot: lbr4
stiffness: 200
tasks:
  - type: elbow_height
    name: elbow_up
    min: 0.6
    gain: 2
  - type: tool_height
    name: tool
    target: 0.9
    gain: 1
  - type: joint_position
    name: home
    target: 0
    gain: 0.3
)";
  const TaskStack stack =
      build_task_stack(parse_task_stack(yaml, "user.yaml"), robot.limits(), registry);
  ASSERT_EQ(stack.tasks.size(), 3u);
  EXPECT_EQ(stack.tasks[0]->type(), "elbow_height");
  EXPECT_EQ(stack.tasks[0]->name(), "elbow_up");
  EXPECT_DOUBLE_EQ(stack.tasks[0]->sigma_min()(0), 0.6);
  EXPECT_EQ(stack.tasks[0]->sigma_max()(0), std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(stack.tasks[0]->gain()(0), 2.0);
  EXPECT_DOUBLE_EQ(stack.tasks[1]->sigma_max()(0), 0.9);

  // A user factory's errors are located like the built-ins'.
  const std::string bad = R"(robot: lbr4
stiffness: 200
tasks:
  - type: elbow_height
    min: 0.6
    gain: -2
)";
  try {
    build_task_stack(parse_task_stack(bad, "user.yaml"), robot.limits(), registry);
    FAIL() << "expected an error";
  } catch (const FileError& e) {
    EXPECT_EQ(e.location().line, 6);
    EXPECT_NE(std::string(e.what()).find("user.yaml:6"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'gain'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hitask
