// Robot kinematics on the LBR IV: what one control cycle asks of the robot model (tool pose and
// Jacobian at the virtual set point q_v, Jacobian at the physical q), plus the wrench estimator
// and, for the simulator, the dynamics.
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include "hitask/core/impedance.hpp"
#include "hitask/robots/kdl_robot.hpp"

namespace {

// A bent, well-conditioned pose; each iteration nudges it so no call sees identical input.
Eigen::VectorXd pose() {
  Eigen::VectorXd q(7);
  q << 0.3, 0.7, -0.4, -1.3, 0.5, 0.9, -0.2;
  return q;
}

void BM_Lbr4ForwardKinematics(benchmark::State& state) {
  const hitask::KdlRobot robot = hitask::KdlRobot::builtin("lbr4");
  Eigen::VectorXd q = pose();
  hitask::Pose tool;
  for (auto _ : state) {
    q(0) += 1e-9;
    robot.forward_kinematics(q, tool);
    benchmark::DoNotOptimize(tool.position.data());
  }
}
BENCHMARK(BM_Lbr4ForwardKinematics);

void BM_Lbr4Jacobian(benchmark::State& state) {
  const hitask::KdlRobot robot = hitask::KdlRobot::builtin("lbr4");
  Eigen::VectorXd q = pose();
  hitask::Jacobian J(6, 7);
  for (auto _ : state) {
    q(0) += 1e-9;
    robot.jacobian(q, J);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_Lbr4Jacobian);

// One cycle's kinematics: FK and Jacobian at q_v, Jacobian at q.
void BM_Lbr4CycleKinematics(benchmark::State& state) {
  const hitask::KdlRobot robot = hitask::KdlRobot::builtin("lbr4");
  Eigen::VectorXd q = pose();
  Eigen::VectorXd q_v = q + Eigen::VectorXd::Constant(7, 0.01);
  hitask::Pose tool;
  hitask::Jacobian J_v(6, 7), J(6, 7);
  for (auto _ : state) {
    q(0) += 1e-9;
    q_v(0) += 1e-9;
    robot.pose_and_jacobian(q_v, tool, J_v);
    robot.jacobian(q, J);
    benchmark::DoNotOptimize(tool.position.data());
    benchmark::DoNotOptimize(J_v.data());
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_Lbr4CycleKinematics);

void BM_Lbr4WrenchEstimate(benchmark::State& state) {
  const hitask::KdlRobot robot = hitask::KdlRobot::builtin("lbr4");
  const Eigen::VectorXd q = pose();
  Eigen::VectorXd q_v = q + Eigen::VectorXd::Constant(7, 0.01);
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(7, 7);
  hitask::Jacobian J(6, 7);
  robot.jacobian(q, J);
  hitask::WrenchEstimator estimator(7);
  for (auto _ : state) {
    q_v(0) += 1e-9;
    J(0, 0) += 1e-12;
    estimator.update(J, K, q_v, q);
    benchmark::DoNotOptimize(estimator.wrench().data());
  }
}
BENCHMARK(BM_Lbr4WrenchEstimate);

void BM_Lbr4Dynamics(benchmark::State& state) {
  const hitask::KdlRobot robot = hitask::KdlRobot::builtin("lbr4");
  Eigen::VectorXd q = pose();
  const Eigen::VectorXd qd = Eigen::VectorXd::Constant(7, 0.3);
  Eigen::MatrixXd M(7, 7);
  Eigen::VectorXd c(7), g(7);
  for (auto _ : state) {
    q(0) += 1e-9;
    robot.mass_matrix(q, M);
    robot.coriolis(q, qd, c);
    robot.gravity(q, g);
    benchmark::DoNotOptimize(M.data());
    benchmark::DoNotOptimize(c.data());
    benchmark::DoNotOptimize(g.data());
  }
}
BENCHMARK(BM_Lbr4Dynamics);

}  // namespace

BENCHMARK_MAIN();
