// Copyright (c) hitask contributors. BSD-3-Clause.
#include "hitask/tasks/task_stack.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <string>

#include "dh_robot.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "hitask/tasks/registry.hpp"
#include "tasks/task_test_support.hpp"

#ifndef HITASK_SOURCE_DIR
#error "HITASK_SOURCE_DIR must point at the source tree"
#endif

namespace hitask {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::array<std::string_view, 3> kBackends{"active_set", "ipopt", "nlopt"};

std::string scenario(const std::string& name) {
  return std::string(HITASK_SOURCE_DIR) + "/scenarios/" + name;
}

TaskStack load(const std::string& yaml, const std::string& source = "test.yaml") {
  const test::DhRobot robot = test::lbr4_dh();
  return build_task_stack(parse_task_stack(yaml, source), robot.limits(),
                          TaskRegistry::with_builtins(), kBackends);
}

// The text must fail to load with a FileError at `line` whose message starts with
// "test.yaml:<line>" and contains every part.
void expect_error(const std::string& yaml, int line, std::initializer_list<std::string> parts) {
  try {
    load(yaml);
    ADD_FAILURE() << "expected an error for:\n" << yaml;
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.location().file, "test.yaml");
    EXPECT_EQ(e.location().line, line) << what;
    EXPECT_EQ(what.rfind("test.yaml:" + std::to_string(line), 0), 0u) << what;
    for (const std::string& p : parts) {
      EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
    }
  }
}

TaskStack load_file_for_test(const std::string& path) {
  const test::DhRobot robot = test::lbr4_dh();
  return build_task_stack(read_task_stack_file(path), robot.limits(), TaskRegistry::with_builtins(),
                          kBackends);
}

const std::string kHead = "robot: lbr4\nstiffness: 200\ntasks:\n";  // lines 1-3

TEST(TaskStackFile, TableTwoScenario) {
  const test::DhRobot robot = test::lbr4_dh();
  const TaskStackFile file = read_task_stack_file(scenario("table2_point_to_point.yaml"));
  EXPECT_EQ(file.robot.value, "lbr4");
  EXPECT_GT(file.robot.location.line, 0);
  if (file.simulation.given()) {  // the simulator's section, kept opaque here
    EXPECT_TRUE(YAML::Load(file.simulation.value).IsMap());
  }
  const TaskStack stack =
      build_task_stack(file, robot.limits(), TaskRegistry::with_builtins(), kBackends);
  EXPECT_EQ(stack.robot, "lbr4");
  EXPECT_DOUBLE_EQ(stack.control_rate, 500.0);
  EXPECT_DOUBLE_EQ(stack.period, 0.002);
  EXPECT_DOUBLE_EQ(stack.rho, 0.01);
  EXPECT_EQ(stack.freeze_mode, FreezeMode::shifted_band);
  EXPECT_EQ(stack.backend, "active_set");
  EXPECT_TRUE(stack.stiffness.isApprox(200.0 * Eigen::MatrixXd::Identity(7, 7)));
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(stack.limits.position_max(j), 120 * kDeg, 1e-15);
    EXPECT_NEAR(stack.limits.position_min(j), -120 * kDeg, 1e-15);
    EXPECT_NEAR(stack.limits.velocity_max(j), 20 * kDeg, 1e-15);
    EXPECT_NEAR(stack.limits.acceleration_max(j), 1000 * kDeg, 1e-12);
    EXPECT_DOUBLE_EQ(stack.limits.torque_max(j), 15.0);
  }
  ASSERT_EQ(stack.tasks.size(), 4u);
  const Task& force = *stack.tasks[0];
  EXPECT_EQ(force.type(), "wrench");
  ASSERT_EQ(force.rows(), 1);
  EXPECT_DOUBLE_EQ(force.subspace()(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(force.sigma_min()(0), 5.0);
  EXPECT_DOUBLE_EQ(force.sigma_max()(0), 10.0);
  EXPECT_DOUBLE_EQ(force.gain()(0), 100.0);

  const auto& orientation = dynamic_cast<const CartesianPoseTask&>(*stack.tasks[1]);
  EXPECT_TRUE(orientation.reference_is_initial());
  EXPECT_TRUE(orientation.needs_reference());
  Eigen::MatrixXd S(3, 6);
  S << Eigen::MatrixXd::Zero(3, 3), Eigen::MatrixXd::Identity(3, 3);
  EXPECT_TRUE(orientation.subspace().isApprox(S));
  EXPECT_TRUE(orientation.sigma_min().isZero());
  EXPECT_TRUE(orientation.sigma_max().isZero());
  EXPECT_TRUE(orientation.gain().isApproxToConstant(3.0));

  const Task& position = *stack.tasks[2];
  EXPECT_TRUE(position.subspace().isApprox(Eigen::MatrixXd::Identity(3, 6)));
  EXPECT_TRUE(position.sigma_min().isApprox(Eigen::Vector3d(0.8, 0.0, 0.3)));
  EXPECT_TRUE(position.sigma_max().isApprox(Eigen::Vector3d(0.8, 0.0, 0.3)));

  const Task& joints = *stack.tasks[3];
  EXPECT_EQ(joints.type(), "joint_position");
  EXPECT_EQ(joints.rows(), 7);
  EXPECT_TRUE(joints.sigma_min().isZero());
  EXPECT_TRUE(joints.gain().isApproxToConstant(0.3));
  for (const auto& t : stack.tasks)
    EXPECT_EQ(t->dof(), 7);
}

// Every shipped scenario (whoever adds it) must load and build for the LBR IV.
TEST(TaskStackFile, EveryShippedScenarioLoads) {
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(HITASK_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() != ".yaml")
      continue;
    SCOPED_TRACE(entry.path().string());
    // The LBR IV's files against the DH reference arm; every file against its own robot in
    // FrameTasks.EveryShippedScenarioLoadsOnItsRobot.
    if (read_task_stack_file(entry.path().string()).robot.value != "lbr4")
      continue;
    EXPECT_NO_THROW({
      const TaskStack stack = load_file_for_test(entry.path().string());
      EXPECT_FALSE(stack.tasks.empty());
    });
    ++count;
  }
  EXPECT_GE(count, 3);
}

