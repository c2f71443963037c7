// The embedding example of the README, compiled and run: if this breaks, fix the README too.
#include <gtest/gtest.h>

#include <hitask/core/resolver.hpp>
#include <hitask/robots/kdl_robot.hpp>
#include <hitask/solvers/registry.hpp>
#include <hitask/tasks/builtin_tasks.hpp>

namespace {

TEST(ReadmeExample, ReachesTheTargetInAKinematicLoop) {
  hitask::KdlRobot robot = hitask::KdlRobot::builtin("lbr4");
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(7, 7);

  hitask::CartesianPoseTask position("position");
  position.set_subspace(Eigen::MatrixXd::Identity(6, 6).topRows(3));
  position.set_target(Eigen::Vector3d(0.5, 0.0, 0.4));
  position.set_gain(3.0);
  hitask::JointPositionTask posture("posture", 7);
  posture.set_target(Eigen::VectorXd::Zero(7));
  posture.set_gain(0.3);

  std::vector<hitask::Task*> stack{&position, &posture};
  hitask::Resolver resolver(robot, K, stack, hitask::make_backend("active_set"));

  Eigen::VectorXd q_v(7);
  q_v << 0.2, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0;
  Eigen::VectorXd qd_v = Eigen::VectorXd::Zero(7);
  Eigen::VectorXd qd_v_prev = qd_v;
  for (int k = 0; k < 3000; ++k) {  // 6 s at 500 Hz; the physical arm follows q_v exactly
    const Eigen::VectorXd q = q_v;
    const hitask::ResolverReport& report = resolver.resolve(q, q_v, qd_v_prev, qd_v);
    ASSERT_EQ(report.outcome, hitask::ResolveOutcome::ok) << "cycle " << k;
    q_v += 0.002 * qd_v;
    qd_v_prev = qd_v;
  }
  hitask::Pose tool;
  robot.forward_kinematics(q_v, tool);
  // Gain 3/s over 6 s leaves e^-18 of the initial error, after the velocity limits allowed.
  EXPECT_LT((tool.position - Eigen::Vector3d(0.5, 0.0, 0.4)).norm(), 1e-4);
}

}  // namespace
