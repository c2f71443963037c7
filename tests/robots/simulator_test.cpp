// The simulated impedance-controlled arm: rest, set-point tracking, contact statics, pushes,
// determinism and input validation.
#include "hitask/robots/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hitask/core/error.hpp"
#include "hitask/robots/kdl_robot.hpp"

namespace hitask {
namespace {

Eigen::VectorXd bent_pose() {
  Eigen::VectorXd q(7);
  q << 0.3, -0.6, 0.1, 1.2, 0.0, -0.9, 0.2;
  return q;
}

Eigen::MatrixXd stiffness() {
  return 200.0 * Eigen::MatrixXd::Identity(7, 7);
}

TEST(Simulator, StaysAtRestWithoutDeflection) {
  const KdlRobot robot = KdlRobot::builtin("lbr4");
  ImpedanceSimulator sim(robot, stiffness(), {});
  sim.reset(bent_pose());
  sim.advance(1.0);
  // Gravity is compensated exactly, so nothing moves (up to integration round-off).
  EXPECT_LT((sim.q() - bent_pose()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(sim.time(), 1.0, 1e-12);
}

TEST(Simulator, TracksASetPointStepWithDampedResponse) {
  const KdlRobot robot = KdlRobot::builtin("lbr4");
  ImpedanceSimulator sim(robot, stiffness(), {});
  sim.reset(bent_pose());
  Eigen::VectorXd target = bent_pose();
  target(1) += 0.05;
  target(3) -= 0.05;
  sim.set_virtual_setpoint(target);
  double overshoot = 0.0;
  for (int k = 0; k < 1500; ++k) {
    sim.advance(0.002);
    overshoot = std::max(overshoot, (sim.q()(1) - target(1)) / 0.05);
  }
  // No steady-state error: the spring is the only static force.
  EXPECT_LT((sim.q() - target).cwiseAbs().maxCoeff(), 1e-4);
  // zeta = 0.7 per joint leaves a small overshoot; coupling through M adds some. 25 % bounds
  // anything but an underdamped (zeta < 0.4) response.
  EXPECT_LT(overshoot, 0.25);
  EXPECT_GT(sim.damping().minCoeff(), 0.0);
}

TEST(Simulator, ContactStaticsMatchTheSpringLaws) {
  const KdlRobot robot = KdlRobot::builtin("lbr4");
  Pose tool;
  robot.forward_kinematics(bent_pose(), tool);
  Environment env;
  ContactPlane wall;
  // A wall whose face is 1 cm on the -x side of the tool, solid towards +x: the tool starts
  // 1 cm inside it and is pushed out against the impedance spring.
  wall.point = tool.position - Eigen::Vector3d(0.01, 0, 0);
  wall.normal = Eigen::Vector3d(-1, 0, 0);
  wall.law = {5000.0, 100.0};
  env.planes.push_back(wall);
  ImpedanceSimulator sim(robot, stiffness(), env);
  sim.reset(bent_pose());
  sim.advance(3.0);
  // At rest: the wall's force balances the spring, tau = K (q_v - q) = -J^T f.
  Pose now;
  Jacobian J(6, 7);
  robot.pose_and_jacobian(sim.q(), now, J);
  const Eigen::Vector3d f = sim.external_force();
  const double depth = (wall.point - now.position).dot(wall.normal);
  EXPECT_GT(depth, 0.0);
  EXPECT_NEAR(f.x(), -5000.0 * depth, 1e-3);
  EXPECT_LT(sim.qd().cwiseAbs().maxCoeff(), 1e-5);
  const Eigen::VectorXd tau = sim.measured_torque();
  EXPECT_LT((tau + J.topRows<3>().transpose() * f).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Simulator, PushProfileRampsHoldsAndReleases) {
  Push p;
  p.start = 1.0;
  p.duration = 2.0;
  p.ramp = 0.5;
  p.force = Eigen::Vector3d(0, 0, -10);
  EXPECT_EQ(p.at(0.9), Eigen::Vector3d::Zero());
  EXPECT_NEAR(p.at(1.25).z(), -5.0, 1e-12);
  EXPECT_NEAR(p.at(2.0).z(), -10.0, 1e-12);
  EXPECT_NEAR(p.at(2.75).z(), -5.0, 1e-12);
  EXPECT_EQ(p.at(3.1), Eigen::Vector3d::Zero());
}

TEST(Simulator, IsDeterministic) {
  const KdlRobot robot = KdlRobot::builtin("lbr4");
  Environment env;
  Push push;
  push.start = 0.1;
  push.duration = 0.5;
  push.ramp = 0.1;
  push.force = Eigen::Vector3d(3, -2, 1);
  env.pushes.push_back(push);
  Eigen::VectorXd a, b;
  for (Eigen::VectorXd* out : {&a, &b}) {
    ImpedanceSimulator sim(robot, stiffness(), env);
    sim.reset(bent_pose());
    sim.advance(0.8);
    *out = sim.q();
  }
  EXPECT_EQ(a, b);
  EXPECT_GT((a - bent_pose()).norm(), 1e-4);  // the push did move the arm
}

TEST(Simulator, RejectsBadInput) {
  const KdlRobot robot = KdlRobot::builtin("lbr4");
  EXPECT_THROW(ImpedanceSimulator(robot, Eigen::MatrixXd::Identity(6, 6), {}), InvalidArgument);
  SimulatorOptions slow;
  slow.physics_rate = 500;
  EXPECT_THROW(ImpedanceSimulator(robot, stiffness(), {}, slow), InvalidArgument);
  Environment bad;
  bad.planes.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2), {}});
  EXPECT_THROW(ImpedanceSimulator(robot, stiffness(), bad), InvalidArgument);
  ImpedanceSimulator sim(robot, stiffness(), {});
  EXPECT_THROW(sim.reset(Eigen::VectorXd::Zero(6)), InvalidArgument);
  Eigen::VectorXd nan_pose = bent_pose();
  nan_pose(2) = std::nan("");
  EXPECT_THROW(sim.reset(nan_pose), InvalidArgument);
}

}  // namespace
}  // namespace hitask