TEST(TaskStackFile, TableTwoFiveNewtonMetreScenarioDiffersOnlyInTorque) {
  const TaskStack a = load_file_for_test(scenario("table2_point_to_point.yaml"));
  const TaskStack b = load_file_for_test(scenario("table2_point_to_point_5nm.yaml"));
  EXPECT_TRUE(b.limits.torque_max.isApproxToConstant(5.0));
  EXPECT_TRUE(a.limits.velocity_max.isApprox(b.limits.velocity_max));
  EXPECT_TRUE(a.limits.position_max.isApprox(b.limits.position_max));
  ASSERT_EQ(a.tasks.size(), b.tasks.size());
  for (std::size_t i = 0; i < a.tasks.size(); ++i) {
    EXPECT_EQ(a.tasks[i]->type(), b.tasks[i]->type());
    EXPECT_TRUE(a.tasks[i]->sigma_min().isApprox(b.tasks[i]->sigma_min()));
    EXPECT_TRUE(a.tasks[i]->gain().isApprox(b.tasks[i]->gain()));
  }
}

TEST(TaskStackFile, TableThreeScenario) {
  const TaskStack stack = load_file_for_test(scenario("table3_cup_holding.yaml"));
  ASSERT_EQ(stack.tasks.size(), 3u);
  EXPECT_EQ(stack.tasks[0]->type(), "cartesian_pose");
  EXPECT_EQ(stack.tasks[0]->rows(), 3);
  const Task& box = *stack.tasks[1];
  EXPECT_TRUE(box.sigma_min().isApprox(Eigen::Vector3d(0.2, 0.2, 0.4)));
  EXPECT_TRUE(box.sigma_max().isApprox(Eigen::Vector3d(0.5, 0.5, 0.7)));
  const Task& torque = *stack.tasks[2];
  EXPECT_EQ(torque.type(), "joint_torque");
  EXPECT_EQ(torque.rows(), 7);
  EXPECT_TRUE(torque.sigma_max().isZero());
  EXPECT_TRUE(torque.gain().isApproxToConstant(100.0));
}

TEST(TaskStackFile, DefaultsForOmittedFields) {
  const test::DhRobot robot = test::lbr4_dh();
  const TaskStackFile file = parse_task_stack(
      kHead + "  - type: joint_position\n    target: 0\n    gain: 1\n", "test.yaml");
  EXPECT_FALSE(file.control_rate.given());
  EXPECT_FALSE(file.rho.given());
  const TaskStack stack = build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
  EXPECT_DOUBLE_EQ(stack.control_rate, 500.0);
  EXPECT_DOUBLE_EQ(stack.rho, 0.01);
  EXPECT_EQ(stack.freeze_mode, FreezeMode::shifted_band);
  EXPECT_TRUE(resolver_options(stack).acceleration_step_bound);
  EXPECT_EQ(stack.backend, "active_set");
  EXPECT_TRUE(stack.limits.position_max.isApprox(robot.limits().position_max));
  EXPECT_TRUE(stack.limits.torque_max.isApprox(robot.limits().torque_max));
  EXPECT_EQ(stack.tasks[0]->name(), "task1");
  EXPECT_TRUE(stack.tasks[0]->subspace().isIdentity());
}

TEST(TaskStackFile, ResolverOptionsFollowTheFile) {
  const test::DhRobot robot = test::lbr4_dh();
  const std::string task = "  - type: joint_position\n    target: 0\n    gain: 1\n";
  const TaskStackFile file = parse_task_stack(
      "robot: lbr4\nstiffness: 200\ncontrol_rate: 250\nrho: 0.5\nfreezing: relax_violated\n"
      "tasks:\n" +
          task,
      "test.yaml");
  EXPECT_EQ(file.freezing.location.line, 5);
  const ResolverOptions options =
      resolver_options(build_task_stack(file, robot.limits(), TaskRegistry::with_builtins()));
  EXPECT_DOUBLE_EQ(options.period, 1.0 / 250.0);
  EXPECT_DOUBLE_EQ(options.rho, 0.5);
  EXPECT_EQ(options.freeze_mode, FreezeMode::relax_violated_side);
}

