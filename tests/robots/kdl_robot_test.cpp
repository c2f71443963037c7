// Kinematics of the URDF/KDL robot model: FK against an independent standard-DH evaluation, the
// Jacobian against finite differences of FK, limits, tool offsets, allocation-free calls.
#include "hitask/robots/kdl_robot.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "allocation_counter.hpp"
#include "dh_robot.hpp"
#include "hitask/core/error.hpp"
#include "robot_test_helpers.hpp"

namespace hitask {
namespace {

using test::random_q;

using test::rotation_vector;

struct RobotCase {
  const char* name;
  test::DhRobot (*reference)();
};

class BuiltinRobot : public ::testing::TestWithParam<RobotCase> {};

TEST_P(BuiltinRobot, ForwardKinematicsMatchesStandardDh) {
  const KdlRobot robot = KdlRobot::builtin(GetParam().name);
  const test::DhRobot dh = GetParam().reference();
  ASSERT_EQ(robot.dof(), 7);
  std::mt19937 rng(7);
  Pose p, ref;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::VectorXd q = random_q(dh.limits(), rng);
    robot.forward_kinematics(q, p);
    dh.forward_kinematics(q, ref);
    EXPECT_LE((p.position - ref.position).cwiseAbs().maxCoeff(), 1e-12) << "q = " << q.transpose();
    EXPECT_LE(rotation_vector(p.rotation * ref.rotation.transpose()).norm(), 1e-12)
        << "q = " << q.transpose();
  }
}

TEST_P(BuiltinRobot, JacobianMatchesStandardDhAndFiniteDifferences) {
  const KdlRobot robot = KdlRobot::builtin(GetParam().name);
  const test::DhRobot dh = GetParam().reference();
  const int n = robot.dof();
  std::mt19937 rng(11);
  Jacobian J(6, n), J_dh(6, n), J_fd(6, n);
  Pose plus, minus;
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_q(dh.limits(), rng);
    robot.jacobian(q, J);
    dh.jacobian(q, J_dh);
    EXPECT_LE((J - J_dh).cwiseAbs().maxCoeff(), 1e-12);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      robot.forward_kinematics(qp, plus);
      robot.forward_kinematics(qm, minus);
      J_fd.block<3, 1>(0, i) = (plus.position - minus.position) / (2 * h);
      J_fd.block<3, 1>(3, i) =
          rotation_vector(plus.rotation * minus.rotation.transpose()) / (2 * h);
    }
    EXPECT_LE((J - J_fd).cwiseAbs().maxCoeff(), 1e-8) << "q = " << q.transpose();
  }
}

TEST_P(BuiltinRobot, PoseAndJacobianAgreeWithSeparateCalls) {
  const KdlRobot robot = KdlRobot::builtin(GetParam().name);
  std::mt19937 rng(3);
  const Eigen::VectorXd q = random_q(robot.limits(), rng);
  Pose p1, p2;
  Jacobian J1(6, 7), J2(6, 7);
  robot.forward_kinematics(q, p1);
  robot.jacobian(q, J1);
  robot.pose_and_jacobian(q, p2, J2);
  EXPECT_EQ(p1.position, p2.position);
  EXPECT_EQ(p1.rotation, p2.rotation);
  EXPECT_EQ(J1, J2);
}

