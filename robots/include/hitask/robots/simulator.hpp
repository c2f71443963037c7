// A simulated joint-impedance controlled arm: rigid-body dynamics under the impedance law
//   tau = K (q_v - q) - D qd + g(q),
// integrated with fixed-step RK4 at `physics_rate`, while the virtual set point q_v is held
// (zero-order hold) between controller updates.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "hitask/robots/arm_dynamics.hpp"
#include "hitask/robots/environment.hpp"

namespace hitask {

struct SimulatorOptions {
  /// Integration rate, Hz, >= 2000 (the arm with K = 200 Nm/rad and a 5 kN/m contact has modes
  /// around 10-30 Hz; 2 kHz RK4 resolves them with a wide margin).
  double physics_rate = 4000.0;
  /// Damping ratio zeta of the per-joint rule D_ii = 2 zeta sqrt(K_ii M_ii(q)), > 0. The mass
  /// matrix diagonal is re-evaluated at every physics step, so D follows the configuration.
  double damping_ratio = 0.7;

  void validate() const;
};

class ImpedanceSimulator {
 public:
  /// `arm` must outlive the simulator. K: n x n SPD stiffness (validated). The environment's
  /// items act on frames of arm.kinematics(); an index out of range, or the tool frame of a
  /// model without one, is an InvalidArgument naming the item.
  ImpedanceSimulator(const ArmDynamics& arm, const Eigen::MatrixXd& stiffness,
                     Environment environment, SimulatorOptions options = {});

  /// Places the arm at rest at q0 with q_v = q0 (no deflection) and time 0.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q0);
  /// The controller's new set point, held until the next call.
  void set_virtual_setpoint(const Eigen::Ref<const Eigen::VectorXd>& q_v);
  /// Integrates for `duration` seconds (a whole number of physics steps, rounded to nearest).
  void advance(double duration);

  double time() const { return time_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qd() const { return qd_; }
  const Eigen::VectorXd& q_v() const { return q_v_; }
  /// K (q_v - q): the static torque the impedance controller reports.
  const Eigen::VectorXd& measured_torque();
  /// Contact plus push force acting at `frame` (0: the tool) at the current state, N, base axes.
  Eigen::Vector3d external_force(int frame = 0) const;
  /// Damping used in the last step.
  const Eigen::VectorXd& damping() const { return damping_; }
  const Environment& environment() const { return environment_; }

 private:
  void acceleration(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                    Eigen::VectorXd& qdd);
  void step(double dt);

  const ArmDynamics& arm_;
  Eigen::MatrixXd K_;
  Environment environment_;
  SimulatorOptions options_;
  double time_ = 0.0;
  Eigen::VectorXd q_, qd_, q_v_, tau_, damping_;
  // Workspaces.
  Eigen::MatrixXd M_;
  Eigen::LDLT<Eigen::MatrixXd> M_factor_;
  Eigen::VectorXd rhs_, coriolis_;
  Eigen::VectorXd k1q_, k1v_, k2q_, k2v_, k3q_, k3v_, k4q_, k4v_, q_tmp_, qd_tmp_;
  Jacobian J_;
  Pose tool_;
  // Contacts and pushes on frames other than the tool: their frames' poses and Jacobians.
  bool tool_only_ = true;
  std::vector<int> contact_frames_;
  std::vector<Pose> contact_poses_;
  std::vector<Jacobian> contact_jacobians_;
};

}  // namespace hitask
