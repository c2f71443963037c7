// Copyright (c) hitask contributors. BSD-3-Clause.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "allocation_counter.hpp"
#include "dh_robot.hpp"
#include "hitask/core/error.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "tasks/task_test_support.hpp"

namespace hitask {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(TaskBase, DefaultsAreFullSubspaceZeroBoundsUnitGain) {
  JointPositionTask task("home", 7);
  EXPECT_EQ(task.full_dimension(), 7);
  EXPECT_EQ(task.rows(), 7);
  EXPECT_TRUE(task.subspace().isIdentity());
  EXPECT_TRUE(task.sigma_min().isZero());
  EXPECT_TRUE(task.sigma_max().isZero());
  EXPECT_TRUE(task.gain().isOnes());
  EXPECT_EQ(task.type(), "joint_position");
  EXPECT_EQ(task.name(), "home");
}

TEST(TaskBase, RejectsNonOrthonormalSubspace) {
  CartesianPoseTask task("p");
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(2, 6);
  S(0, 0) = 1.0;
  S(1, 0) = 1.0;  // same row twice: not orthonormal
  EXPECT_THROW(task.set_subspace(S), InvalidArgument);
  S(1, 0) = 0.0;
  S(1, 1) = 0.5;  // not unit length
  EXPECT_THROW(task.set_subspace(S), InvalidArgument);
  EXPECT_THROW(task.set_subspace(Eigen::MatrixXd::Identity(3, 5)), InvalidArgument);  // wrong cols
  EXPECT_THROW(task.set_subspace(Eigen::MatrixXd::Identity(7, 6)),
               InvalidArgument);  // too many rows
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(2, 6);
  bad(0, 0) = kNaN;
  EXPECT_THROW(task.set_subspace(bad), InvalidArgument);
  EXPECT_EQ(task.rows(), 6);  // unchanged after failures
}

TEST(TaskBase, AcceptsRotatedOrthonormalSubspaceAndResetsSizes) {
  CartesianPoseTask task("p");
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(2, 6);
  const double c = std::sqrt(0.5);
  S << c, c, 0, 0, 0, 0,  //
      -c, c, 0, 0, 0, 0;
  task.set_subspace(S);
  EXPECT_EQ(task.rows(), 2);
  EXPECT_EQ(task.sigma_min().size(), 2);
  EXPECT_EQ(task.gain().size(), 2);
  EXPECT_TRUE(task.gain().isOnes());
}

TEST(TaskBase, ValidatesBoundsAndGains) {
  JointPositionTask task("q", 3);
  const Eigen::Vector3d lo(-1, -1, -1), hi(1, 1, 1);
  EXPECT_NO_THROW(task.set_bounds(lo, hi));
  EXPECT_THROW(task.set_bounds(hi, lo), InvalidArgument);  // min > max
  EXPECT_THROW(task.set_bounds(Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0)), InvalidArgument);
  EXPECT_THROW(task.set_bounds(Eigen::Vector3d(kNaN, 0, 0), hi), InvalidArgument);
  EXPECT_THROW(task.set_bounds(Eigen::Vector3d(kInf, 0, 0), Eigen::Vector3d(kInf, 1, 1)),
               InvalidArgument);
  EXPECT_NO_THROW(task.set_bounds(Eigen::Vector3d(-kInf, 0, 0), Eigen::Vector3d(0, kInf, 1)));
  EXPECT_THROW(task.set_gain(Eigen::Vector3d(1, 0, 1)), InvalidArgument);
  EXPECT_THROW(task.set_gain(Eigen::Vector3d(1, -2, 1)), InvalidArgument);
  EXPECT_THROW(task.set_gain(Eigen::Vector3d(1, kInf, 1)), InvalidArgument);
  EXPECT_THROW(task.set_gain(Eigen::Vector2d(1, 1)), InvalidArgument);
  EXPECT_THROW(task.set_gain(0.0), InvalidArgument);
  task.set_gain(2.5);
  EXPECT_TRUE(task.gain().isApproxToConstant(2.5));
  EXPECT_THROW(task.prepare(4), InvalidArgument);  // built for 3 joints
}

TEST(TaskBase, FillRowsAppliesSubspaceAndRateBounds) {
  const test::DhRobot robot = test::lbr4_dh();
  test::CycleState state(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7));
  state.q_v << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  state.q = state.q_v;
  JointPositionTask task("q", 7);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(2, 7);
  S(0, 1) = 1.0;  // joint 2
  S(1, 4) = 1.0;  // joint 5
  task.set_subspace(S);
  task.set_bounds(Eigen::Vector2d(0.0, 0.6), Eigen::Vector2d(0.5, kInf));
  task.set_gain(Eigen::Vector2d(2.0, 4.0));
  task.prepare(7);
  const test::Rows r = test::fill(task, state);
  EXPECT_TRUE(r.A.isApprox(S));
  EXPECT_DOUBLE_EQ(r.sigma(0), -0.2);
  EXPECT_DOUBLE_EQ(r.sigma(1), 0.5);
  EXPECT_DOUBLE_EQ(r.sd_min(0), 2.0 * (0.0 + 0.2));
  EXPECT_DOUBLE_EQ(r.sd_max(0), 2.0 * (0.5 + 0.2));
  EXPECT_DOUBLE_EQ(r.sd_min(1), 4.0 * (0.6 - 0.5));
  EXPECT_EQ(r.sd_max(1), kInf);
}

