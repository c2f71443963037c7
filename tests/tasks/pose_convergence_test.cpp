// Copyright (c) hitask contributors. BSD-3-Clause.
// The pose task's rows drive a simple closed loop qd_v = A^+ sd (no hierarchy, no limits) the way
// docs/tasks.md says: with all six rows and one scalar gain the orientation error, although its
// rate is modelled by the angular Jacobian only, decays like the commanded rate asks and keeps its
// direction (J_l^-1(phi) phi = phi), even from a 1 rad error.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>

#include "dh_robot.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "hitask/tasks/rotation.hpp"
#include "tasks/task_test_support.hpp"

namespace hitask {
namespace {

TEST(PoseTaskLoop, OrientationAndPositionErrorsDecayAtTheCommandedRate) {
  const test::DhRobot robot = test::lbr4_dh();
  test::CycleState state(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7));
  state.q_v << 0.3, 0.7, -0.2, -1.3, 0.4, 0.9, 0.1;
  state.q = state.q_v;
  state.update();

  const double lambda = 3.0;
  const double T = 0.002;
  CartesianPoseTask task("pose");
  const Eigen::Vector3d start_error(0.6, -0.5, 0.62);  // |.| = 1.0 rad
  task.set_reference_orientation(rotation_from_vector(-start_error) * state.tool_v.rotation);
  Eigen::Matrix<double, 6, 1> target;
  target << state.tool_v.position + Eigen::Vector3d(0.05, -0.04, 0.03), 0, 0, 0;
  task.set_target(target);
  task.set_gain(lambda);
  task.prepare(7);

  test::Rows r = test::fill(task, state);
  ASSERT_NEAR((r.sigma.tail<3>() - start_error).norm(), 0.0, 1e-12);
  const double e0_orientation = r.sigma.tail<3>().norm();
  const double e0_position = (r.sigma.head<3>() - target.head<3>()).norm();
  const int steps = 250;  // 0.5 s
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd qd = r.A.completeOrthogonalDecomposition().solve(r.sd_min);
    state.q_v += T * qd;
    state.q = state.q_v;
    r = test::fill(task, state);
    // The orientation error stays on the line of its initial direction.
    const Eigen::Vector3d e = r.sigma.tail<3>();
    EXPECT_LT(e.normalized().cross(start_error.normalized()).norm(), 2e-3) << "step " << k;
  }
  const double expected = std::pow(1.0 - lambda * T, steps);  // discrete exponential, ~0.222
  EXPECT_NEAR(r.sigma.tail<3>().norm() / e0_orientation, expected, 0.02 * expected);
  EXPECT_NEAR((r.sigma.head<3>() - target.head<3>()).norm() / e0_position, expected,
              0.02 * expected);
}

}  // namespace
}  // namespace hitask