TEST(TaskStackFile, SplitBlocksIsReadIntoTheResolverOptions) {
  const test::DhRobot robot = test::lbr4_dh();
  const std::string task = "  - type: joint_position\n    target: 0\n    gain: 1\n";
  for (const bool on : {true, false}) {
    const TaskStackFile file = parse_task_stack(
        "robot: lbr4\nstiffness: 200\nsplit_blocks: " + std::string(on ? "true" : "false") +
            "\ntasks:\n" + task,
        "test.yaml");
    EXPECT_EQ(file.split_blocks.location.line, 3);
    const TaskStack stack = build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
    EXPECT_EQ(resolver_options(stack).split_blocks, on);
  }
  const TaskStackFile absent =
      parse_task_stack("robot: lbr4\nstiffness: 200\ntasks:\n" + task, "test.yaml");
  EXPECT_FALSE(absent.split_blocks.value);
  expect_error("robot: lbr4\nstiffness: 200\nsplit_blocks: maybe\ntasks:\n" + task, 3,
               {"'split_blocks'", "true or false", "'maybe'"});
}

TEST(TaskStackFile, AccelerationStepBoundCanBeTurnedOff) {
  const test::DhRobot robot = test::lbr4_dh();
  const std::string task = "  - type: joint_position\n    target: 0\n    gain: 1\n";
  for (const bool on : {true, false}) {
    const TaskStackFile file = parse_task_stack(
        "robot: lbr4\nstiffness: 200\nlimits:\n  acceleration_deg: 500\n  acceleration_step: " +
            std::string(on ? "true" : "false") + "\ntasks:\n" + task,
        "test.yaml");
    EXPECT_EQ(file.limits.acceleration_step.location.line, 5);
    const TaskStack stack = build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
    EXPECT_EQ(resolver_options(stack).acceleration_step_bound, on);
    EXPECT_DOUBLE_EQ(stack.limits.acceleration_max(0), 500 * kDeg);
  }
  expect_error("robot: lbr4\nstiffness: 200\nlimits:\n  acceleration_step: 2\ntasks:\n" + task, 4,
               {"'limits.acceleration_step'", "true or false", "'2'"});
  expect_error("robot: lbr4\nstiffness: 200\nlimits:\n  acceleration_step: [true]\ntasks:\n" + task,
               4, {"'limits.acceleration_step'", "true or false", "a list"});
}

TEST(TaskStackFile, StiffnessForms) {
  const std::string tasks = "  - type: joint_torque\n    target: 0\n    gain: 1\n";
  TaskStack s =
      load("robot: lbr4\nstiffness: [100, 200, 300, 400, 500, 600, 700]\ntasks:\n" + tasks);
  EXPECT_TRUE(
      s.stiffness.isApprox(Eigen::VectorXd::LinSpaced(7, 100, 700).asDiagonal().toDenseMatrix()));
  std::string rows;
  const Eigen::MatrixXd K = test::coupled_stiffness(7);
  for (int i = 0; i < 7; ++i) {
    rows += "  - [";
    for (int j = 0; j < 7; ++j)
      rows += (j ? ", " : "") + std::to_string(K(i, j));
    rows += "]\n";
  }
  s = load("robot: lbr4\nstiffness:\n" + rows + "tasks:\n" + tasks);
  EXPECT_TRUE(s.stiffness.isApprox(K));
  // Errors: wrong length, not SPD, not symmetric, words.
  expect_error("robot: lbr4\nstiffness: [200, 200]\ntasks:\n" + tasks, 2,
               {"'stiffness'", "list of 7"});
  expect_error("robot: lbr4\nstiffness: [200, 200, 200, -5, 200, 200, 200]\ntasks:\n" + tasks, 2,
               {"'stiffness'", "positive definite"});
  expect_error("robot: lbr4\nstiffness: 0\ntasks:\n" + tasks, 2, {"positive definite"});
  expect_error("robot: lbr4\nstiffness: stiff\ntasks:\n" + tasks, 2, {"'stiffness'", "Nm/rad"});
  std::string asym = rows;
  asym.replace(asym.find("15.0"), 4, "99.0");
  expect_error("robot: lbr4\nstiffness:\n" + asym + "tasks:\n" + tasks, 3, {"symmetric"});
}

