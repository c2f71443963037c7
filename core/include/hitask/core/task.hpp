// The task interface of the paper's Section III-E: a task variable sigma with its Jacobian A with
// respect to q_v, two-sided bounds, a convergence rate and a subspace.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "hitask/core/impedance.hpp"
#include "hitask/core/robot_model.hpp"

namespace hitask {

/// Robot quantities of one control cycle, computed once by the resolver and read by every task.
struct TaskContext {
  const Eigen::VectorXd& q;           ///< physical joint positions, rad
  const Eigen::VectorXd& q_v;         ///< virtual set point, rad
  const Pose& tool_v;                 ///< FK(q_v)
  const Jacobian& jacobian_v;         ///< J(q_v)
  const Pose& tool;                   ///< FK(q)
  const Jacobian& jacobian;           ///< J(q)
  const Eigen::MatrixXd& stiffness;   ///< K
  const WrenchEstimator& wrench;      ///< h and (J(q)^T)^+ K, updated this cycle
  double period;                      ///< control period T, s
};

/// Base of every task type, built-in or user-defined. A derived type says how to evaluate the
/// full task variable (e.g. 6 rows for a pose) and its Jacobian; the base applies the subspace
/// S (m x full, orthonormal rows) and turns the bounds into rate bounds (paper eq. 4-5):
///   sd_min = Lambda (sigma_min - S sigma),  sd_max = Lambda (sigma_max - S sigma),  rows S A.
/// Setters validate and throw InvalidArgument; with unchanged sizes they never allocate, so
/// targets, bounds and gains can change between cycles.
class Task {
 public:
  Task(std::string name, int full_dimension);
  virtual ~Task() = default;

  /// Registry type name, e.g. "cartesian_pose".
  virtual std::string_view type() const = 0;
  const std::string& name() const { return name_; }
  /// Size of the full task variable before the subspace.
  int full_dimension() const { return full_dimension_; }
  /// m: rows after the subspace.
  int rows() const { return static_cast<int>(subspace_.rows()); }

  /// Allocates the workspaces for an n-joint robot. Called once by the resolver at setup.
  virtual void prepare(int dof);

  /// S, m x full_dimension with orthonormal rows (checked to 1e-9). Resets bounds to 0 and gains
  /// to 1 if m changes.
  void set_subspace(const Eigen::MatrixXd& S);
  /// sigma_min <= sigma_max, both of size m (in the subspace).
  void set_bounds(const Eigen::Ref<const Eigen::VectorXd>& sigma_min,
                  const Eigen::Ref<const Eigen::VectorXd>& sigma_max);
  /// Equality task: sigma_min = sigma_max = target.
  void set_target(const Eigen::Ref<const Eigen::VectorXd>& target) { set_bounds(target, target); }
  /// Diagonal of Lambda, size m, each > 0 (1/s).
  void set_gain(const Eigen::Ref<const Eigen::VectorXd>& lambda);

  const Eigen::MatrixXd& subspace() const { return subspace_; }
  const Eigen::VectorXd& sigma_min() const { return sigma_min_; }
  const Eigen::VectorXd& sigma_max() const { return sigma_max_; }
  const Eigen::VectorXd& gain() const { return gain_; }

  /// Evaluates the task for this cycle and writes its m rows: A (m x n), sd_min, sd_max (m) and
  /// sigma (m, the current value in the subspace). No allocation.
  void fill_rows(const TaskContext& context, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::VectorXd> sd_min, Eigen::Ref<Eigen::VectorXd> sd_max,
                 Eigen::Ref<Eigen::VectorXd> sigma);

 protected:
  /// The full task variable (size full_dimension()) and its Jacobian with respect to q_v
  /// (full_dimension() x n). Must not allocate.
  virtual void evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                        Eigen::Ref<Eigen::MatrixXd> jacobian) = 0;

 private:
  std::string name_;
  int full_dimension_;
  Eigen::MatrixXd subspace_;
  Eigen::VectorXd sigma_min_;
  Eigen::VectorXd sigma_max_;
  Eigen::VectorXd gain_;
  Eigen::VectorXd full_sigma_;
  Eigen::MatrixXd full_jacobian_;
};

}  // namespace hitask
