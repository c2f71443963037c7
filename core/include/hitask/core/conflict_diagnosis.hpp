// Conflict attribution: why a task of a priority level is not met, and by how much each cause
// holds it back (docs/resolver.md, "Why is a task not met?").
//
// Level k solves over w = [qd; s]: min 1/2 rho |qd|^2 + 1/2 |s|^2 with its soft rows, the frozen
// rows of the levels above and the shaped joint bounds. At the optimum the soft rows'
// multipliers are the slacks, and stationarity in qd reads
//
//   A' s = -(rho qd + sum_r a_r y_r + sum_j e_j z_j)     (active frozen rows r, joint bounds j).
//
// For one task t (rows A_t, slack s_t), |s_t| > slack_tolerance:
//  1. the unreachable share u = |s_t - P_t s_t|^2 / |s_t|^2, P_t the projector onto range(A_t):
//     the part of the error that no joint velocity changes (a singular or missing direction);
//  2. v = A_t' s_t, the joint-space direction the task is held back along, is split among the
//     binding constraints in the cascade's order (joint bounds and torque rows, then the frozen
//     rows of level 0, 1, ..., k-1 by task, then the other tasks of level k): each group's share
//     is |part of v in the span of its normals, not in the span of the groups before|^2 / |v|^2
//     (Gram-Schmidt in that order), times 1 - u;
//  3. what lies outside every span is the regularization's (rho qd) share.
// The shares are non-negative and sum to one. Multipliers are used only to decide which
// constraints bind, never to weigh them: nearly dependent frozen rows carry huge multipliers of
// opposite signs, while the projections stay well defined.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "hitask/core/active_set.hpp"
#include "hitask/core/joint_limit_shaping.hpp"

namespace hitask {

/// What holds a task back.
enum class BlockerKind : std::uint8_t {
  joint_position,      ///< a joint bound set by the position limit (or its braking bound)
  joint_velocity,      ///< a joint bound set by the velocity limit
  joint_acceleration,  ///< a joint bound set by the acceleration step bound
  joint_torque,        ///< a joint bound or torque row set by the static torque limit
  higher_task,         ///< the frozen rows of a task of a higher-priority level
  same_level_task,     ///< another task of the same level (its slack)
};

/// "joint_position", "joint_velocity", ..., "higher_task", "same_level_task".
std::string_view to_string(BlockerKind kind);
/// "lower", "upper", "both" (equality) or "none" (inactive): the side a blocker holds at.
std::string_view side_name(ActiveSide side);
/// The kind of a joint bound whose limit is `source`.
BlockerKind blocker_kind(BoundSource source);

/// One cause and its share of a task's unmet error.
struct Blocker {
  BlockerKind kind = BlockerKind::higher_task;
  /// Level of the blocking task (0 = highest priority); -1 for a joint limit.
  int level = -1;
  /// Task index within `level`, or the joint index for a joint limit.
  int index = -1;
  /// The side the blocking bound or band holds at (equality for an equality row); for a
  /// same-level task, the side its own error lies on (upper: above its band).
  ActiveSide side = ActiveSide::inactive;
  double share = 0.0;  ///< in [0, 1]
};

/// The attribution of one task in one cycle. Sized at setup; filling it never allocates.
struct TaskConflict {
  /// |s_t| > slack_tolerance this cycle (false also when the level was not solved).
  bool unmet = false;
  double slack_norm = 0.0;      ///< |s_t|, rate units
  double unreachable = 0.0;     ///< share no joint velocity can reduce
  double regularization = 0.0;  ///< share left to rho |qd|^2
  int blocker_count = 0;
  std::vector<Blocker> blocker_storage;  ///< capacity; the first blocker_count are valid

  /// Blockers in the cascade's order (joint limits, higher levels, same level).
  std::span<const Blocker> blockers() const {
    return {blocker_storage.data(), static_cast<std::size_t>(blocker_count)};
  }
  /// unreachable + regularization + the blockers' shares (1 for an unmet task).
  double total_share() const;
};

/// The attribution's tolerances, one place.
struct ConflictSettings {
  /// A task with |s_t| above this (rate units) is unmet and gets an attribution.
  double slack_tolerance = 1e-6;
  /// A constraint binds if it is active, its multiplier has the sign of its active side, and
  /// |multiplier| |normal| exceeds this (the solver's stationarity holds to about 1e-9).
  double binding_tolerance = 1e-7;
  /// Gram-Schmidt keeps a normal's new direction only if its norm after orthogonalization is
  /// at least this times the normal's norm; below that the row counts as dependent on the
  /// groups before it (so a share can move to an earlier group where rows become dependent).
  double rank_tolerance = 1e-8;

