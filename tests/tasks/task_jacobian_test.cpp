// Copyright (c) hitask contributors. BSD-3-Clause.
// Each task type's Jacobian A against central finite differences of its sigma with respect to
// q_v (q held fixed). Step h = 1e-6 rad: the truncation error is O(h^2 |d3 sigma|) ~ 1e-12 and the
// rounding error ~ eps |sigma| / h ~ 1e-10, so 1e-6 is a safe tolerance for exact Jacobians.
#include <gtest/gtest.h>

#include <random>

#include "dh_robot.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "hitask/tasks/rotation.hpp"
#include "tasks/task_test_support.hpp"

namespace hitask {
namespace {

constexpr double kTol = 1e-6;

class TaskJacobian : public ::testing::Test {
 protected:
  test::DhRobot robot = test::lbr4_dh();
  std::mt19937 rng{20261213};
};

TEST_F(TaskJacobian, JointPositionIsIdentity) {
  test::CycleState state(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7));
  JointPositionTask task("q", 7);
  task.prepare(7);
  for (int trial = 0; trial < 5; ++trial) {
    state.q_v = test::random_configuration(rng, 7);
    state.q = test::random_configuration(rng, 7);
    const test::Rows r = test::fill(task, state);
    EXPECT_TRUE(r.sigma.isApprox(state.q_v));
    EXPECT_LT((r.A - test::numeric_jacobian(task, state)).cwiseAbs().maxCoeff(), kTol);
  }
}

TEST_F(TaskJacobian, PositionRowsMatchFiniteDifferences) {
  test::CycleState state(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7));
  CartesianPoseTask task("p");
  task.set_subspace(Eigen::MatrixXd::Identity(3, 6));
  task.prepare(7);
  for (int trial = 0; trial < 10; ++trial) {
    state.q_v = test::random_configuration(rng, 7);
    const test::Rows r = test::fill(task, state);
    EXPECT_TRUE(r.sigma.isApprox(state.tool_v.position));
    EXPECT_LT((r.A - test::numeric_jacobian(task, state)).cwiseAbs().maxCoeff(), kTol)
        << "trial " << trial;
  }
}

// Far from R_ref (|sigma_o| up to about 2 rad) the exact rate is J_l^-1(sigma_o) omega; the FD of
// sigma_o must match the angular rows mapped by the inverse left Jacobian of SO(3).
TEST_F(TaskJacobian, OrientationRowsMatchExactDerivativeFarFromReference) {
  test::CycleState state(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7));
  CartesianPoseTask task("o");
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(3, 6);
  S.rightCols<3>().setIdentity();
  task.set_subspace(S);
  task.prepare(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    state.q_v = test::random_configuration(rng, 7);
    state.update();
    const Eigen::Vector3d offset(u(rng), u(rng), u(rng));
    task.set_reference_orientation(rotation_from_vector(offset) * state.tool_v.rotation);
    const test::Rows r = test::fill(task, state);
    // sigma_o = log(R R_ref^T) = log(exp(-offset)) = -offset.
    EXPECT_LT((r.sigma + offset).norm(), 1e-9);
    const Eigen::MatrixXd exact = so3_left_jacobian_inverse(r.sigma) * r.A;
    EXPECT_LT((exact - test::numeric_jacobian(task, state)).cwiseAbs().maxCoeff(), kTol)
        << "trial " << trial;
  }
}

// Near R_ref the angular rows themselves are the derivative: exact at sigma_o = 0, and within
// |J_l^-1 - I| |J_w| <= (theta / 2 + theta^2 / 12) |J_w| for a small error theta = |sigma_o|.
TEST_F(TaskJacobian, OrientationRowsAreTheAngularJacobianNearTheReference) {
  test::CycleState state(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7));
  CartesianPoseTask task("o");
  task.prepare(7);  // all six rows
  for (int trial = 0; trial < 10; ++trial) {
    state.q_v = test::random_configuration(rng, 7);
    task.use_initial_orientation();
    test::Rows r = test::fill(task, state);  // captures R_ref = R(q_v): sigma_o = 0
    EXPECT_LT(r.sigma.tail<3>().norm(), 1e-12);
    EXPECT_LT((r.A - test::numeric_jacobian(task, state)).cwiseAbs().maxCoeff(), kTol);

    // A small error of theta = 1e-3 rad.
    const Eigen::Vector3d offset = 1e-3 * Eigen::Vector3d(0.6, -0.8, 0.0);
    task.set_reference_orientation(rotation_from_vector(offset) * state.tool_v.rotation);
    r = test::fill(task, state);
    const double theta = r.sigma.tail<3>().norm();
    EXPECT_NEAR(theta, 1e-3, 1e-12);
    const Eigen::MatrixXd fd = test::numeric_jacobian(task, state);
    const double bound = (theta / 2 + theta * theta / 12) *
                         r.A.bottomRows<3>().cwiseAbs().colwise().sum().maxCoeff();
    EXPECT_LT((r.A.bottomRows<3>() - fd.bottomRows<3>()).cwiseAbs().maxCoeff(), bound + kTol);
    EXPECT_GT((r.A.bottomRows<3>() - fd.bottomRows<3>()).cwiseAbs().maxCoeff(), 1e-7)
        << "the approximation error should be visible at theta = 1e-3";
  }
}

TEST_F(TaskJacobian, JointTorqueMatchesFiniteDifferencesWithQFixed) {
  const Eigen::MatrixXd K = test::coupled_stiffness(7);
  test::CycleState state(robot, K);
  JointTorqueTask task("tau", 7);
  task.prepare(7);
  for (int trial = 0; trial < 5; ++trial) {
    state.q = test::random_configuration(rng, 7);
    state.q_v = state.q + 0.05 * test::random_configuration(rng, 7);
    const test::Rows r = test::fill(task, state);
    EXPECT_LT((r.A - test::numeric_jacobian(task, state)).cwiseAbs().maxCoeff(), kTol * 200);
  }
}

TEST_F(TaskJacobian, RotationVectorHelpers) {
  const Eigen::Vector3d phi(0.3, -1.2, 0.7);
  EXPECT_LT((rotation_vector(rotation_from_vector(phi)) - phi).norm(), 1e-12);
  const Eigen::Vector3d tiny(1e-9, 2e-9, -1e-9);
  EXPECT_LT((rotation_vector(rotation_from_vector(tiny)) - tiny).norm(), 1e-20);
  EXPECT_TRUE(rotation_vector(Eigen::Matrix3d::Identity()).isZero());
  // rpy: roll about x first, then pitch about y, then yaw about z (base axes).
  const Eigen::Matrix3d R = rotation_from_rpy(0.1, 0.2, 0.3);
  const Eigen::Matrix3d expected = rotation_from_vector(Eigen::Vector3d(0, 0, 0.3)) *
                                   rotation_from_vector(Eigen::Vector3d(0, 0.2, 0)) *
                                   rotation_from_vector(Eigen::Vector3d(0.1, 0, 0));
  EXPECT_TRUE(R.isApprox(expected, 1e-12));
}

}  // namespace
}  // namespace hitask
