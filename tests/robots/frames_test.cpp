// Named frames of robot trees: every frame's pose and Jacobian against finite differences and
// against the tool-frame evaluation of the same path, the Jacobian's zero columns off the path,
// frames with offsets, tree dynamics against the chain's, and allocation-free frame calls.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "hitask/core/error.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "robot_test_helpers.hpp"

namespace hitask {
namespace {

using test::random_q;
using test::rotation_vector;

const std::string kGripper = std::string(HITASK_SOURCE_DIR) + "/tests/data/lbr4_gripper.urdf";

Pose frame_pose(const KdlRobot& robot, const Eigen::VectorXd& q, int frame, Jacobian* J = nullptr) {
  std::vector<Pose> poses(1);
  std::vector<Jacobian> jacobians(1, Jacobian::Zero(6, robot.dof()));
  robot.frames_pose_and_jacobian(q, {frame}, poses, jacobians);
  if (J != nullptr)
    *J = jacobians.front();
  return poses.front();
}

// Central differences of the frame's pose: linear velocity and angular velocity per joint.
Jacobian numeric_jacobian(const KdlRobot& robot, const Eigen::VectorXd& q, int frame) {
  const double h = 1e-6;
  Jacobian J(6, robot.dof());
  for (int j = 0; j < robot.dof(); ++j) {
    Eigen::VectorXd plus = q, minus = q;
    plus(j) += h;
    minus(j) -= h;
    const Pose a = frame_pose(robot, plus, frame);
    const Pose b = frame_pose(robot, minus, frame);
    J.col(j).head<3>() = (a.position - b.position) / (2 * h);
    J.col(j).tail<3>() = rotation_vector(a.rotation * b.rotation.transpose()) / (2 * h);
  }
  return J;
}

TEST(RobotFrames, GripperTreeHasEveryLinkAsAFrame) {
  const KdlRobot robot = KdlRobot::from_urdf_file(kGripper);
  ASSERT_EQ(robot.dof(), 9);
  EXPECT_FALSE(robot.has_tool_frame());
  EXPECT_FALSE(robot.is_chain());
  EXPECT_EQ(robot.joint_names()[7], "finger_left_joint");
  EXPECT_EQ(robot.joint_kinds()[8], JointKind::prismatic);
  for (const char* link : {"link_0", "link_7", "camera", "flange", "gripper", "finger_left"})
    EXPECT_GE(robot.find_frame(link), 1) << link;
  EXPECT_EQ(robot.frame_joints(robot.find_frame("camera")),
            (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(robot.frame_joints(robot.find_frame("finger_right")),
            (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 8}));
  EXPECT_TRUE(robot.frame_joints(robot.find_frame("link_0")).empty());
  // Every link is a body, with its parent.
  ASSERT_EQ(robot.bodies().size(), 12u);
  for (std::size_t b = 0; b < robot.bodies().size(); ++b)
    EXPECT_LT(robot.bodies()[b].parent, static_cast<int>(b));
}

TEST(RobotFrames, EveryFrameMatchesFiniteDifferencesAndIsZeroOffItsPath) {
  ChainOptions options;
  options.frames.push_back(FrameDefinition{"grasp", "finger_left", {}});
  options.frames.back().offset.position << 0.01, -0.02, 0.03;
  options.frames.back().offset.rotation =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const KdlRobot robot = KdlRobot::from_urdf_file(kGripper, options);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(robot.limits(), rng);
    for (int f = 1; f < robot.frame_count(); ++f) {
      Jacobian J;
      frame_pose(robot, q, f, &J);
      const Jacobian numeric = numeric_jacobian(robot, q, f);
      EXPECT_LE((J - numeric).cwiseAbs().maxCoeff(), 1e-7) << robot.frame_name(f);
      const std::vector<int> path = robot.frame_joints(f);
      for (int j = 0; j < robot.dof(); ++j) {
        if (std::find(path.begin(), path.end(), j) == path.end()) {
          EXPECT_EQ(J.col(j).cwiseAbs().maxCoeff(), 0.0) << robot.frame_name(f) << " joint " << j;
        }
      }
    }
  }
}

// A frame evaluated in the one tree pass equals the tool frame of the model whose tip is that
// link, which runs the chain path.
TEST(RobotFrames, TreePassAgreesWithTheChainEvaluationOfTheSamePath) {
  const KdlRobot tree = KdlRobot::from_urdf_file(kGripper);
  std::mt19937 rng(5);
  for (const char* link : {"link_3", "camera", "gripper", "finger_left", "finger_right"}) {
    ChainOptions options;
    options.tip_link = link;
    const KdlRobot tipped = KdlRobot::from_urdf_file(kGripper, options);
    const int f = tree.find_frame(link);
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = random_q(tree.limits(), rng);
      Jacobian J, J_tool(6, tipped.dof());
      const Pose p = frame_pose(tree, q, f, &J);
      Pose tool;
      tipped.pose_and_jacobian(q, tool, J_tool);
      EXPECT_LE((p.position - tool.position).cwiseAbs().maxCoeff(), 1e-12) << link;
      EXPECT_LE((p.rotation - tool.rotation).cwiseAbs().maxCoeff(), 1e-12) << link;
      EXPECT_LE((J - J_tool).cwiseAbs().maxCoeff(), 1e-12) << link;
    }
  }
}

TEST(RobotFrames, OffsetFrameIsTheLinkFrameComposedWithTheOffset) {
  Pose offset;
  offset.position << 0.1, 0.0, -0.05;
  offset.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  ChainOptions options;
  options.frames.push_back(FrameDefinition{"lens", "camera", offset});
  const KdlRobot robot = KdlRobot::from_urdf_file(kGripper, options);
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(9, 0.1, 0.5);
  const Pose link = frame_pose(robot, q, robot.find_frame("camera"));
  const Pose lens = frame_pose(robot, q, robot.find_frame("lens"));
  EXPECT_LE((lens.position - (link.position + link.rotation * offset.position)).norm(), 1e-14);
  EXPECT_LE((lens.rotation - link.rotation * offset.rotation).norm(), 1e-14);
  EXPECT_EQ(robot.frame_link(robot.find_frame("lens")), "camera");
}

// dual_lbr4 is two lbr4 side by side: its frames are theirs shifted by the mount, its dynamics
// block diagonal with theirs (one chain solver per arm; tests/robots/dynamics_test.cpp checks
// the tree solver of a tree that does not split into chains).
TEST(RobotFrames, DualLbr4IsTwoLbr4) {
  const KdlRobot dual = KdlRobot::builtin("dual_lbr4");
  const KdlRobot single = KdlRobot::builtin("lbr4");
  ASSERT_EQ(dual.dof(), 14);
  EXPECT_EQ(dual.joint_names()[0], "left_A1");
  EXPECT_EQ(dual.joint_names()[7], "right_A1");
  std::mt19937 rng(11);
  const Eigen::Vector3d mount(0.0, -1.0, 0.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(dual.limits(), rng);
    for (int side = 0; side < 2; ++side) {
      const Eigen::VectorXd q_arm = q.segment(7 * side, 7);
      Jacobian J;
      const Pose p =
          frame_pose(dual, q, dual.find_frame(side == 0 ? "left_tool" : "right_tool"), &J);
      Pose ref;
      Jacobian J_ref(6, 7);
      single.pose_and_jacobian(q_arm, ref, J_ref);
      EXPECT_LE((p.position - (ref.position + side * mount)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE((p.rotation - ref.rotation).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE((J.middleCols(7 * side, 7) - J_ref).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_EQ(J.middleCols(7 * (1 - side), 7).cwiseAbs().maxCoeff(), 0.0);
    }
    const Eigen::VectorXd qd = Eigen::VectorXd::LinSpaced(14, -0.5, 0.8);
    Eigen::MatrixXd M, M_arm;
    Eigen::VectorXd c(14), g(14), c_arm(7), g_arm(7);
    dual.mass_matrix(q, M);
    dual.coriolis(q, qd, c);
    dual.gravity(q, g);
    EXPECT_LE((M.topRightCorner(7, 7)).cwiseAbs().maxCoeff(), 1e-12);
    for (int side = 0; side < 2; ++side) {
      single.mass_matrix(q.segment(7 * side, 7), M_arm);
      single.coriolis(q.segment(7 * side, 7), qd.segment(7 * side, 7), c_arm);
      single.gravity(q.segment(7 * side, 7), g_arm);
      EXPECT_LE((M.block(7 * side, 7 * side, 7, 7) - M_arm).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_LE((c.segment(7 * side, 7) - c_arm).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_LE((g.segment(7 * side, 7) - g_arm).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

// workcell_lbr4_N is N lbr4 in a row: arm k's tool is lbr4's tool shifted k x 1.0 m along -y,
// its Jacobian that of lbr4 in the arm's 7 columns and zero elsewhere; workcell_lbr4_2 is
// dual_lbr4 under other names.
TEST(RobotFrames, WorkcellIsARowOfLbr4) {
  const KdlRobot single = KdlRobot::builtin("lbr4");
  std::mt19937 rng(5);
  for (const int arms : {1, 2, 4, 8, 16}) {
    SCOPED_TRACE(arms);
    const KdlRobot cell = KdlRobot::builtin("workcell_lbr4_" + std::to_string(arms));
    ASSERT_EQ(cell.dof(), 7 * arms);
    EXPECT_EQ(cell.has_tool_frame(), arms == 1);  // a branching tree has no tip of its own
    const Eigen::VectorXd q = random_q(cell.limits(), rng);
    for (int k = 0; k < arms; ++k) {
      const std::string id = (k < 10 ? "arm0" : "arm") + std::to_string(k);
      EXPECT_EQ(cell.joint_names()[static_cast<std::size_t>(7 * k)], id + "_A1");
      const int frame = cell.find_frame(id + "_tool");
      ASSERT_GE(frame, 0);
      Jacobian J;
      const Pose p = frame_pose(cell, q, frame, &J);
      Pose ref;
      Jacobian J_ref(6, 7);
      single.pose_and_jacobian(q.segment(7 * k, 7), ref, J_ref);
      const Eigen::Vector3d mount(0.0, -1.0 * k, 0.0);
      EXPECT_LE((p.position - (ref.position + mount)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE((p.rotation - ref.rotation).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE((J.middleCols(7 * k, 7) - J_ref).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_TRUE(J.leftCols(7 * k).isZero(0.0));
      EXPECT_TRUE(J.rightCols(7 * (arms - k - 1)).isZero(0.0));
    }
  }
  const KdlRobot cell = KdlRobot::builtin("workcell_lbr4_2");
  const KdlRobot dual = KdlRobot::builtin("dual_lbr4");
  const Eigen::VectorXd q = random_q(dual.limits(), rng);
  for (const auto& [cell_frame, dual_frame] :
       {std::pair{"arm00_tool", "left_tool"}, std::pair{"arm01_tool", "right_tool"}}) {
    const Pose a = frame_pose(cell, q, cell.find_frame(cell_frame));
    const Pose b = frame_pose(dual, q, dual.find_frame(dual_frame));
    EXPECT_LE((a.position - b.position).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LE((a.rotation - b.rotation).cwiseAbs().maxCoeff(), 1e-15);
  }
  Eigen::MatrixXd M_cell, M_dual;
  cell.mass_matrix(q, M_cell);
  dual.mass_matrix(q, M_dual);
  EXPECT_LE((M_cell - M_dual).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RobotFrames, FramesAreComputedWithoutAllocating) {
  const KdlRobot dual = KdlRobot::builtin("dual_lbr4");
  const std::vector<int> frames{dual.find_frame("left_tool"),   dual.find_frame("right_tool"),
                                dual.find_frame("left_link_4"), dual.find_frame("right_link_4"),
                                dual.find_frame("left_link_6"), dual.find_frame("right_link_2")};
  std::vector<Pose> poses(frames.size());
  std::vector<Jacobian> jacobians(frames.size(), Jacobian::Zero(6, 14));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(14);
  Pose body;
  test::AllocationScope scope;
  for (int cycle = 0; cycle < 10000; ++cycle) {
    q(cycle % 14) += 1e-4;
    dual.frames_pose_and_jacobian(q, frames, poses, jacobians);
    dual.body_pose(q, cycle % static_cast<int>(dual.bodies().size()), body);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(poses.front().position.allFinite());
}

}  // namespace
}  // namespace hitask
