// Copyright (c) hitask contributors. BSD-3-Clause.
// Builds the per-cycle TaskContext for tests from a robot model and (q, q_v, K), the way the
// resolver does.
#pragma once

#include <Eigen/Core>
#include <random>

#include "dh_robot.hpp"
#include "hitask/core/impedance.hpp"
#include "hitask/core/robot_model.hpp"
#include "hitask/core/task.hpp"

namespace hitask::test {

struct CycleState {
  CycleState(const RobotModel& m, const Eigen::MatrixXd& K)
      : model(m),
        q(Eigen::VectorXd::Zero(m.dof())),
        q_v(Eigen::VectorXd::Zero(m.dof())),
        jacobian_v(6, m.dof()),
        jacobian(6, m.dof()),
        stiffness(K),
        wrench(m.dof()) {}

  /// Recomputes FK, Jacobians and the wrench estimate for the current q and q_v.
  void update() {
    model.pose_and_jacobian(q_v, tool_v, jacobian_v);
    model.pose_and_jacobian(q, tool, jacobian);
    wrench.update(jacobian, stiffness, q_v, q);
  }

  TaskContext context() const {
    return TaskContext{q, q_v, tool_v, jacobian_v, tool, jacobian, stiffness, wrench, 0.002};
  }

  const RobotModel& model;
  Eigen::VectorXd q;
  Eigen::VectorXd q_v;
  Pose tool_v;
  Jacobian jacobian_v;
  Pose tool;
  Jacobian jacobian;
  Eigen::MatrixXd stiffness;
  WrenchEstimator wrench;
};

/// sigma and A of a task at the state's current (q, q_v).
struct Rows {
  Eigen::MatrixXd A;
  Eigen::VectorXd sd_min, sd_max, sigma;
};

inline Rows fill(Task& task, CycleState& state) {
  state.update();
  Rows r;
  const int m = task.rows();
  const int n = state.model.dof();
  r.A.resize(m, n);
  r.sd_min.resize(m);
  r.sd_max.resize(m);
  r.sigma.resize(m);
  task.fill_rows(state.context(), r.A, r.sd_min, r.sd_max, r.sigma);
  return r;
}

/// Central finite differences of sigma with respect to q_v (q held fixed), step h.
inline Eigen::MatrixXd numeric_jacobian(Task& task, CycleState& state, double h = 1e-6) {
  const Eigen::VectorXd q_v0 = state.q_v;
  Eigen::MatrixXd D(task.rows(), state.model.dof());
  for (int j = 0; j < state.model.dof(); ++j) {
    state.q_v = q_v0;
    state.q_v(j) += h;
    const Eigen::VectorXd plus = fill(task, state).sigma;
    state.q_v = q_v0;
    state.q_v(j) -= h;
    const Eigen::VectorXd minus = fill(task, state).sigma;
    D.col(j) = (plus - minus) / (2 * h);
  }
  state.q_v = q_v0;
  state.update();
  return D;
}

/// A random configuration well inside the LBR IV's joint ranges (|q_j| <= 1.5 rad).
inline Eigen::VectorXd random_configuration(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i)
    q(i) = u(rng);
  return q;
}

/// A symmetric positive definite, non-diagonal stiffness around 200 I.
inline Eigen::MatrixXd coupled_stiffness(int n) {
  Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i + 1 < n; ++i) {
    K(i, i + 1) = 15.0 + i;
    K(i + 1, i) = 15.0 + i;
  }
  return K;
}

}  // namespace hitask::test
