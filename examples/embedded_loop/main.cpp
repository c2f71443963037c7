// Embedding hitask in an own control loop: an own robot model (a planar 3-link arm) behind the
// abstract RobotModel interface, two tasks, the default QP backend, and a 500 Hz loop. No files,
// no YAML. Prints the final tool position error; exits non-zero if it did not converge.
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "hitask/core/resolver.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/builtin_tasks.hpp"

namespace {

// Three revolute joints about z, links along x of each joint frame, in the base xy-plane.
class PlanarArm : public hitask::RobotModel {
 public:
  PlanarArm() : limits_(hitask::JointLimits::unlimited(3)) {
    limits_.position_min.setConstant(-2.5);
    limits_.position_max.setConstant(2.5);
    limits_.velocity_max.setConstant(1.0);     // rad/s
    limits_.acceleration_max.setConstant(20);  // rad/s^2
    limits_.torque_max.setConstant(20.0);      // Nm
  }
  int dof() const override { return 3; }
  const std::vector<std::string>& joint_names() const override { return names_; }
  const hitask::JointLimits& limits() const override { return limits_; }

  void forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                          hitask::Pose& tool) const override {
    double angle = 0.0;
    tool.position.setZero();
    for (int i = 0; i < 3; ++i) {
      angle += q(i);
      tool.position.x() += kLength[i] * std::cos(angle);
      tool.position.y() += kLength[i] * std::sin(angle);
    }
    tool.rotation << std::cos(angle), -std::sin(angle), 0.0, std::sin(angle), std::cos(angle), 0.0,
        0.0, 0.0, 1.0;
  }

  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, hitask::Jacobian& J) const override {
    J.setZero();
    double angles[3];
    double angle = 0.0;
    for (int i = 0; i < 3; ++i)
      angles[i] = (angle += q(i));
    for (int i = 0; i < 3; ++i) {
      for (int k = i; k < 3; ++k) {
        J(0, i) -= kLength[k] * std::sin(angles[k]);
        J(1, i) += kLength[k] * std::cos(angles[k]);
      }
      J(5, i) = 1.0;  // every joint turns about base z
    }
  }

 private:
  static constexpr double kLength[3] = {0.4, 0.3, 0.2};  // m
  hitask::JointLimits limits_;
  std::vector<std::string> names_{"shoulder", "elbow", "wrist"};
};

}  // namespace

int main() {
  PlanarArm arm;
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(3, 3);  // Nm/rad

  // Level 1: tool position (x, y) to the goal. Level 2: joints towards zero with what is left.
  hitask::CartesianPoseTask reach("reach");
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(2, 6);
  S(0, 0) = 1.0;
  S(1, 1) = 1.0;
  reach.set_subspace(S);
  const Eigen::Vector2d goal(0.5, 0.4);
  reach.set_target(goal);
  reach.set_gain(3.0);
  hitask::JointPositionTask rest("rest", 3);
  rest.set_target(Eigen::VectorXd::Zero(3));
  rest.set_gain(0.3);
  std::vector<hitask::Task*> stack{&reach, &rest};

  hitask::ResolverOptions options;  // 500 Hz, rho = 0.01, the paper's freezing
  hitask::Resolver resolver(arm, K, stack, hitask::make_backend("active_set"), options);

  Eigen::VectorXd q(3), q_v(3), qd_v(3), qd_prev = Eigen::VectorXd::Zero(3);
  q << 0.3, 0.6, 0.3;
  q_v = q;
  int failures = 0;
  const int cycles = 1000;  // 2 s
  for (int cycle = 0; cycle < cycles; ++cycle) {
    const hitask::ResolverReport& report = resolver.resolve(q, q_v, qd_prev, qd_v);
    if (report.outcome != hitask::ResolveOutcome::ok)
      ++failures;
    q_v += options.period * qd_v;  // the set point sent to the joint impedance controller
    q += 0.3 * (q_v - q);          // a stiff arm following its set point
    qd_prev = qd_v;
  }

  hitask::Pose tool;
  arm.forward_kinematics(q_v, tool);
  const double error = (tool.position.head<2>() - goal).norm();
  std::printf(
      "embedded_loop: %d cycles at 500 Hz, backend %s, final position error %.3e m, "
      "%d failed cycles\n",
      cycles, std::string(resolver.backend().name()).c_str(), error, failures);
  std::printf("%s", resolver.report().summary().c_str());
  return error < 1e-2 && failures == 0 ? 0 : 1;
}
