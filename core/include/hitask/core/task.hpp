// The task interface of the paper's Section III-E: a task variable sigma with its Jacobian A with
// respect to q_v, two-sided bounds, a convergence rate and a subspace.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/frame_kinematics.hpp"
#include "hitask/core/impedance.hpp"
#include "hitask/core/robot_model.hpp"

namespace hitask {

/// Robot quantities of one control cycle, computed once by the resolver and read by every task.
struct TaskContext {
  const Eigen::VectorXd& q;          ///< physical joint positions, rad
  const Eigen::VectorXd& q_v;        ///< virtual set point, rad
  const Pose& tool_v;                ///< FK(q_v)
  const Jacobian& jacobian_v;        ///< J(q_v)
  const Pose& tool;                  ///< FK(q)
  const Jacobian& jacobian;          ///< J(q)
  const Eigen::MatrixXd& stiffness;  ///< K
  const WrenchEstimator& wrench;     ///< h and (J(q)^T)^+ K, updated this cycle
  double period;                     ///< control period T, s
  /// The named frames the stack reads (Task::frames()), updated this cycle; null when it reads
  /// none.
  const FrameKinematics* frames = nullptr;

  /// A frame of Task::frame_indices(): -1 is the tool frame (the members above), any other
  /// index a model frame of `frames`.
  const Pose& pose_v_of(int frame) const { return frame < 0 ? tool_v : frames->pose_v(frame); }
  const Jacobian& jacobian_v_of(int frame) const {
    return frame < 0 ? jacobian_v : frames->jacobian_v(frame);
  }
  const Pose& pose_of(int frame) const { return frame < 0 ? tool : frames->pose(frame); }
  const Jacobian& jacobian_of(int frame) const {
    return frame < 0 ? jacobian : frames->jacobian(frame);
  }
  const WrenchEstimator& wrench_of(int frame) const {
    return frame < 0 ? wrench : frames->wrench(frame);
  }
};

/// Which joint columns a task's Jacobian can have nonzero, per row of the full task variable.
using JacobianPattern = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;

/// What a task's structure may depend on: the robot and the stiffness K (a wrench or torque
/// task's Jacobian carries K's pattern). Setup only.
struct TaskStructureContext {
  const RobotModel& model;
  const Eigen::MatrixXd& stiffness;  ///< K, n x n

  /// The joints on the path to a frame of Task::frame_indices() (-1, the tool frame, included).
  std::vector<int> frame_joints(int frame) const {
    return model.frame_joints(frame < 0 ? 0 : frame);
  }
};

/// Base of every task type, built-in or user-defined. A derived type says how to evaluate the
/// full task variable (e.g. 6 rows for a pose) and its Jacobian; the base applies the subspace
/// S (m x full, orthonormal rows) and turns the bounds into rate bounds (paper eq. 4-5):
///   sd_min = Lambda (sigma_min - S sigma),  sd_max = Lambda (sigma_max - S sigma),  rows S A.
/// Setters validate and throw InvalidArgument; with unchanged sizes they never allocate, so
/// targets, bounds and gains can change between cycles.
/// Note on S: the paper writes the subspace as a matrix with orthonormal *columns* and uses
/// S^T A; here S is stored with orthonormal *rows* (the paper's S^T), so the rows are S A.
class Task {
 public:
  /// Subspace = identity (all rows), bounds 0, gains 1. Throws InvalidArgument if
  /// full_dimension < 1.
  Task(std::string name, int full_dimension);
  virtual ~Task() = default;

  /// Registry type name, e.g. "cartesian_pose".
  virtual std::string_view type() const = 0;
  const std::string& name() const { return name_; }
  /// Size of the full task variable before the subspace.
  int full_dimension() const { return full_dimension_; }
  /// m: rows after the subspace.
  int rows() const { return static_cast<int>(subspace_.rows()); }

  /// Allocates the workspaces for an n-joint robot. Called once by the resolver at setup (calling
  /// it again with the same n is harmless). Derived types that need more workspace override it and
  /// call Task::prepare. Throws InvalidArgument if the task cannot work with n joints.
  virtual void prepare(int dof);
  /// The n passed to prepare(), 0 before.
  int dof() const { return dof_; }

  /// The robot frames the task reads, by name, in the order evaluate() uses them; "" is the
  /// model's tool frame. The resolver resolves the names at setup (an unknown name is an error
  /// that lists the model's frames). Setup only; resets frame_indices() to -1 (the tool).
  void set_frames(std::vector<std::string> frames);
  const std::vector<std::string>& frames() const { return frames_; }
  /// The model index of each of frames(), -1 for the tool frame; set by the resolver at setup.
  /// Pass these to TaskContext::pose_v_of() and its siblings.
  const std::vector<int>& frame_indices() const { return frame_indices_; }
  /// Sets frame_indices(); throws InvalidArgument unless there is one per frame.
  void bind_frames(std::vector<int> indices);
  /// True if evaluate() reads the wrench estimate at its frames (TaskContext::wrench_of()), so
  /// the resolver estimates the wrench there. Default false.
  virtual bool reads_wrench() const { return false; }

