// Tasks on named frames: `robot:` mappings and `frame:` fields in task-stack files, the rows a
// frame task writes, the wrench estimate at a frame, and the resolver on dual_lbr4 with six
// frames in use (no allocation over 10,000 cycles).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../../examples/dual_arm_carry/relative_position_task.hpp"
#include "allocation_counter.hpp"
#include "hitask/core/error.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/solvers/active_set_solver.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"

namespace hitask {
namespace {

const std::string kGripper = std::string(HITASK_SOURCE_DIR) + "/tests/data/lbr4_gripper.urdf";

// The message of the FileError that building `yaml` against `robot` throws ("" if none).
std::string error_of(const std::string& yaml, const KdlRobot& robot) {
  try {
    build_task_stack(parse_task_stack(yaml, "frames.yaml"), robot, TaskRegistry::with_builtins());
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST(FrameTasks, FileFramesAreCheckedAgainstTheRobotAtTheField) {
  const KdlRobot gripper = KdlRobot::from_urdf_file(kGripper);
  const std::string head = "robot: lbr4_gripper.urdf\nstiffness: 200\ntasks:\n";
  std::string message = error_of(head +
                                     "  - type: cartesian_pose\n    axes: [z]\n    min: 0.5\n"
                                     "    gain: 1\n    frame: lens\n",
                                 gripper);
  EXPECT_NE(message.find("frames.yaml:8:12: "), std::string::npos) << message;
  EXPECT_NE(message.find("unknown frame 'lens'; the robot's frames are: link_0, link_1"),
            std::string::npos)
      << message;
  // No frame on a tree without a tool frame: the task must name one.
  message = error_of(head + "  - type: wrench\n    axes: [z]\n    max: 5\n", gripper);
  EXPECT_NE(message.find("frames.yaml:4:"), std::string::npos) << message;
  EXPECT_NE(message.find("has no tool frame"), std::string::npos) << message;
  EXPECT_EQ(
      error_of(
          head + "  - type: wrench\n    axes: [z]\n    max: 5\n    gain: 1\n    frame: camera\n",
          gripper),
      "");
}

TEST(FrameTasks, RobotMappingLoadsUrdfRelativeToTheFileWithFrames) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("hitask_frames_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir / "robots");
  std::filesystem::copy_file(kGripper, dir / "robots" / "gripper.urdf",
                             std::filesystem::copy_options::overwrite_existing);
  const std::filesystem::path stack = dir / "stack.yaml";
  std::ofstream(stack) << "robot:\n  urdf: robots/gripper.urdf\n  tip: flange\n  frames:\n"
                          "    lens: {link: camera, xyz: [0, 0, 0.02], rpy_deg: [0, 90, 0]}\n"
                          "stiffness: 200\ntasks:\n"
                          "  - type: cartesian_pose\n    axes: [z]\n    min: 0.5\n    gain: 1\n"
                          "  - type: cartesian_pose\n    name: look\n    axes: [x]\n    max: 1\n"
                          "    gain: 1\n"
                          "    frame: lens\n";
  const TaskStackFile file = read_task_stack_file(stack.string());
  EXPECT_EQ(file.robot.value, (dir / "robots" / "gripper.urdf").string());
  EXPECT_EQ(file.robot_tip.value, "flange");
  ASSERT_EQ(file.robot_frames.size(), 1u);
  EXPECT_EQ(file.robot_frames[0].link, "camera");
  EXPECT_LE((file.robot_frames[0].offset.rotation.col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
  std::filesystem::remove_all(dir);
}

// The rows of a pose task on a frame are the frame's pose and Jacobian; of a wrench task, the
// estimate from the joints on the frame's path only.
TEST(FrameTasks, FrameTaskRowsComeFromTheirFrame) {
  const KdlRobot robot = KdlRobot::from_urdf_file(kGripper);
  const int n = robot.dof();
  const Eigen::MatrixXd K = 300.0 * Eigen::MatrixXd::Identity(n, n);
  CartesianPoseTask pose("camera_pose", "camera");
  WrenchTask wrench("camera_wrench", "camera");
  pose.bind_frames({robot.find_frame("camera")});
  wrench.bind_frames({robot.find_frame("camera")});
  pose.prepare(n);
  wrench.prepare(n);
  FrameKinematics frames;
  frames.setup(robot, {robot.find_frame("camera")}, {robot.find_frame("camera")}, 1e-3);
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, 0.1, 0.6);
  q.tail(2).setConstant(0.01);
  Eigen::VectorXd q_v = q;
  q_v.tail(2).array() += 0.02;  // only the fingers are deflected
  frames.update(robot, q_v, q, K);
  Pose tool;
  Jacobian J = Jacobian::Zero(6, n);
  WrenchEstimator tool_wrench(n);
  const TaskContext context{q, q_v, tool, J, tool, J, K, tool_wrench, 0.002, &frames};
  Eigen::MatrixXd A(6, n);
  Eigen::VectorXd lo(6), hi(6), sigma(6);
  pose.fill_rows(context, A, lo, hi, sigma);
  EXPECT_LE((sigma.head<3>() - frames.pose_v(robot.find_frame("camera")).position).norm(), 1e-15);
  EXPECT_LE((A - frames.jacobian_v(robot.find_frame("camera"))).cwiseAbs().maxCoeff(), 0.0);
  wrench.fill_rows(context, A, lo, hi, sigma);
  EXPECT_LE(sigma.cwiseAbs().maxCoeff(), 1e-12);  // finger torques do not reach the camera
  EXPECT_EQ(A.rightCols(2).cwiseAbs().maxCoeff(), 0.0);
  q_v(3) += 0.01;
  frames.update(robot, q_v, q, K);
  wrench.fill_rows(context, A, lo, hi, sigma);
  const Jacobian& Jc = frames.jacobian(robot.find_frame("camera"));
  // J^T h = K (q_v - q) on the path's joints, for the static balance the estimate inverts.
  const Eigen::VectorXd tau = (K * (q_v - q)).head(7);
  EXPECT_LE((Jc.leftCols(7).transpose() * sigma - tau).norm(), 1e-3 * tau.norm());
}

// Six frames on two arms: every cycle evaluates them once, without allocating.
TEST(FrameTasks, DualLbr4StackWithSixFramesResolvesWithoutAllocating) {
  const KdlRobot robot = KdlRobot::builtin("dual_lbr4");
  const std::string yaml = R"(robot: dual_lbr4
stiffness: 500
tasks:
  - level:
      - {type: cartesian_pose, name: left_elbow, frame: left_link_4, axes: [z], min: 0.3, gain: 5}
      - {type: cartesian_pose, name: right_elbow, frame: right_link_4, axes: [z], min: 0.3, gain: 5}
  - level:
      - {type: cartesian_pose, name: left_reach, frame: left_tool, axes: [x, y, z], target: [0.5, 0.2, 0.6], gain: 5}
      - {type: cartesian_pose, name: right_reach, frame: right_tool, axes: [x, y, z], target: [0.5, -1.2, 0.6], gain: 5}
  - level:
      - {type: wrench, name: left_push, frame: left_tool, axes: [z], max: 10, gain: 5}
      - {type: cartesian_pose, name: left_wrist, frame: left_link_6, axes: [z], min: 0.2, gain: 5}
      - {type: cartesian_pose, name: right_shoulder, frame: right_link_2, axes: [z], min: 0.2, gain: 5}
  - type: joint_position
    name: posture
    target: 0
    gain: 1
)";
  TaskStack stack =
      build_task_stack(parse_task_stack(yaml, "dual.yaml"), robot, TaskRegistry::with_builtins());
  ActiveSetSolver solver;
  Resolver resolver(robot, stack.stiffness, stack.levels, solver, resolver_options(stack));
  EXPECT_EQ(resolver.frame_kinematics().frames().size(), 6u);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(14, 0.3), q_v = q;
  Eigen::VectorXd qd = Eigen::VectorXd::Zero(14), qd_prev = qd;
  const auto step = [&] {
    resolver.resolve(q, q_v, qd_prev, qd);
    q_v += stack.period * qd;
    q += 0.5 * (q_v - q);
    qd_prev = qd;
  };
  for (int cycle = 0; cycle < 100; ++cycle)
    step();
  int ok = 0;
  test::AllocationScope scope;
  for (int cycle = 0; cycle < 10000; ++cycle) {
    step();
    ok += resolver.report().outcome == ResolveOutcome::ok;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(ok, 10000);
  EXPECT_TRUE(q_v.allFinite());
  // The reach targets are met by both arms' tool frames.
  const Pose& left = resolver.frame_kinematics().pose_v(robot.find_frame("left_tool"));
  const Pose& right = resolver.frame_kinematics().pose_v(robot.find_frame("right_tool"));
  EXPECT_LE((left.position - Eigen::Vector3d(0.5, 0.2, 0.6)).norm(), 1e-3);
  EXPECT_LE((right.position - Eigen::Vector3d(0.5, -1.2, 0.6)).norm(), 1e-3);
}

TEST(FrameTasks, JointTasksSelectJointsByName) {
  const KdlRobot robot = KdlRobot::builtin("dual_lbr4");
  const std::string head = "robot: dual_lbr4\nstiffness: 200\ntasks:\n";
  const TaskStack stack = build_task_stack(
      parse_task_stack(head + "  - type: joint_torque\n    joints: [right_A1, left_E1]\n"
                              "    max: 5\n    gain: 1\n",
                       "names.yaml"),
      robot, TaskRegistry::with_builtins());
  const Eigen::MatrixXd& S = stack.tasks.front()->subspace();
  ASSERT_EQ(S.rows(), 2);
  EXPECT_EQ(S(0, 7), 1.0);
  EXPECT_EQ(S(1, 2), 1.0);
  const std::string message =
      error_of(head +
                   "  - type: joint_position\n    joints: [left_A1, left_A9]\n    target: 0\n"
                   "    gain: 1\n",
               robot);
  EXPECT_NE(message.find("frames.yaml:5:13: "), std::string::npos) << message;
  EXPECT_NE(message.find("unknown joint 'left_A9', expected one of left_A1, left_A2"),
            std::string::npos)
      << message;
}

// Every file in scenarios/ builds against its own robot (with the example's task type for the
// bar), and a resolver takes it.
TEST(FrameTasks, EveryShippedScenarioLoadsOnItsRobot) {
  TaskRegistry registry = TaskRegistry::with_builtins();
  carry::register_relative_position(registry);
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(HITASK_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() != ".yaml")
      continue;
    SCOPED_TRACE(entry.path().string());
    const TaskStackFile file = read_task_stack_file(entry.path().string());
    ChainOptions options;
    options.base_link = file.robot_base.value;
    options.tip_link = file.robot_tip.value;
    KdlRobot robot = load_robot(file.robot.value, options);
    TaskStack stack = build_task_stack(file, robot, registry);
    robot.set_limits(stack.limits);
    ActiveSetSolver solver;
    EXPECT_NO_THROW(
        Resolver(robot, stack.stiffness, stack.levels, solver, resolver_options(stack)));
    ++count;
  }
  EXPECT_GE(count, 8);
}

TEST(FrameTasks, ResolverRefusesUnknownFramesAndAMissingToolFrame) {
  const KdlRobot robot = KdlRobot::from_urdf_file(kGripper);
  ActiveSetSolver solver;
  const Eigen::MatrixXd K = 100.0 * Eigen::MatrixXd::Identity(9, 9);
  CartesianPoseTask unknown("reach", "palm");
  try {
    Resolver resolver(robot, K, TaskHierarchy({{"reach", {&unknown}}}), solver);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("task 'reach': unknown frame 'palm'"), std::string::npos);
  }
  CartesianPoseTask tool("reach");
  try {
    Resolver resolver(robot, K, TaskHierarchy({{"reach", {&tool}}}), solver);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("the robot has none"), std::string::npos);
  }
}

}  // namespace
}  // namespace hitask
