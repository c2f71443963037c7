// A workcell of N LBR IV arms running the merged Table II stack (examples/workcell), its
// resolver on a chosen backend, and the closed loop the workcell tests drive it with.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <numbers>
#include <string>
#include <utility>

#include "../../examples/dual_arm_carry/relative_position_task.hpp"
#include "../../examples/workcell/workcell_stack.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"

namespace hitask::test {

struct Cell {
  KdlRobot robot;
  TaskStack stack;
  std::unique_ptr<Resolver> resolver;

  Cell(int arms, bool split, const std::string& backend = "active_set", bool coupled = false)
      : Cell(arms, split, make_backend(backend), coupled) {}

  Cell(int arms, bool split, std::unique_ptr<QpBackend> backend, bool coupled)
      : robot(KdlRobot::builtin("workcell_lbr4_" + std::to_string(arms))) {
    const TaskStackFile parsed =
        parse_task_stack(workcell::workcell_stack(arms, coupled), "workcell");
    TaskRegistry registry = TaskRegistry::with_builtins();
    carry::register_relative_position(registry);  // the coupled stack's task
    stack = build_task_stack(parsed, robot, registry);
    robot.set_limits(stack.limits);
    ResolverOptions options = resolver_options(stack);
    options.split_blocks = split;
    resolver = std::make_unique<Resolver>(robot, stack.stiffness, stack.levels, std::move(backend),
                                          options);
  }
};

/// The arms' start: the Table II posture, each arm a little further along, so that their
/// levels differ.
inline Eigen::VectorXd workcell_start(int arms) {
  const double d = std::numbers::pi / 180.0;
  const double start[7] = {45 * d, -50 * d, 0, 60 * d, 0, -70 * d, 0};
  Eigen::VectorXd q(7 * arms);
  for (int j = 0; j < q.size(); ++j)
    q(j) = start[j % 7] + 0.05 * (j / 7);
  return q;
}

/// The closed loop the workcell tests drive their resolvers with: the command integrated into
/// q_v over one period, the robot following its set point as a first-order lag.
struct ClosedLoop {
  Eigen::VectorXd q;
  Eigen::VectorXd q_v;
  Eigen::VectorXd prev;  // the last command
  double period;

  ClosedLoop(int arms, double period_s)
      : q(workcell_start(arms)), q_v(q), prev(Eigen::VectorXd::Zero(7 * arms)), period(period_s) {}
  void step(const Eigen::VectorXd& qd) {
    q_v += period * qd;
    q += 0.3 * (q_v - q);
    prev = qd;
  }
};

}  // namespace hitask::test