// Rows are S times the full task, whether S selects axes (copied rows), is the identity, or mixes
// axes (multiplied).
TEST(TaskBase, FillRowsMatchesTheSubspaceProduct) {
  const test::DhRobot robot = test::lbr4_dh();
  test::CycleState state(robot, test::coupled_stiffness(7));
  state.q_v << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  state.q = state.q_v + Eigen::VectorXd::LinSpaced(7, -0.01, 0.02);
  state.update();
  CartesianPoseTask full("full");
  full.prepare(7);
  const test::Rows all = test::fill(full, state);
  ASSERT_EQ(all.A.rows(), 6);

  const double c = std::sqrt(0.5);
  Eigen::MatrixXd selection = Eigen::MatrixXd::Zero(3, 6), mixed = Eigen::MatrixXd::Zero(2, 6);
  selection(0, 5) = selection(1, 0) = selection(2, 3) = 1.0;  // out of order on purpose
  mixed << c, c, 0, 0, 0, 0,                                  //
      0, 0, 0, -c, 0, c;
  for (const Eigen::MatrixXd& S :
       {Eigen::MatrixXd(Eigen::MatrixXd::Identity(6, 6)), selection, mixed}) {
    CartesianPoseTask task("part");
    task.set_subspace(S);
    task.prepare(7);
    const test::Rows r = test::fill(task, state);
    const Eigen::MatrixXd A = S * all.A;
    const Eigen::VectorXd sigma = S * all.sigma;
    EXPECT_LE((r.A - A).cwiseAbs().maxCoeff(), 1e-15) << S;
    EXPECT_LE((r.sigma - sigma).cwiseAbs().maxCoeff(), 1e-15) << S;
    if (S.cwiseAbs().maxCoeff() == 1.0) {  // selections: exact copies of the full rows
      EXPECT_EQ(r.A, A) << S;
      EXPECT_EQ(r.sigma, sigma) << S;
    }
  }
}

TEST(TaskBase, TorqueTaskRowsAreTheImpedanceTorque) {
  const test::DhRobot robot = test::lbr4_dh();
  const Eigen::MatrixXd K = test::coupled_stiffness(7);
  test::CycleState state(robot, K);
  state.q << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7;
  state.q_v = state.q + Eigen::VectorXd::LinSpaced(7, -0.01, 0.01);
  JointTorqueTask task("tau", 7);
  task.set_gain(100.0);
  task.prepare(7);
  const test::Rows r = test::fill(task, state);
  const Eigen::VectorXd tau = K * (state.q_v - state.q);
  EXPECT_TRUE(r.sigma.isApprox(tau, 1e-12));
  EXPECT_TRUE(r.A.isApprox(K));
  EXPECT_TRUE(r.sd_min.isApprox(-100.0 * tau, 1e-12));
}

// Targets, bounds, gains and the reference change every cycle; fill_rows never allocates.
TEST(TaskBase, FillRowsAndSettersDoNotAllocate) {
  const test::DhRobot robot = test::lbr4_dh();
  test::CycleState state(robot, test::coupled_stiffness(7));
  CartesianPoseTask pose("pose");
  JointPositionTask joints("joints", 7);
  WrenchTask wrench("wrench");
  JointTorqueTask torque("torque", 7);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(3, 6);
  S(0, 0) = S(1, 1) = S(2, 5) = 1.0;
  pose.set_subspace(S);
  Task* tasks[] = {&pose, &joints, &wrench, &torque};
  Eigen::MatrixXd A(7, 7);
  Eigen::VectorXd lo(7), hi(7), sigma(7), bound_lo(7), bound_hi(7), gain(7);
  for (Task* t : tasks)
    t->prepare(7);
  state.q.setConstant(0.3);
  state.q_v.setConstant(0.31);
  state.update();

  // The robot model and the wrench estimator are updated outside the counted scope (they are
  // other modules' code); only the tasks' setters and fill_rows are counted.
  std::size_t allocations = 0;
  for (int k = 0; k < 2000; ++k) {
    state.q_v(k % 7) += 1e-4;
    state.update();
    test::AllocationScope scope;
    if (k % 500 == 0)
      pose.use_initial_orientation();  // re-captured at the next fill_rows
    const TaskContext context = state.context();
    for (Task* t : tasks) {
      const int m = t->rows();
      bound_lo.head(m).setConstant(-0.1 * (k % 3));
      bound_hi.head(m).setConstant(0.2 + 0.1 * (k % 5));
      gain.head(m).setConstant(1.0 + k % 4);
      t->set_bounds(bound_lo.head(m), bound_hi.head(m));
      t->set_gain(gain.head(m));
      t->fill_rows(context, A.topRows(m), lo.head(m), hi.head(m), sigma.head(m));
    }
    allocations += scope.count();
  }
  EXPECT_EQ(allocations, 0u) << "malloc counted: " << test::counts_malloc();
  EXPECT_FALSE(pose.needs_reference());
}

}  // namespace
}  // namespace hitask