TEST(TaskStackFile, LimitsScalarsListsAndDegrees) {
  const std::string yaml = R"(robot: lbr4
stiffness: 200
limits:
  position_min: [-1, -1, -1, -1, -1, -1, -1]
  position_max_deg: [90, 90, 90, 90, 90, 90, 90]
  velocity: 0.3
  acceleration_deg: 500
  torque: [10, 10, 10, 10, 10, 5, 5]
tasks:
  - type: joint_position
    target_deg: [0, 10, 0, -90, 0, 45, 0]
    gain: 0.3
)";
  const TaskStack s = load(yaml);
  EXPECT_TRUE(s.limits.position_min.isApproxToConstant(-1.0));
  EXPECT_NEAR(s.limits.position_max(3), std::numbers::pi / 2, 1e-15);
  EXPECT_TRUE(s.limits.velocity_max.isApproxToConstant(0.3));
  EXPECT_NEAR(s.limits.acceleration_max(0), 500 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(s.limits.torque_max(6), 5.0);
  EXPECT_NEAR(s.tasks[0]->sigma_min()(3), -std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(s.tasks[0]->sigma_max()(5), std::numbers::pi / 4, 1e-15);
}

TEST(TaskStackFile, PoseReferenceAndOneSidedBounds) {
  const std::string yaml = kHead + R"(  - type: cartesian_pose
    name: tilt
    axes: [rx, ry]
    reference_rpy_deg: [0, 90, 0]
    min: [-0.1, -.inf]
    max: [0.1, 0.2]
    gain: [3, 4]
  - type: cartesian_pose
    name: above_table
    axes: [z]
    min: 0.3
    gain: 1
  - type: cartesian_pose
    name: quat
    axes: [rz]
    reference_quaternion: [1, 0, 0, 0]
    target: 0
    gain: 1
)";
  const TaskStack s = load(yaml);
  const auto& tilt = dynamic_cast<const CartesianPoseTask&>(*s.tasks[0]);
  EXPECT_FALSE(tilt.reference_is_initial());
  EXPECT_FALSE(tilt.needs_reference());
  Eigen::Matrix3d Ry;
  Ry << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  EXPECT_TRUE(tilt.reference_orientation().isApprox(Ry, 1e-12));
  EXPECT_EQ(tilt.sigma_min()(1), -kInf);
  EXPECT_DOUBLE_EQ(tilt.gain()(1), 4.0);
  EXPECT_EQ(s.tasks[1]->sigma_max()(0), kInf);
  EXPECT_DOUBLE_EQ(s.tasks[1]->sigma_min()(0), 0.3);
  EXPECT_TRUE(
      dynamic_cast<const CartesianPoseTask&>(*s.tasks[2]).reference_orientation().isIdentity());
}

TEST(TaskStackFile, InitialReferenceIsCapturedAtTheFirstCycle) {
  const test::DhRobot robot = test::lbr4_dh();
  TaskStack s = load_file_for_test(scenario("table3_cup_holding.yaml"));
  auto& orientation = dynamic_cast<CartesianPoseTask&>(*s.tasks[0]);
  test::CycleState state(robot, s.stiffness);
  state.q_v << 0.1, 0.5, -0.2, -1.0, 0.3, 0.7, 0.0;
  state.q = state.q_v;
  ASSERT_TRUE(orientation.needs_reference());
  test::Rows r = test::fill(orientation, state);
  EXPECT_FALSE(orientation.needs_reference());
  EXPECT_TRUE(orientation.reference_orientation().isApprox(state.tool_v.rotation));
  EXPECT_LT(r.sigma.norm(), 1e-12);
  // Later cycles keep that reference.
  state.q_v(0) += 0.1;
  r = test::fill(orientation, state);
  EXPECT_NEAR(r.sigma.norm(), 0.1, 1e-9);  // joint 1 turns the tool about base z
  EXPECT_NEAR(std::abs(r.sigma(2)), 0.1, 1e-9);
}

TEST(TaskStackFile, SimulationSectionIsKeptAsText) {
  const TaskStackFile f = parse_task_stack(
      kHead +
          "  - type: joint_position\n    target: 0\n    gain: 1\nsimulation:\n  duration: 8\n"
          "  obstacles:\n    - {plane: [1, 0, 0], offset: 0.7}\n",
      "test.yaml");
  ASSERT_TRUE(f.simulation.given());
  EXPECT_EQ(f.simulation.location.line, 7);
  const YAML::Node sim = YAML::Load(f.simulation.value);
  EXPECT_EQ(sim["duration"].as<double>(), 8.0);
  EXPECT_EQ(sim["obstacles"][0]["offset"].as<double>(), 0.7);
}

TEST(TaskStackFile, BackendCheckIsOptional) {
  const test::DhRobot robot = test::lbr4_dh();
  const TaskStackFile f = parse_task_stack(
      "robot: lbr4\nstiffness: 200\nbackend: my_solver\ntasks:\n  - type: joint_position\n"
      "    target: 0\n    gain: 1\n",
      "test.yaml");
  EXPECT_EQ(build_task_stack(f, robot.limits(), TaskRegistry::with_builtins()).backend,
            "my_solver");
}

// --- several tasks at one priority level ---

// Lines 4-21 after kHead: level 1 = height, level 2 = reach + an unnamed wrist task, level 3 =
// an unnamed posture task.
const std::string kSharedLevel = kHead +
                                 "  - type: cartesian_pose\n"
                                 "    name: height\n"
                                 "    axes: [z]\n"
                                 "    min: 0.6\n"
                                 "    gain: 3\n"
                                 "  - level:\n"
                                 "      - type: cartesian_pose\n"
                                 "        name: reach\n"
                                 "        axes: [x, y]\n"
                                 "        target: [0.4, 0.3]\n"
                                 "        gain: 3\n"
                                 "      - type: joint_position\n"
                                 "        joints: [7]\n"
                                 "        target: 0.5\n"
                                 "        gain: 1\n"
                                 "  - type: joint_position\n"
                                 "    target: 0\n"
                                 "    gain: 0.3\n";

