// Copyright (c) hitask contributors. BSD-3-Clause.
// The closed loop of the robustness tests: a task-stack file's controller (resolver + active_set)
// driving either the simulated impedance-controlled arm (ImpedanceSimulator, full dynamics) or
// a quasi-static plant (QuasiStaticPlant below), with every command checked against the hard
// limits. Faults are injected by the caller between the measurement and resolve().
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hitask/core/error.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/robots/environment.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/robots/simulator.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"

namespace hitask::test {

/// The Table II start pose (deg): tool at (0.48, 0.48, 0.36) m pointing down.
inline Eigen::VectorXd table2_start_pose() {
  Eigen::VectorXd q(7);
  q << 45, -50, 0, 60, 0, -70, 0;
  return q * (M_PI / 180.0);
}

/// The Table II wall: a plane normal to x at x = 0.70 m (5 kN/m, 100 Ns/m).
inline ContactPlane table2_wall(double x = 0.70, double stiffness = 5000.0) {
  ContactPlane wall;
  wall.point = Eigen::Vector3d(x, 0, 0);
  wall.normal = Eigen::Vector3d(-1, 0, 0);
  wall.law.stiffness = stiffness;
  wall.law.damping = 100.0;
  return wall;
}

/// Quasi-static arm: at every instant the physical joints are at the equilibrium of the joint
/// spring and the environment, K (q - q_v) = J(q)^T f_ext(q), solved by Newton steps from the
/// previous q (contact stiffness along the normal enters the step's matrix). Pushes are constant
/// forces set by the caller. Cheap enough for a million cycles; no inertia, so no overshoot.
class QuasiStaticPlant {
 public:
  QuasiStaticPlant(const RobotModel& robot, const Eigen::MatrixXd& K)
      : robot_(robot),
        K_(K),
        q_(K.rows()),
        J_(6, K.rows()),
        lhs_(K.rows(), K.rows()),
        rhs_(K.rows()),
        ldlt_(K.rows()) {}

  void reset(const Eigen::Ref<const Eigen::VectorXd>& q) { q_ = q; }
  std::vector<ContactPlane> planes;
  Eigen::Vector3d push = Eigen::Vector3d::Zero();

  /// Moves q to the equilibrium for the set point q_v (a few Newton steps).
  void settle(const Eigen::Ref<const Eigen::VectorXd>& q_v) {
    for (int it = 0; it < 4; ++it) {
      robot_.pose_and_jacobian(q_, tool_, J_);
      Eigen::Vector3d f = push;
      lhs_ = K_;
      for (const ContactPlane& plane : planes) {
        const double depth = (plane.point - tool_.position).dot(plane.normal);
        if (depth > 0.0) {
          f += plane.law.stiffness * depth * plane.normal;
          const Eigen::Matrix<double, 1, Eigen::Dynamic> row =
              plane.normal.transpose() * J_.topRows<3>();
          lhs_.noalias() += plane.law.stiffness * row.transpose() * row;
        }
      }
      rhs_ = K_ * (q_ - q_v);
      rhs_.noalias() -= J_.topRows<3>().transpose() * f;  // residual of the equilibrium
      if (rhs_.lpNorm<Eigen::Infinity>() < 1e-12)
        break;
      ldlt_.compute(lhs_);
      q_ -= ldlt_.solve(rhs_);
    }
  }
  const Eigen::VectorXd& q() const { return q_; }
  /// Contact force on the tool at the current q, N.
  Eigen::Vector3d contact_force() const {
    Pose tool;
    robot_.forward_kinematics(q_, tool);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (const ContactPlane& plane : planes) {
      const double depth = (plane.point - tool.position).dot(plane.normal);
      if (depth > 0.0)
        f += plane.law.stiffness * depth * plane.normal;
    }
    return f;
  }

 private:
  const RobotModel& robot_;
  Eigen::MatrixXd K_;
  Eigen::VectorXd q_;
  Pose tool_;
  Jacobian J_;
  Eigen::MatrixXd lhs_;
  Eigen::VectorXd rhs_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

/// What the limit checks found over a run (worst values, counts).
struct LimitRecord {
  long cycles = 0;
  long nonfinite_commands = 0;
  long invalid_input_nonzero = 0;      ///< invalid_input cycles whose command was not zero
  double worst_box_violation = 0.0;    ///< max over cycles of how far qd_v left [lower, upper]
  double worst_velocity_excess = 0.0;  ///< max |qd_v_j| - v_max_j (joints inside their range)
  double worst_position_excess = 0.0;  ///< max excess of q_v beyond [q_min, q_max]
  double worst_torque_excess = 0.0;    ///< max |K (q_v + T qd_v - q)_j| - tau_max_j (inside)
  double max_abs_command = 0.0;
  /// Joint-cycles flagged joint_range_conflict (position limit yields to the torque limit).
  long range_conflict_joint_cycles = 0;