  /// Throws InvalidArgument naming the field that is out of range (each must be finite, > 0).
  void validate() const;
};

/// Where a hard row or a soft row of a level's QP comes from.
struct ConstraintOrigin {
  BlockerKind kind = BlockerKind::higher_task;
  int level = -1;  ///< for higher_task / same_level_task
  int index = -1;  ///< task within level, or joint
};

/// Computes TaskConflicts for one level at a time: begin_level(), the level's rows and binding
/// candidates, then finish(). setup() allocates; the rest does not (beyond setup's capacities
/// nothing is added: extra rows are counted in dropped()).
class ConflictAnalyzer {
 public:
  /// `joints` n, at most `max_task_rows` rows per task and `max_rows` rows (own + hard + bounds)
  /// per level, `max_groups` distinct blocker groups per task.
  void setup(int joints, int max_task_rows, int max_rows, int max_groups,
             const ConflictSettings& settings = {});

  /// Starts a level with `tasks` tasks (its own rows follow with add_task_row).
  void begin_level(int level, int tasks);
  /// An own soft row of task `task` (0-based within the level): normal a (size n) and slack s.
  void add_task_row(int task, const Eigen::Ref<const Eigen::VectorXd>& normal, double slack);
  /// An active joint bound on qd_j at `side` with multiplier z (QpSolution's sign convention:
  /// z > 0 at the upper bound), set by `source`.
  void add_joint_bound(int joint, ActiveSide side, double multiplier, BoundSource source);
  /// An active hard row (a frozen row of a higher level, or a torque row) with its normal in qd
  /// (size n), its active side and multiplier y (y > 0 at the upper bound).
  void add_hard_row(const ConstraintOrigin& origin, const Eigen::Ref<const Eigen::VectorXd>& normal,
                    ActiveSide side, double multiplier);
  /// The attribution of every task of the level into out[0 .. tasks-1] (each sized by
  /// make_conflict()).
  void finish(std::span<TaskConflict> out);

  /// A TaskConflict sized for this analyzer's capacity (allocates: for setup).
  TaskConflict make_conflict() const;
  /// Rows that did not fit the capacities since begin_level (0 in a correctly sized setup).
  int dropped() const { return dropped_; }
  const ConflictSettings& settings() const { return settings_; }

 private:
  struct Candidate {
    ConstraintOrigin origin;
    int stage = 0;  // 0 joint limits, 1 higher levels, 2 same level
    ActiveSide side = ActiveSide::inactive;
    int column = 0;  // normal in normals_
    int task = -1;   // own task (same-level candidates), else -1
    bool binding = false;
    std::uint64_t key = 0;  // group and order (set by push)
  };
  void push(const Candidate& candidate, const Eigen::Ref<const Eigen::VectorXd>& normal);
  void analyse_task(int task, TaskConflict& out);
  // Adds the part of `w` orthogonal to basis(:, 0..rank) as a new basis column if it is large
  // enough relative to |w|; returns whether it did.
  bool extend_basis(Eigen::Ref<Eigen::MatrixXd> basis, int& rank,
                    Eigen::Ref<Eigen::VectorXd> w) const;

  ConflictSettings settings_;
  int n_ = 0;
  int level_ = 0;
  int tasks_ = 0;
  int dropped_ = 0;
  int count_ = 0;
  int groups_ = 1;
  std::vector<Candidate> candidates_;
  std::vector<int> order_;
  Eigen::MatrixXd normals_;    // n x max_rows
  Eigen::VectorXd slacks_;     // own rows' slacks by column
  Eigen::MatrixXd basis_;      // n x n, orthonormal columns
  Eigen::MatrixXd range_;      // max_task_rows x max_task_rows
  Eigen::VectorXd work_;       // n
  Eigen::VectorXd task_work_;  // max_task_rows
  Eigen::VectorXd task_slack_;
  Eigen::VectorXd v_;
};

}  // namespace hitask