TEST(TaskStackLevels, ALevelEntryHoldsSeveralTasks) {
  const TaskStackFile file = parse_task_stack(kSharedLevel, "test.yaml");
  ASSERT_EQ(file.levels.size(), 3u);
  ASSERT_EQ(file.levels[0].size(), 1u);
  ASSERT_EQ(file.levels[1].size(), 2u);
  ASSERT_EQ(file.levels[2].size(), 1u);
  EXPECT_EQ(file.levels[1][0].name(), "reach");
  EXPECT_EQ(file.levels[1][0].location().line, 10);
  // Unnamed tasks are numbered by their place among all the file's tasks.
  EXPECT_EQ(file.levels[1][1].name(), "task3");
  EXPECT_EQ(file.levels[1][1].index(), 3);
  EXPECT_EQ(file.levels[2][0].name(), "task4");

  const test::DhRobot robot = test::lbr4_dh();
  const TaskStack stack = build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
  ASSERT_EQ(stack.tasks.size(), 4u);
  ASSERT_EQ(stack.levels.size(), 3u);
  EXPECT_EQ(stack.levels[0].name, "height");
  EXPECT_EQ(stack.levels[1].name, "reach+task3");
  ASSERT_EQ(stack.levels[1].tasks.size(), 2u);
  EXPECT_EQ(stack.levels[1].tasks[0], stack.tasks[1].get());
  EXPECT_EQ(stack.levels[1].tasks[1], stack.tasks[2].get());
  EXPECT_EQ(stack.levels[1].tasks[0]->rows(), 2);
  EXPECT_EQ(stack.levels[1].tasks[1]->rows(), 1);
  EXPECT_DOUBLE_EQ(stack.levels[1].tasks[1]->sigma_min()(0), 0.5);
  EXPECT_EQ(stack.levels[2].tasks[0]->rows(), 7);
}

TEST(TaskStackLevels, LevelsSurviveAMoveOfTheStack) {
  TaskStack moved = load(kSharedLevel);
  const Task* reach = moved.tasks[1].get();
  const TaskStack stack = std::move(moved);
  EXPECT_EQ(stack.levels[1].tasks[0], reach);
  EXPECT_EQ(stack.levels[1].tasks[0], stack.tasks[1].get());
}

// Existing files: every plain entry is a level of its own, named after its task (the Resolver's
// one-task-per-level naming).
TEST(TaskStackLevels, ShippedScenariosHaveOneTaskPerLevel) {
  for (const char* name : {"table2_point_to_point.yaml", "table3_cup_holding.yaml"}) {
    SCOPED_TRACE(name);
    const TaskStack stack = load_file_for_test(scenario(name));
    ASSERT_EQ(stack.levels.size(), stack.tasks.size());
    for (std::size_t i = 0; i < stack.tasks.size(); ++i) {
      ASSERT_EQ(stack.levels[i].tasks.size(), 1u);
      EXPECT_EQ(stack.levels[i].tasks[0], stack.tasks[i].get());
      EXPECT_EQ(stack.levels[i].name, stack.tasks[i]->name());
    }
  }
}

TEST(TaskStackLevels, ALevelOfOneTaskIsAllowed) {
  const TaskStack s = load(kHead +
                           "  - level:\n"
                           "      - type: joint_position\n"
                           "        target: 0\n"
                           "        gain: 1\n");
  ASSERT_EQ(s.levels.size(), 1u);
  EXPECT_EQ(s.levels[0].tasks.size(), 1u);
  EXPECT_EQ(s.levels[0].name, "task1");
}

TEST(TaskStackLevels, HandBuiltEmptyLevelIsAnError) {
  TaskStackFile file = parse_task_stack(kSharedLevel, "test.yaml");
  file.levels[1].clear();
  const test::DhRobot robot = test::lbr4_dh();
  try {
    build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
    ADD_FAILURE() << "expected an error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("level 2 has no tasks"), std::string::npos) << e.what();
  }
}

// --- errors: each names the file, the line and the field ---

TEST(TaskStackErrors, UnknownTaskType) {
  expect_error(kHead + "  - type: jiont_position\n    target: 0\n    gain: 1\n", 4,
               {"unknown task type 'jiont_position'", "joint_position", "cartesian_pose"});
}

TEST(TaskStackErrors, UnknownBackend) {
  expect_error(
      "robot: lbr4\nstiffness: 200\nbackend: qpoases\ntasks:\n  - type: joint_position\n"
      "    target: 0\n    gain: 1\n",
      3, {"'backend'", "unknown backend 'qpoases'", "active_set"});
}

TEST(TaskStackErrors, WrongVectorLength) {
  expect_error(
      kHead + "  - type: joint_position\n    name: home\n    target: [0, 0, 0]\n    gain: 1\n", 6,
      {"'target'", "list of 7 numbers", "got a list of 3", "'home'"});
  expect_error(
      kHead + "  - type: cartesian_pose\n    axes: [x, y]\n    target: 0\n    gain: [1, 2, 3]\n", 7,
      {"'gain'", "list of 2"});
  expect_error(
      "robot: lbr4\nstiffness: 200\nlimits:\n  torque: [1, 2]\ntasks:\n"
      "  - type: joint_position\n    target: 0\n    gain: 1\n",
      4, {"'limits.torque'", "list of 7"});
}

TEST(TaskStackErrors, MinGreaterThanMax) {
  expect_error(kHead +
                   "  - type: cartesian_pose\n    axes: [x, y, z]\n    min: [0.5, 0, 0]\n"
                   "    max: [0.2, 1, 1]\n    gain: 3\n",
               6, {"'min'", "row 1", "greater than max"});
}

