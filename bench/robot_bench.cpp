// Robot kinematics on the LBR IV: what one control cycle asks of the robot model (tool pose and
// Jacobian at the virtual set point q_v, Jacobian at the physical q), the named frames of lbr4
// and dual_lbr4, the wrench estimator and, for the simulator, the dynamics.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <vector>

#include "hitask/core/frame_kinematics.hpp"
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

// One cycle's kinematics of named frames (FrameKinematics::update: every frame at q_v and at q):
// lbr4 with its tool as frame 0 (the tool path) or as the link `flange` (the tree pass), and
// dual_lbr4 with its two tools, or with six frames on both arms.
void cycle_frames(benchmark::State& state, const char* robot_name,
                  const std::vector<const char*>& names) {
  const hitask::KdlRobot robot = hitask::KdlRobot::builtin(robot_name);
  const int n = robot.dof();
  Eigen::VectorXd q(n);
  for (int j = 0; j < n; ++j)
    q(j) = pose()(j % 7);
  Eigen::VectorXd q_v = q + Eigen::VectorXd::Constant(n, 0.01);
  std::vector<int> frames;
  for (const char* name : names)
    frames.push_back(robot.find_frame(name));
  hitask::FrameKinematics kinematics;
  kinematics.setup(robot, frames, {}, 1e-3);
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  for (auto _ : state) {
    q(0) += 1e-9;
    q_v(0) += 1e-9;
    kinematics.update(robot, q_v, q, K);
    benchmark::DoNotOptimize(&kinematics.pose(frames.front()));
  }
}
BENCHMARK_CAPTURE(cycle_frames, lbr4_tool, "lbr4", {"tool"});
BENCHMARK_CAPTURE(cycle_frames, lbr4_flange_link, "lbr4", {"flange"});
BENCHMARK_CAPTURE(cycle_frames, dual_lbr4_2_frames, "dual_lbr4", {"left_tool", "right_tool"});
BENCHMARK_CAPTURE(cycle_frames, dual_lbr4_6_frames, "dual_lbr4",
                  {"left_tool", "right_tool", "left_link_4", "right_link_4", "left_link_6",
                   "right_link_2"});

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