  /// Reference capture ("initial" references). Some tasks define their variable relative to a
  /// reference taken from the state at start, e.g. a pose task's orientation reference R_ref.
  /// `needs_reference()` is true while such a reference is pending; fill_rows() then captures it
  /// from its context before evaluating (so the first cycle's state is the reference). The app or
  /// resolver may also call capture_reference() explicitly, e.g. when a stack is restarted.
  /// Defaults: no reference, capture does nothing. capture_reference() must not allocate.
  virtual bool needs_reference() const { return false; }
  virtual void capture_reference(const TaskContext& context) { (void)context; }

  /// S, m x full_dimension with orthonormal rows (checked to 1e-9). Resets bounds to 0 and gains
  /// to 1 if m changes.
  void set_subspace(const Eigen::MatrixXd& S);
  /// sigma_min <= sigma_max, both of size m (in the subspace), no NaN. Infinite bounds make a
  /// one-sided inequality (sigma_min = -inf or sigma_max = +inf); sigma_min = +inf or
  /// sigma_max = -inf is rejected.
  void set_bounds(const Eigen::Ref<const Eigen::VectorXd>& sigma_min,
                  const Eigen::Ref<const Eigen::VectorXd>& sigma_max);
  /// Equality task: sigma_min = sigma_max = target.
  void set_target(const Eigen::Ref<const Eigen::VectorXd>& target) { set_bounds(target, target); }
  /// Diagonal of Lambda, size m, each finite and > 0 (1/s).
  void set_gain(const Eigen::Ref<const Eigen::VectorXd>& lambda);
  /// Lambda = lambda I.
  void set_gain(double lambda);

  const Eigen::MatrixXd& subspace() const { return subspace_; }
  /// Changes whenever set_subspace() is called: the rows' pattern (row_pattern()) may have
  /// changed with it.
  std::uint64_t structure_revision() const { return structure_revision_; }

  /// The structure of the full Jacobian (full_dimension() x n): false marks an entry that is
  /// exactly zero at every state, e.g. the columns of joints off a frame's path. The resolver
  /// gives backends that take sparse problems only the entries marked true, and refuses a cycle
  /// whose rows have a nonzero where this says false (docs/resolver.md, "Sparse levels"). Setup
  /// only, called after the frames are bound; `pattern` comes sized and all true. Default: keeps
  /// it all true (a dense Jacobian), right for any task.
  virtual void jacobian_pattern(const TaskStructureContext& context,
                                Eigen::Ref<JacobianPattern> pattern) const;
  /// The structure of the m rows from the full one and S: row i can be nonzero in column c if
  /// some S(i, k) != 0 has `full`(k, c). `rows` is m x n. Does not allocate.
  void row_pattern(const JacobianPattern& full, Eigen::Ref<JacobianPattern> rows) const;
  const Eigen::VectorXd& sigma_min() const { return sigma_min_; }
  const Eigen::VectorXd& sigma_max() const { return sigma_max_; }
  const Eigen::VectorXd& gain() const { return gain_; }

  /// Evaluates the task for this cycle and writes its m rows: A (m x n), sd_min, sd_max (m) and
  /// sigma (m, the current value in the subspace). Requires prepare(n) with n = q_v.size() and
  /// argument sizes m x n / m (checked by assert only: this is the real-time path). Captures a
  /// pending reference first (see needs_reference()). No allocation, no exceptions.
  void fill_rows(const TaskContext& context, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::VectorXd> sd_min, Eigen::Ref<Eigen::VectorXd> sd_max,
                 Eigen::Ref<Eigen::VectorXd> sigma);

 protected:
  /// The full task variable (size full_dimension()) and its Jacobian with respect to q_v
  /// (full_dimension() x n). Must not allocate.
  virtual void evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                        Eigen::Ref<Eigen::MatrixXd> jacobian) = 0;
  /// Optional, for a task whose full dimension is large and whose subspace selects a few of its
  /// rows (a joint task on one arm of a cell): only the full rows `rows(i)`, into sigma(i) and
  /// row i of `jacobian` (rows.size() x n), the same values evaluate() gives them. Returns false
  /// if the type does not provide it (the default); evaluate() is then used. Must not allocate.
  virtual bool evaluate_selected(const TaskContext& context, const Eigen::VectorXi& rows,
                                 Eigen::Ref<Eigen::VectorXd> sigma,
                                 Eigen::Ref<Eigen::MatrixXd> jacobian);

 private:
  std::string name_;
  int full_dimension_;
  std::vector<std::string> frames_;
  std::vector<int> frame_indices_;
  int dof_ = 0;
  Eigen::MatrixXd subspace_;
  std::uint64_t structure_revision_ = 0;
  Eigen::VectorXd sigma_min_;
  Eigen::VectorXd sigma_max_;
  Eigen::VectorXd gain_;
  Eigen::VectorXd full_sigma_;
  Eigen::MatrixXd full_jacobian_;
  // When every row of the subspace is a unit basis vector (a selection of axes, the identity
  // included), row i of the task is row selected_(i) of the full one, copied instead of
  // multiplied by S (the same values: the other products are exact zeros).
  Eigen::VectorXi selected_;
  bool is_selection_ = false;

  void update_selection();
};

}  // namespace hitask
