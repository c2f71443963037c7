// Dynamics of the URDF/KDL model checked against independent quantities: gravity torques against
// finite differences of the potential energy, the mass matrix against the body Jacobians and
// inertias, the Coriolis torques against the rate of change of the mass matrix.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>
#include <string>

#include "allocation_counter.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "robot_test_helpers.hpp"

namespace hitask {
namespace {

using test::random_q;

using test::rotation_vector;

// V(q) = -sum_i m_i g . p_com_i, from the model's body poses and the URDF's mass properties.
double potential_energy(const KdlRobot& robot, const Eigen::VectorXd& q) {
  double V = 0.0;
  Pose pose;
  for (int b = 0; b < static_cast<int>(robot.bodies().size()); ++b) {
    const BodyInertial& body = robot.bodies()[static_cast<std::size_t>(b)];
    robot.body_pose(q, b, pose);
    V -= body.mass * robot.gravity_vector().dot(pose.position + pose.rotation * body.com);
  }
  return V;
}

// A built-in robot, or "lbr4_gripper": the branching fixture, whose dynamics come from KDL's tree
// solver (dual_lbr4's from one chain solver per arm, lbr4's and iiwa14's from the chain's).
KdlRobot load(const std::string& name) {
  if (name == "lbr4_gripper")
    return load_robot(std::string(HITASK_SOURCE_DIR) + "/tests/data/lbr4_gripper.urdf");
  return KdlRobot::builtin(name);
}

class RobotDynamics : public ::testing::TestWithParam<const char*> {};

TEST_P(RobotDynamics, GravityIsTheGradientOfPotentialEnergy) {
  const KdlRobot robot = load(GetParam());
  const int n = robot.dof();
  std::mt19937 rng(21);
  Eigen::VectorXd g(n);
  const double h = 1e-6;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q = random_q(robot.limits(), rng);
    robot.gravity(q, g);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const double dV = (potential_energy(robot, qp) - potential_energy(robot, qm)) / (2 * h);
      EXPECT_NEAR(g(i), dV, 1e-6) << "joint " << i + 1 << ", q = " << q.transpose();
    }
  }
  // Non-trivial: somewhere the arm needs tens of Nm to hold itself.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  q(1) = 1.0;
  robot.gravity(q, g);
  EXPECT_GT(std::abs(g(1)), 10.0);
}

TEST_P(RobotDynamics, MassMatrixFromBodyJacobians) {
  const KdlRobot robot = load(GetParam());
  const int n = robot.dof();
  std::mt19937 rng(23);
  Eigen::MatrixXd M(n, n);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_q(robot.limits(), rng);
    robot.mass_matrix(q, M);
    EXPECT_LE((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M).info(), Eigen::Success);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff(), 0.0);

    // M = sum_b m Jv' Jv + Jw' (R Ic R') Jw with COM Jacobians by finite differences.
    Eigen::MatrixXd reference = Eigen::MatrixXd::Zero(n, n);
    for (int b = 0; b < static_cast<int>(robot.bodies().size()); ++b) {
      const BodyInertial& body = robot.bodies()[static_cast<std::size_t>(b)];
      Eigen::MatrixXd Jv(3, n), Jw(3, n);
      Pose pose, plus, minus;
      robot.body_pose(q, b, pose);
      for (int i = 0; i < n; ++i) {
        Eigen::VectorXd qp = q, qm = q;
        qp(i) += h;
        qm(i) -= h;
        robot.body_pose(qp, b, plus);
        robot.body_pose(qm, b, minus);
        Jv.col(i) = ((plus.position + plus.rotation * body.com) -
                     (minus.position + minus.rotation * body.com)) /
                    (2 * h);
        Jw.col(i) = rotation_vector(plus.rotation * minus.rotation.transpose()) / (2 * h);
      }
      const Eigen::Matrix3d I = pose.rotation * body.inertia * pose.rotation.transpose();
      reference += body.mass * Jv.transpose() * Jv + Jw.transpose() * I * Jw;
    }
    EXPECT_LE((M - reference).cwiseAbs().maxCoeff(), 1e-7) << "q = " << q.transpose();
  }
}

TEST_P(RobotDynamics, CoriolisMatchesMassMatrixRate) {
  const KdlRobot robot = load(GetParam());
  const int n = robot.dof();
  std::mt19937 rng(29);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd c(n), c2(n);
  Eigen::MatrixXd Mp(n, n), Mm(n, n);
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_q(robot.limits(), rng);
    Eigen::VectorXd qd(n);
    for (int i = 0; i < n; ++i)
      qd(i) = normal(rng);
    robot.coriolis(q, qd, c);
    // Quadratic in qd, zero at rest.
    robot.coriolis(q, 2.0 * qd, c2);
    EXPECT_LE((c2 - 4.0 * c).cwiseAbs().maxCoeff(), 1e-10);
    robot.coriolis(q, Eigen::VectorXd::Zero(n), c2);
    EXPECT_LE(c2.cwiseAbs().maxCoeff(), 1e-14);
    // Passivity: qd' c(q, qd) = 1/2 qd' Mdot qd, Mdot along qd by central differences.
    robot.mass_matrix(q + h * qd, Mp);
    robot.mass_matrix(q - h * qd, Mm);
    const Eigen::MatrixXd Mdot = (Mp - Mm) / (2 * h);
    EXPECT_NEAR(qd.dot(c), 0.5 * qd.dot(Mdot * qd), 1e-6) << "q = " << q.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, RobotDynamics,
                         ::testing::Values("lbr4", "iiwa14", "dual_lbr4", "lbr4_gripper",
                                           "workcell_lbr4_4"));

TEST(RobotDynamics, CustomGravityVector) {
  ChainOptions options;
  options.gravity_vector = Eigen::Vector3d(0, 0, 9.81);  // upside down
  const KdlRobot flipped = KdlRobot::builtin("lbr4", options);
  const KdlRobot upright = KdlRobot::builtin("lbr4");
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, 0.3, -0.4);
  Eigen::VectorXd gf(7), gu(7);
  flipped.gravity(q, gf);
  upright.gravity(q, gu);
  EXPECT_LE((gf + gu).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RobotDynamics, UsableAsArmDynamics) {
  const KdlRobot robot = KdlRobot::builtin("iiwa14");
  const ArmDynamics& arm = robot;
  EXPECT_EQ(arm.dof(), 7);
  EXPECT_EQ(&arm.kinematics(), static_cast<const RobotModel*>(&robot));
  Eigen::MatrixXd M;  // resized by the call
  arm.mass_matrix(Eigen::VectorXd::Zero(7), M);
  EXPECT_EQ(M.rows(), 7);
  EXPECT_EQ(M.cols(), 7);
}

// The dynamics are for simulation, not the real-time path; this records whether KDL's
// ChainDynParam allocates per call (docs/robots.md states the result).
TEST(RobotDynamics, DynamicsCallsDoNotAllocate) {
  const KdlRobot robot = KdlRobot::builtin("lbr4");
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, 0.3, -0.4);
  const Eigen::VectorXd qd = Eigen::VectorXd::LinSpaced(7, -1.0, 1.0);
  Eigen::MatrixXd M(7, 7);
  Eigen::VectorXd c(7), g(7);
  robot.mass_matrix(q, M);
  robot.coriolis(q, qd, c);
  robot.gravity(q, g);
  test::AllocationScope scope;
  for (int k = 0; k < 100; ++k) {
    robot.mass_matrix(q, M);
    robot.coriolis(q, qd, c);
    robot.gravity(q, g);
  }
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace hitask