TEST(TaskStackErrors, NonOrthonormalSubspace) {
  expect_error(kHead +
                   "  - type: wrench\n    subspace: [[1, 1, 0, 0, 0, 0]]\n    target: 0\n"
                   "    gain: 1\n",
               5, {"'subspace'", "orthonormal"});
  expect_error(kHead +
                   "  - type: wrench\n    subspace: [[1, 0, 0, 0, 0]]\n    target: 0\n"
                   "    gain: 1\n",
               5, {"'subspace'", "x 6 matrix"});
  expect_error(kHead + "  - type: wrench\n    axes: [x, fx]\n    target: 0\n    gain: 1\n", 5,
               {"'axes'", "unknown axis 'fx'", "rx"});
  expect_error(kHead + "  - type: joint_torque\n    joints: [1, 9]\n    target: 0\n    gain: 1\n",
               5, {"'joints'", "between 1 and 7"});
  expect_error(kHead + "  - type: joint_torque\n    axes: [x]\n    target: 0\n    gain: 1\n", 5,
               {"'axes'", "joint space"});
}

TEST(TaskStackErrors, NonPositiveGain) {
  expect_error(kHead + "  - type: joint_position\n    target: 0\n    gain: 0\n", 6,
               {"'gain'", "positive gain"});
  expect_error(kHead + "  - type: joint_position\n    target: 0\n", 4, {"'gain'", "missing"});
}

TEST(TaskStackErrors, RobotFieldOfTheWrongType) {
  expect_error(
      "robot: [lbr4]\nstiffness: 200\ntasks:\n  - type: joint_position\n    target: 0\n"
      "    gain: 1\n",
      1, {"'robot'", "robot name"});
  expect_error(
      "robot:\n  model: lbr4\nstiffness: 200\ntasks:\n  - type: joint_position\n"
      "    target: 0\n    gain: 1\n",
      2, {"'robot.model'", "unknown field", "name, urdf, base, tip, frames"});
  expect_error(
      "robot:\n  base: world\nstiffness: 200\ntasks:\n  - type: joint_position\n"
      "    target: 0\n    gain: 1\n",
      1, {"'robot'", "missing 'name'"});
  expect_error(
      "robot:\n  name: lbr4\n  frames:\n    cam: {xyz: [0, 0, 1]}\nstiffness: 200\ntasks:\n"
      "  - type: joint_position\n    target: 0\n    gain: 1\n",
      4, {"'robot.frames.cam'", "missing field 'link'"});
  expect_error(
      "robot:\n  name: lbr4\n  frames:\n    cam: {link: link_7, xyz: [0, 1]}\nstiffness: 200\n"
      "tasks:\n  - type: joint_position\n    target: 0\n    gain: 1\n",
      4, {"'robot.frames.cam.xyz'", "a list of 3 numbers"});
  expect_error("stiffness: 200\ntasks:\n  - type: joint_position\n    target: 0\n    gain: 1\n", 1,
               {"'robot'", "missing"});
}

TEST(TaskStackErrors, NaN) {
  expect_error(kHead + "  - type: joint_position\n    target: .nan\n    gain: 1\n", 5,
               {"'target'", "NaN"});
  expect_error(kHead +
                   "  - type: cartesian_pose\n    axes: [x, y]\n    min: [0, .NaN]\n"
                   "    gain: 1\n",
               6, {"'min'", "NaN"});
  expect_error(
      "robot: lbr4\nstiffness: 200\nrho: .nan\ntasks:\n  - type: joint_position\n"
      "    target: 0\n    gain: 1\n",
      3, {"'rho'"});
}

// Scalars YAML does not read as numbers but that are meant as ones are named for what they are,
// not as words in a list of numbers or where a number belongs.
TEST(TaskStackErrors, NanSpelledPlainAndNumbersBeyondADouble) {
  expect_error(kHead +
                   "  - type: cartesian_pose\n    axes: [x, y, z]\n    target: [0.4, nan, 0.6]\n"
                   "    gain: 1\n",
               6, {"'target'", "entry 2: NaN is not allowed"});
  expect_error(kHead + "  - type: joint_position\n    target: NaN\n    gain: 1\n", 5,
               {"'target'", "NaN is not allowed"});
  expect_error(kHead + "  - type: joint_position\n    target: 0\n    gain: 1e400\n", 6,
               {"'gain'", "number out of range: '1e400' overflows a double"});
  expect_error(kHead +
                   "  - type: joint_position\n    target: [0, 0, -1e400, 0, 0, 0, 0]\n"
                   "    gain: 1\n",
               5, {"'target'", "entry 3: number out of range", "overflows a double"});
  expect_error(kHead +
                   "  - type: wrench\n    subspace: [[1, nan, 0, 0, 0, 0]]\n    target: 0\n"
                   "    gain: 1\n",
               5, {"'subspace'", "matrix entry (1, 2): NaN is not allowed"});
  expect_error(
      "robot: lbr4\nstiffness: 200\nrho: 1e400\ntasks:\n  - type: joint_position\n"
      "    target: 0\n    gain: 1\n",
      3, {"'rho'", "out of range"});
  expect_error(
      "robot: lbr4\nstiffness: 200\nlimits:\n  torque: [10, nan, 10, 10, 10, 10, 10]\ntasks:\n"
      "  - type: joint_position\n    target: 0\n    gain: 1\n",
      4, {"'limits.torque'", "entry 2: NaN is not allowed"});
  // A word that merely starts like a number stays a word.
  expect_error(kHead +
                   "  - type: cartesian_pose\n    axes: [x, y]\n    target: [0, 1e400x]\n"
                   "    gain: 1\n",
               6, {"'target'", "a list must hold only numbers or only words"});
}