TEST_P(BuiltinRobot, LimitsComeFromTheUrdf) {
  const KdlRobot robot = KdlRobot::builtin(GetParam().name);
  const test::DhRobot dh = GetParam().reference();
  const JointLimits& l = robot.limits();
  const JointLimits& r = dh.limits();
  EXPECT_LE((l.position_min - r.position_min).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((l.position_max - r.position_max).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((l.velocity_max - r.velocity_max).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(l.torque_max, r.torque_max);
  EXPECT_TRUE(l.acceleration_max.array().isInf().all());
  for (JointKind kind : robot.joint_kinds())
    EXPECT_EQ(kind, JointKind::revolute);
}

TEST_P(BuiltinRobot, KinematicsCallsDoNotAllocate) {
  const KdlRobot robot = KdlRobot::builtin(GetParam().name);
  std::mt19937 rng(5);
  const Eigen::VectorXd q = random_q(robot.limits(), rng);
  Eigen::VectorXd qi = q;
  Pose pose;
  Jacobian J(6, 7);
  robot.pose_and_jacobian(q, pose, J);  // warm up
  double sink = 0.0;
  {
    test::AllocationScope scope;
    for (int k = 0; k < 1000; ++k) {
      qi(k % 7) += 1e-4;
      robot.forward_kinematics(qi, pose);
      robot.jacobian(qi, J);
      robot.pose_and_jacobian(qi, pose, J);
      robot.body_pose(qi, k % static_cast<int>(robot.bodies().size()), pose);
      sink += pose.position(0) + J(0, 0);
    }
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_TRUE(std::isfinite(sink));
}

INSTANTIATE_TEST_SUITE_P(Robots, BuiltinRobot,
                         ::testing::Values(RobotCase{"lbr4", &test::lbr4_dh},
                                           RobotCase{"iiwa14", &test::iiwa14_dh}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Lbr4, FlangeAtZeroIsStraightUp) {
  const KdlRobot robot = KdlRobot::builtin("lbr4");
  EXPECT_EQ(robot.tip_link(), "flange");
  EXPECT_EQ(robot.base_link(), "link_0");
  const std::vector<std::string> names{"A1", "A2", "E1", "A3", "A4", "A5", "A6"};
  EXPECT_EQ(robot.joint_names(), names);
  Pose p;
  robot.forward_kinematics(Eigen::VectorXd::Zero(7), p);
  EXPECT_NEAR(p.position.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.position.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.position.z(), 1.1785, 1e-12);
  EXPECT_LE((p.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);

  // Joint axes at q = 0 in base axes: z, -y, z, +y, z, -y, z (the Jacobian's angular rows).
  Jacobian J(6, 7);
  robot.jacobian(Eigen::VectorXd::Zero(7), J);
  Eigen::Matrix<double, 3, 7> axes;
  axes << 0, 0, 0, 0, 0, 0, 0,  //
      0, -1, 0, 1, 0, -1, 0,    //
      1, 0, 1, 0, 1, 0, 1;
  EXPECT_LE((J.bottomRows<3>() - axes).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Iiwa14, FlangeAtZeroIsStraightUp) {
  const KdlRobot robot = KdlRobot::builtin("iiwa14");
  Pose p;
  robot.forward_kinematics(Eigen::VectorXd::Zero(7), p);
  EXPECT_LE((p.position - Eigen::Vector3d(0, 0, 1.306)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(KdlRobot, ToolOffsetMovesTheReferencePoint) {
  ChainOptions options;
  options.tool_offset.position = Eigen::Vector3d(0.01, -0.02, 0.1);
  options.tool_offset.rotation =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const KdlRobot tool = KdlRobot::builtin("lbr4", options);
  const KdlRobot flange = KdlRobot::builtin("lbr4");
  std::mt19937 rng(13);
  Pose pt, pf;
  Jacobian Jt(6, 7), Jf(6, 7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(flange.limits(), rng);
    tool.pose_and_jacobian(q, pt, Jt);
    flange.pose_and_jacobian(q, pf, Jf);
    const Eigen::Vector3d expected = pf.position + pf.rotation * options.tool_offset.position;
    EXPECT_LE((pt.position - expected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((pt.rotation - pf.rotation * options.tool_offset.rotation).cwiseAbs().maxCoeff(),
              1e-12);
    // Same angular rows; linear rows shifted by omega x (p_tool - p_flange).
    EXPECT_LE((Jt.bottomRows<3>() - Jf.bottomRows<3>()).cwiseAbs().maxCoeff(), 1e-12);
    for (int i = 0; i < 7; ++i) {
      const Eigen::Vector3d w = Jf.block<3, 1>(3, i);
      const Eigen::Vector3d v = Jf.block<3, 1>(0, i) + w.cross(pt.position - pf.position);
      EXPECT_LE((Jt.block<3, 1>(0, i) - v).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// A base link inside the arm keeps the links below it; the tip only places the tool frame.
TEST(KdlRobot, SubTreeBelowAnInnerBase) {
  ChainOptions options;
  options.base_link = "link_2";
  options.tip_link = "link_5";
  const KdlRobot sub = KdlRobot::builtin("lbr4", options);
  ASSERT_EQ(sub.dof(), 5);
  EXPECT_EQ(sub.joint_names(), (std::vector<std::string>{"E1", "A3", "A4", "A5", "A6"}));
  EXPECT_FALSE(sub.is_chain());
  EXPECT_EQ(sub.frame_joints(0), (std::vector<int>{0, 1, 2}));
  const KdlRobot full = KdlRobot::builtin("lbr4");
  std::mt19937 rng(17);
  const Eigen::VectorXd q = random_q(full.limits(), rng);
  // Pose of link_5 relative to link_2 from the full chain's body poses.
  Pose base, tip, rel;
  full.body_pose(q, 1, base);  // bodies: link_1, link_2, ...
  full.body_pose(q, 4, tip);
  ASSERT_EQ(full.bodies()[1].name, "link_2");
  ASSERT_EQ(full.bodies()[4].name, "link_5");
  sub.forward_kinematics(q.segment(2, 5), rel);
  EXPECT_LE((base.rotation.transpose() * (tip.position - base.position) - rel.position)
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  EXPECT_LE((base.rotation.transpose() * tip.rotation - rel.rotation).cwiseAbs().maxCoeff(), 1e-12);
  Jacobian J(6, sub.dof());
  sub.jacobian(q.segment(2, 5), J);
  EXPECT_EQ(J.rightCols(2).cwiseAbs().maxCoeff(), 0.0);  // A5, A6 are beyond the tool
}

TEST(KdlRobot, CopiesAreIndependent) {
  const KdlRobot a = KdlRobot::builtin("iiwa14");
  KdlRobot b = a;
  KdlRobot c = std::move(b);
  Pose pa, pc;
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, -0.5, 0.7);
  a.forward_kinematics(q, pa);
  c.forward_kinematics(q, pc);
  EXPECT_EQ(pa.position, pc.position);
  EXPECT_EQ(c.robot_name(), "iiwa14");
}

TEST(KdlRobot, SetLimitsValidates) {
  KdlRobot robot = KdlRobot::builtin("lbr4");
  JointLimits limits = robot.limits();
  limits.acceleration_max.setConstant(test::deg(1000));
  robot.set_limits(limits);
  EXPECT_DOUBLE_EQ(robot.limits().acceleration_max(3), test::deg(1000));
  limits.acceleration_max(2) = -1.0;
  EXPECT_THROW(robot.set_limits(limits), InvalidArgument);
  EXPECT_THROW(robot.set_limits(JointLimits::unlimited(6)), InvalidArgument);
}

TEST(KdlRobot, CheckConfiguration) {
  const KdlRobot robot = KdlRobot::builtin("lbr4");
  EXPECT_NO_THROW(robot.check_configuration(Eigen::VectorXd::Zero(7)));
  try {
    robot.check_configuration(Eigen::VectorXd::Zero(6), "q_v");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("q_v"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected 7"), std::string::npos) << e.what();
  }
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q(3) = std::nan("");
  try {
    robot.check_configuration(q);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("A3"), std::string::npos) << e.what();
  }
  q(3) = INFINITY;
  EXPECT_THROW(robot.check_configuration(q), InvalidArgument);
}

TEST(KdlRobot, BuiltinNames) {
  EXPECT_EQ(
      builtin_robot_names(),
      (std::vector<std::string>{"lbr4", "iiwa14", "dual_lbr4", "workcell_lbr4_1", "workcell_lbr4_2",
                                "workcell_lbr4_4", "workcell_lbr4_8", "workcell_lbr4_16"}));
  EXPECT_TRUE(is_builtin_robot("lbr4"));
  EXPECT_FALSE(is_builtin_robot("ur5"));
  EXPECT_NE(builtin_robot_urdf("iiwa14").find("<robot name=\"iiwa14\">"), std::string::npos);
  try {
    KdlRobot::builtin("ur5");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("ur5"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("lbr4, iiwa14"), std::string::npos);
  }
  EXPECT_EQ(load_robot("lbr4").robot_name(), "lbr4");
}

}  // namespace
}  // namespace hitask
