#include "hitask/robots/simulator.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "hitask/core/error.hpp"
#include "hitask/core/impedance.hpp"

namespace hitask {

void SimulatorOptions::validate() const {
  if (!(std::isfinite(physics_rate) && physics_rate >= 2000.0)) {
    throw InvalidArgument("simulator physics_rate must be >= 2000 Hz, got " +
                          std::to_string(physics_rate));
  }
  if (!(std::isfinite(damping_ratio) && damping_ratio > 0.0)) {
    throw InvalidArgument("simulator damping_ratio must be > 0, got " +
                          std::to_string(damping_ratio));
  }
}

ImpedanceSimulator::ImpedanceSimulator(const ArmDynamics& arm, const Eigen::MatrixXd& stiffness,
                                       Environment environment, SimulatorOptions options)
    : arm_(arm),
      K_(stiffness),
      environment_(std::move(environment)),
      options_(options),
      M_factor_(arm.dof()) {
  const int n = arm.dof();
  validate_stiffness(K_, n, "simulator stiffness K");
  environment_.validate();
  options_.validate();
  for (Eigen::VectorXd* v : {&q_, &qd_, &q_v_, &tau_, &damping_, &rhs_, &coriolis_, &k1q_, &k1v_,
                             &k2q_, &k2v_, &k3q_, &k3v_, &k4q_, &k4v_, &q_tmp_, &qd_tmp_}) {
    v->setZero(n);
  }
  M_.setZero(n, n);
  J_.setZero(6, n);
  const RobotModel& model = arm.kinematics();
  contact_frames_ = environment_.frames();
  for (int f : contact_frames_) {
    if (f < 0 || f >= model.frame_count() || (f == 0 && !model.has_tool_frame())) {
      throw InvalidArgument("simulator environment: an item acts on frame " + std::to_string(f) +
                            (f == 0 ? ", the tool frame, which the robot does not have"
                                    : ", which the robot does not have") +
                            "; its frames are: " + model.frame_list());
    }
  }
  tool_only_ = contact_frames_.empty() || contact_frames_ == std::vector<int>{0};
  contact_poses_.assign(contact_frames_.size(), Pose{});
  contact_jacobians_.assign(contact_frames_.size(), Jacobian::Zero(6, n));
}

void ImpedanceSimulator::reset(const Eigen::Ref<const Eigen::VectorXd>& q0) {
  if (q0.size() != arm_.dof() || !q0.allFinite()) {
    throw InvalidArgument("simulator start pose must have " + std::to_string(arm_.dof()) +
                          " finite joint positions");
  }
  q_ = q0;
  q_v_ = q0;
  qd_.setZero();
  time_ = 0.0;
}

void ImpedanceSimulator::set_virtual_setpoint(const Eigen::Ref<const Eigen::VectorXd>& q_v) {
  q_v_ = q_v;
}

void ImpedanceSimulator::advance(double duration) {
  const double dt = 1.0 / options_.physics_rate;
  const long steps = std::lround(duration / dt);
  for (long k = 0; k < steps; ++k)
    step(dt);
}

const Eigen::VectorXd& ImpedanceSimulator::measured_torque() {
  tau_.noalias() = K_ * (q_v_ - q_);
  return tau_;
}

Eigen::Vector3d ImpedanceSimulator::external_force(int frame) const {
  std::vector<Pose> pose(1);
  std::vector<Jacobian> J(1, Jacobian::Zero(6, arm_.dof()));
  arm_.kinematics().frames_pose_and_jacobian(q_, {frame}, pose, J);
  const Eigen::Vector3d velocity = J[0].topRows<3>() * qd_;
  return environment_.contact_force(frame, pose[0].position, velocity) +
         environment_.push_force(frame, time_);
}

// M qdd = K (q_v - q) - D qd - c(q, qd) + J^T f; the controller's gravity feed-forward cancels
// g(q) exactly, as it does on the LBR's impedance controller.
void ImpedanceSimulator::acceleration(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                      Eigen::VectorXd& qdd) {
  arm_.mass_matrix(q, M_);
  arm_.coriolis(q, qd, coriolis_);
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  if (tool_only_) {
    arm_.kinematics().pose_and_jacobian(q, tool_, J_);
    const Eigen::Vector3d velocity = J_.topRows<3>() * qd;
    force = environment_.contact_force(0, tool_.position, velocity) + environment_.push_force(0, t);
  }
  for (int i = 0; i < q.size(); ++i) {
    damping_(i) = 2.0 * options_.damping_ratio * std::sqrt(K_(i, i) * M_(i, i));
  }
  rhs_.noalias() = K_ * (q_v_ - q);
  rhs_ -= damping_.cwiseProduct(qd) + coriolis_;
  if (tool_only_) {
    rhs_.noalias() += J_.topRows<3>().transpose() * force;
  } else {
    // Each frame's contacts and pushes act through its own Jacobian.
    arm_.kinematics().frames_pose_and_jacobian(q, contact_frames_, contact_poses_,
                                               contact_jacobians_);
    for (std::size_t k = 0; k < contact_frames_.size(); ++k) {
      const auto Jk = contact_jacobians_[k].topRows<3>();
      const Eigen::Vector3d velocity = Jk * qd;
      force = environment_.contact_force(contact_frames_[k], contact_poses_[k].position, velocity) +
              environment_.push_force(contact_frames_[k], t);
      rhs_.noalias() += Jk.transpose() * force;
    }
  }
  M_factor_.compute(M_);
  qdd = M_factor_.solve(rhs_);
}

void ImpedanceSimulator::step(double dt) {
  // Classical RK4 on (q, qd).
  k1q_ = qd_;
  acceleration(time_, q_, qd_, k1v_);
  q_tmp_ = q_ + 0.5 * dt * k1q_;
  qd_tmp_ = qd_ + 0.5 * dt * k1v_;
  k2q_ = qd_tmp_;
  acceleration(time_ + 0.5 * dt, q_tmp_, qd_tmp_, k2v_);
  q_tmp_ = q_ + 0.5 * dt * k2q_;
  qd_tmp_ = qd_ + 0.5 * dt * k2v_;
  k3q_ = qd_tmp_;
  acceleration(time_ + 0.5 * dt, q_tmp_, qd_tmp_, k3v_);
  q_tmp_ = q_ + dt * k3q_;
  qd_tmp_ = qd_ + dt * k3v_;
  k4q_ = qd_tmp_;
  acceleration(time_ + dt, q_tmp_, qd_tmp_, k4v_);
  q_ += dt / 6.0 * (k1q_ + 2.0 * k2q_ + 2.0 * k3q_ + k4q_);
  qd_ += dt / 6.0 * (k1v_ + 2.0 * k2v_ + 2.0 * k3v_ + k4v_);
  time_ += dt;
}

}  // namespace hitask