TEST(TaskStackErrors, EmptyStack) {
  expect_error("robot: lbr4\nstiffness: 200\ntasks: []\n", 3,
               {"'tasks'", "empty stack: at least one task"});
  expect_error("robot: lbr4\nstiffness: 200\ntasks:\n", 3, {"'tasks'", "empty stack"});
}

TEST(TaskStackErrors, UnreadableFile) {
  try {
    read_task_stack_file("/nonexistent/dir/stack.yaml");
    ADD_FAILURE() << "expected an error";
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/nonexistent/dir/stack.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("cannot open"), std::string::npos) << what;
  }
}

TEST(TaskStackErrors, YamlSyntaxErrorWithItsLine) {
  expect_error(kHead + "  - type: joint_position\n    target: 0: 1\n    gain: 1\n", 5,
               {"YAML syntax error"});
  expect_error(kHead + "  - type: joint_position\n    target: [0, 1\n", 6, {"YAML syntax error"});
}

TEST(TaskStackErrors, UnknownFields) {
  expect_error(
      "robot: lbr4\ncontrolrate: 500\nstiffness: 200\ntasks:\n  - type: joint_position\n"
      "    target: 0\n    gain: 1\n",
      2, {"'controlrate'", "unknown top-level field", "control_rate"});
  expect_error(kHead + "  - type: joint_position\n    target: 0\n    gian: 1\n    gain: 1\n", 6,
               {"'gian'", "unknown field"});
  expect_error(
      "robot: lbr4\nstiffness: 200\nlimits:\n  velocity_dgs: 20\ntasks:\n"
      "  - type: joint_position\n    target: 0\n    gain: 1\n",
      4, {"'limits.velocity_dgs'", "unknown limit", "velocity_deg"});
  expect_error(kHead +
                   "  - type: cartesian_pose\n    axes: [x]\n    reference_rpy: [0, 0, 0]\n"
                   "    target: 0\n    gain: 1\n",
               6, {"'reference_rpy'", "no orientation rows"});
  expect_error(kHead + "  - type: cartesian_pose\n    target_deg: 0\n    gain: 1\n", 5,
               {"'target_deg'", "joint_position"});
}

TEST(TaskStackErrors, EmptyFileAndDuplicateKeys) {
  expect_error("", 1, {"must be a mapping"});
  expect_error("# only a comment\n", 1, {"must be a mapping"});
  expect_error(
      "robot: lbr4\nstiffness: 200\nrobot: iiwa14\ntasks:\n  - type: joint_position\n"
      "    target: 0\n    gain: 1\n",
      3, {"'robot'", "given twice"});
  expect_error(kHead + "  - type: joint_position\n    target: 0\n    gain: 1\n    gain: 2\n", 7,
               {"'gain'", "given twice"});
  expect_error(kHead + "  - type:\n    target: 0\n    gain: 1\n", 4, {"type", "expected a word"});
  expect_error(kHead + "  - joint_position\n", 4, {"tasks[1]", "expected a mapping"});
}

TEST(TaskStackErrors, OtherFieldErrors) {
  const std::string task = "  - type: joint_position\n    target: 0\n    gain: 1\n";
  expect_error("robot: lbr4\nstiffness: 200\nfreezing: relax\ntasks:\n" + task, 3,
               {"'freezing'", "shifted_band", "relax_violated"});
  // A removed field is an error that says so, whatever its value was.
  for (const char* value : {"keep", "single_joint", "all"}) {
    expect_error(
        "robot: lbr4\nstiffness: 200\nequality_slacks: " + std::string(value) + "\ntasks:\n" + task,
        3, {"'equality_slacks'", "removed", "delete the line"});
  }
  expect_error("robot: lbr4\nstiffness: 200\ncontrol_rate: -500\ntasks:\n" + task, 3,
               {"'control_rate'", "positive"});
  expect_error("robot: lbr4\nstiffness: 200\nlimits:\n  velocity_deg: 200\ntasks:\n" + task, 4,
               {"'limits.velocity_deg'", "joint 1", "200 deg/s", "robot's own limit 110 deg/s"});
  expect_error("robot: lbr4\nstiffness: 200\nlimits:\n  torque: 0\ntasks:\n" + task, 4,
               {"'limits.torque'", "positive"});
  expect_error(
      "robot: lbr4\nstiffness: 200\nlimits:\n  velocity: 1\n  velocity_deg: 20\ntasks:\n" + task, 5,
      {"'limits.velocity_deg'", "twice"});
  expect_error("robot: lbr4\nstiffness: 200\ntasks: []\n", 3, {"'tasks'", "empty stack"});
  expect_error(
      kHead + task + "  - type: joint_position\n    name: task1\n    target: 0\n    gain: 1\n", 7,
      {"'name'", "used twice"});
  expect_error(kHead + "  - type: joint_position\n    target: 0\n    min: 0\n    gain: 1\n", 6,
               {"'min'", "either 'target' or 'min'/'max'"});
  expect_error(kHead + "  - type: joint_position\n    gain: 1\n", 4, {"missing bounds"});
  expect_error(kHead + "  - type: cartesian_pose\n    axes: [x, x]\n    target: 0\n    gain: 1\n",
               5, {"'axes'", "twice"});
  expect_error(kHead +
                   "  - type: cartesian_pose\n    axes: [rx]\n    reference_orientation: start\n"
                   "    target: 0\n    gain: 1\n",
               6, {"'reference_orientation'", "initial"});
  expect_error(kHead +
                   "  - type: cartesian_pose\n    axes: [rx]\n"
                   "    reference_orientation: [[1, 0, 0], [0, 1, 0], [0, 0, 2]]\n"
                   "    target: 0\n    gain: 1\n",
               6, {"'reference_orientation'", "rotation matrix"});
}

