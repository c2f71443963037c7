// Copyright (c) hitask contributors. BSD-3-Clause.
// The wrench task against the impedance relations: sigma = (J(q)^T)^+ K (q_v - q), and its
// Jacobian against finite differences in q_v with the physical q held fixed (h is linear in q_v,
// so the FD is exact up to rounding).
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>

#include "dh_robot.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "tasks/task_test_support.hpp"

namespace hitask {
namespace {

TEST(WrenchTask, JacobianMatchesFiniteDifferencesWithQFixed) {
  const test::DhRobot robot = test::lbr4_dh();
  std::mt19937 rng(7);
  test::CycleState state(robot, test::coupled_stiffness(7));
  WrenchTask task("h");
  task.prepare(7);
  for (int trial = 0; trial < 10; ++trial) {
    state.q = test::random_configuration(rng, 7);
    state.q_v = state.q + 0.02 * test::random_configuration(rng, 7);
    const test::Rows r = test::fill(task, state);
    const Eigen::MatrixXd fd = test::numeric_jacobian(task, state);
    EXPECT_LT((r.A - fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + r.A.cwiseAbs().maxCoeff()))
        << "trial " << trial;
  }
}

TEST(WrenchTask, SigmaIsTheStaticWrenchAwayFromSingularities) {
  const test::DhRobot robot = test::lbr4_dh();
  test::CycleState state(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7));
  state.q << 0.2, 0.6, -0.3, -1.2, 0.4, 0.8, 0.1;
  state.q_v = state.q;
  state.q_v(1) += 0.01;
  state.q_v(3) -= 0.02;
  WrenchTask task("h");
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(1, 6);
  S(0, 0) = 1.0;  // force along x
  task.set_subspace(S);
  task.set_bounds(Eigen::VectorXd::Constant(1, 5.0), Eigen::VectorXd::Constant(1, 10.0));
  task.set_gain(100.0);
  task.prepare(7);
  const test::Rows r = test::fill(task, state);
  // Reference: least-squares h with J^T h = tau (J has full row rank here; damping 1e-3 changes
  // h by a relative O(1e-6)).
  const Eigen::VectorXd tau = state.stiffness * (state.q_v - state.q);
  const Eigen::MatrixXd Jt = state.jacobian.transpose();
  const Eigen::VectorXd h = Jt.completeOrthogonalDecomposition().solve(tau);
  EXPECT_NEAR(r.sigma(0), h(0), 1e-4 * (1.0 + h.norm()));
  EXPECT_NEAR(r.sd_min(0), 100.0 * (5.0 - r.sigma(0)), 1e-9);
  EXPECT_NEAR(r.sd_max(0), 100.0 * (10.0 - r.sigma(0)), 1e-9);
}

}  // namespace
}  // namespace hitask