  bool limits_held(double tol = 1e-9) const {
    return nonfinite_commands == 0 && invalid_input_nonzero == 0 && worst_box_violation <= tol &&
           worst_velocity_excess <= tol && worst_position_excess <= tol &&
           worst_torque_excess <= 1e-6;
  }
};

/// A task-stack file's controller, ready to run. Throws on a bad file.
struct Controller {
  explicit Controller(const std::string& stack_file, std::unique_ptr<QpBackend> backend = {},
                      const std::function<void(ResolverOptions&)>& tweak = {})
      : Controller(read_task_stack_file(stack_file), std::move(backend), tweak) {}
  /// From a file's text (e.g. a stack written in the test).
  static Controller from_text(const std::string& yaml, std::unique_ptr<QpBackend> backend = {}) {
    return Controller(parse_task_stack(yaml, "test.yaml"), std::move(backend), {});
  }
  Controller(const TaskStackFile& file, std::unique_ptr<QpBackend> backend,
             const std::function<void(ResolverOptions&)>& tweak)
      : robot(KdlRobot::builtin("lbr4")) {
    stack = build_task_stack(file, robot.limits(), TaskRegistry::with_builtins());
    robot.set_limits(stack.limits);
    for (const auto& t : stack.tasks)
      tasks.push_back(t.get());
    ResolverOptions options;
    options.period = stack.period;
    options.rho = stack.rho;
    if (tweak)
      tweak(options);
    if (!backend)
      backend = make_backend(stack.backend);
    resolver = std::make_unique<Resolver>(robot, stack.stiffness, stack.levels, std::move(backend),
                                          options);
  }

  // The resolver refers to `robot` and the tasks: not movable.
  Controller(Controller&&) = delete;
  Controller& operator=(Controller&&) = delete;

  Task& task(const std::string& name) {
    for (Task* t : tasks)
      if (t->name() == name)
        return *t;
    throw InvalidArgument("no task " + name);
  }

  /// Checks one cycle's command qd_v computed from (q, q_v) against the hard limits.
  void check(const Eigen::VectorXd& q, const Eigen::VectorXd& q_v, const Eigen::VectorXd& qd_v,
             const ResolverReport& report, LimitRecord& rec) const {
    ++rec.cycles;
    if (!qd_v.allFinite()) {
      ++rec.nonfinite_commands;
      return;
    }
    rec.max_abs_command = std::max(rec.max_abs_command, qd_v.lpNorm<Eigen::Infinity>());
    const JointLimits& lim = stack.limits;
    const double T = resolver->options().period;
    const Eigen::VectorXd next = q_v + T * qd_v;
    const JointLimitShaper& shaper = resolver->shaper();
    const bool shaped = report.outcome != ResolveOutcome::invalid_input;
    for (int j = 0; j < qd_v.size(); ++j) {
      const double excess =
          std::max({0.0, next(j) - lim.position_max(j), lim.position_min(j) - next(j)});
      const std::uint8_t flags = shaped ? shaper.flags()[static_cast<std::size_t>(j)] : 0;
      if (flags & joint_range_conflict) {
        // Documented: the environment holds the arm more than K^-1 tau_max beyond a position
        // limit; the torque limit wins and q_v follows the torque range.
        ++rec.range_conflict_joint_cycles;
      } else if (flags & joint_outside_range) {
        // q_v outside its range is steered back: the excess must not grow.
        const double before =
            std::max({0.0, q_v(j) - lim.position_max(j), lim.position_min(j) - q_v(j)});
        rec.worst_position_excess = std::max(rec.worst_position_excess, excess - before);
      } else {
        rec.worst_position_excess = std::max(rec.worst_position_excess, excess);
      }
    }
    if (report.outcome == ResolveOutcome::invalid_input) {
      if (!qd_v.isZero(0.0))
        ++rec.invalid_input_nonzero;
      return;
    }
    const Eigen::VectorXd torque = stack.stiffness * (next - q);
    for (int j = 0; j < qd_v.size(); ++j) {
      rec.worst_box_violation = std::max(
          {rec.worst_box_violation, shaper.lower()(j) - qd_v(j), qd_v(j) - shaper.upper()(j)});
      if ((shaper.flags()[static_cast<std::size_t>(j)] & joint_outside_range) == 0) {
        rec.worst_velocity_excess =
            std::max(rec.worst_velocity_excess, std::abs(qd_v(j)) - lim.velocity_max(j));
        rec.worst_torque_excess =
            std::max(rec.worst_torque_excess, std::abs(torque(j)) - lim.torque_max(j));
      }
    }
  }

  KdlRobot robot;
  TaskStack stack;
  std::vector<Task*> tasks;
  std::unique_ptr<Resolver> resolver;
};

inline std::string table2_stack_path() {
  return std::string(HITASK_SOURCE_DIR) + "/scenarios/table2_point_to_point.yaml";
}

}  // namespace hitask::test