// --- errors in level entries: each names the line and the field ---

const std::string kTask8 = "      - type: joint_position\n        target: 0\n        gain: 1\n";

TEST(TaskStackLevelErrors, EmptyOrMissingLevelList) {
  expect_error(kHead + "  - level: []\n", 4,
               {"'tasks[1].level'", "non-empty list of task mappings", "got an empty list"});
  expect_error(kHead + "  - level:\n", 4, {"'tasks[1].level'", "got nothing"});
}

TEST(TaskStackLevelErrors, LevelThatIsNotAList) {
  expect_error(kHead + "  - level:\n      type: joint_position\n      target: 0\n      gain: 1\n",
               5, {"'tasks[1].level'", "got a mapping", "'- type:'"});
  expect_error(kHead + "  - level: 2\n", 4,
               {"'tasks[1].level'", "got '2'", "its place in 'tasks'"});
}

TEST(TaskStackLevelErrors, UnknownKeyInALevelEntry) {
  expect_error(kHead + "  - level:\n" + kTask8 + "    name: group\n", 8,
               {"'tasks[1].name'", "unknown field in a level entry", "only 'level'"});
}

TEST(TaskStackLevelErrors, DuplicateTaskNames) {
  // Across levels: reported at the second task.
  expect_error(kHead + "  - type: joint_position\n    name: a\n    target: 0\n    gain: 1\n" +
                   "  - level:\n      - type: joint_position\n        name: a\n" +
                   "        target: 0\n        gain: 1\n",
               9, {"'name'", "'a' is used twice", "first by the task at line 4"});
  // Within one level.
  expect_error(kHead + "  - level:\n      - type: joint_position\n        name: b\n" +
                   "        target: 0\n        gain: 1\n      - type: joint_position\n" +
                   "        name: b\n        target: 0\n        gain: 1\n",
               9, {"'name'", "'b' is used twice"});
}

TEST(TaskStackLevelErrors, NestedLevel) {
  expect_error(kHead + "  - level:\n      - level:\n    " + kTask8, 5,
               {"'tasks[1].level[1]'", "cannot be nested"});
}

TEST(TaskStackLevelErrors, LevelItemThatIsNotATask) {
  expect_error(kHead + "  - level: [joint_position]\n", 4,
               {"'tasks[1].level[1]'", "expected a mapping"});
  expect_error(kHead + "  - level:\n" + kTask8 + "      - target: 0\n        gain: 1\n", 8,
               {"'tasks[1].level[2]'", "missing required field 'type'"});
}

TEST(TaskStackLevelErrors, EntryWithNeitherTypeNorLevel) {
  expect_error(kHead + "  - name: x\n    target: 0\n    gain: 1\n", 4,
               {"'tasks[1]'", "missing required field 'type'", "'level'"});
}

TEST(TaskStackLevelErrors, FieldErrorInATaskOfALevel) {
  expect_error(kHead + "  - level:\n" + kTask8 +
                   "      - type: joint_position\n        name: b\n        target: 0\n" +
                   "        gain: 0\n",
               11, {"task 2 'b' (joint_position)", "'gain'", "positive gain"});
  expect_error(kHead + "  - level:\n" + kTask8 + "      - type: jiont_position\n" +
                   "        target: 0\n        gain: 1\n",
               8, {"task 2", "unknown task type 'jiont_position'"});
}

TEST(TaskStackLevelErrors, LevelWrittenInsideATask) {
  // An entry with 'type' is one task: a list of tasks under its 'level' is reported as such,
  // and a built-in type does not read a 'level' field of any other kind.
  expect_error(kHead + "  - type: joint_position\n    target: 0\n    gain: 1\n    level:\n" +
                   "      - type: joint_position\n        target: 0\n        gain: 1\n",
               7, {"'level'", "task 1 'task1'", "is one task", "'- level: [...]'"});
  expect_error(kHead + "  - type: joint_position\n    target: 0\n    gain: 1\n    level: 2\n", 7,
               {"'level'", "unknown field for task type 'joint_position'", "'- level: [...]'"});
}

}  // namespace
}  // namespace hitask
