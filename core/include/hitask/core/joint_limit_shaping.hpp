// Joint-limit shaping (paper Section III-D; docs/resolver.md, "Joint-limit shaping"): turns the
// joint position, velocity, acceleration and static torque limits into hard bounds on the velocity
// command qd_v of the virtual set point, q_v <- q_v + T qd_v.
//
// For a diagonal stiffness K the result is a box qd_lo <= qd_v <= qd_hi. For a non-diagonal K
// the torque limit |K (q_v + T qd_v - q)| <= tau_max couples the joints; it is then returned as
// n extra rows  torque_lower <= (T K) qd_v <= torque_upper  and the box carries only the
// position, velocity and acceleration limits.
//
// Priorities, highest first (documented in docs/resolver.md):
//  1. The result is never NaN and never empty (lo <= hi, and for a non-diagonal K the rows and
//     the box always have a common point).
//  2. Position and torque safety. A joint whose q_v lies outside its allowed range [q_lo, q_hi]
//     (start-up outside the limits, or a contact that pushed the physical arm so far that the
//     spring torque exceeds tau_max) is steered back: the box forces the step back towards the
//     range, as much as one period allows but at no more than v_max. If the torque range
//     [q - K^-1 tau_max, q + K^-1 tau_max] and the position range [q_min, q_max] do not overlap
//     (the environment holds the arm more than K^-1 tau_max beyond a position limit), the torque
//     limit wins: the allowed range collapses to the end of the torque range nearest to the
//     position range, so the robot never pushes harder than tau_max.
//  3. The velocity limit v_max (never exceeded, except that the box always contains a point of
//     the allowed range's direction: see 2).
//  4. The braking bound and the acceleration step bound |qd_v - qd_v_prev| <= a_max T (on by
//     default). They are relaxed by the least amount needed when they conflict with the above
//     (the box then collapses to its end nearest to the bound, and the joint is flagged).
//
// The braking bound is the discrete-time form of the paper's sqrt(2 a_max d): the largest speed
// b(d) from which a sequence of steps, each slower by a_max T and the last one shorter, stops
// exactly within the distance d (with u = d / (a_max T^2) and m = floor(sqrt(1/4 + 2u) - 1/2)
// full steps, b = a_max T (u / (m + 1) + m / 2)). It satisfies b(d - T b(d)) = b(d) - a_max T,
// so a joint that brakes along it reaches its range end without ever needing a larger step
// than the acceleration bound allows; sqrt(2 a_max d) is larger by about a_max T / 2 and does.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hitask/core/robot_model.hpp"

namespace hitask {

/// Why a joint's box is what it is this cycle (bit flags, see JointLimitShaper::flags()).
enum JointShapingFlag : std::uint8_t {
  joint_inside = 0,
  /// q_v was outside [q_lo, q_hi] (position or torque); the box steers it back.
  joint_outside_range = 1u << 0,
  /// The torque range and the position range did not overlap; the torque range won.
  joint_range_conflict = 1u << 1,
  /// The braking bound sqrt(2 a_max d) had to be relaxed to keep the box non-empty.
  joint_braking_relaxed = 1u << 2,
  /// The acceleration step bound had to be relaxed (the box is a point at its nearest end).
  joint_acceleration_relaxed = 1u << 3,
  /// q, q_v or qd_v_prev was not finite; the box is [0, 0] (or the acceleration step ignored).
  joint_invalid_input = 1u << 4,
};

/// Which limit set one side of a joint's box (JointLimitShaper::lower_source, upper_source).
/// The braking bound counts as the position limit it brakes for; a position range narrowed by
/// the torque range (q -+ K^-1 tau_max) counts as torque.
enum class BoundSource : std::uint8_t {
  none = 0,  ///< no limit on that side (infinite), or invalid input
  position = 1,
  velocity = 2,
  acceleration = 3,
  torque = 4,
};

struct JointLimitShapingOptions {
  /// Control period T, s. > 0.
  double period = 0.002;
  /// Also bound |qd_v - qd_v_prev| <= a_max T (lowest priority of all limits). Default on: the
  /// acceleration limit is one of the hard top-level limits.
  bool acceleration_step_bound = true;

  /// Throws InvalidArgument naming the field that is out of range.
  void validate() const;
};

/// Setup once (allocates, may throw), then shape() every cycle (no allocation, no exception).
class JointLimitShaper {
 public:
  JointLimitShaper() = default;
  /// See setup().
  JointLimitShaper(const JointLimits& limits, const Eigen::MatrixXd& stiffness,
                   const JointLimitShapingOptions& options);

  /// Stores the limits and K (n x n, symmetric positive definite) and allocates the workspace.
  /// Throws InvalidArgument for invalid limits, K or options.
  void setup(const JointLimits& limits, const Eigen::MatrixXd& stiffness,
             const JointLimitShapingOptions& options);

  /// Computes the bounds for the next step from the physical position q, the set point q_v and
  /// the previous command qd_v_prev (all size n). No allocation, no exception; the inputs'
  /// sizes must be n (checked by the resolver).
  void shape(const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& q_v,
             const Eigen::Ref<const Eigen::VectorXd>& qd_v_prev) noexcept;

  int dof() const { return static_cast<int>(lower_.size()); }
  /// True if K has off-diagonal entries: the torque limit is then given as rows.
  bool has_torque_rows() const { return coupled_; }
  /// n if has_torque_rows(), else 0.
  int torque_row_count() const { return coupled_ ? dof() : 0; }

  /// The box on qd_v, rad/s (may hold +-infinity where there is no limit; never NaN).
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  /// Rows of the torque constraint, T K (n x n); only meaningful if has_torque_rows().
  const Eigen::MatrixXd& torque_matrix() const { return torque_matrix_; }
  /// torque_lower <= T K qd_v <= torque_upper, Nm; only meaningful if has_torque_rows().
  const Eigen::VectorXd& torque_lower() const { return torque_lower_; }
  const Eigen::VectorXd& torque_upper() const { return torque_upper_; }
  /// A command that satisfies the box and the torque rows: the safe fallback (zero projected
  /// into the box when K is diagonal; for a coupled K a step that reduces the torque uniformly).
  const Eigen::VectorXd& safe_command() const { return safe_; }
  /// Per joint, a combination of JointShapingFlag bits for the last shape() call.
  const std::vector<std::uint8_t>& flags() const { return flags_; }
  /// OR of all joints' flags.
  std::uint8_t combined_flags() const { return combined_; }
  /// Per joint, the limit that set lower() and upper() in the last shape() call.
  const std::vector<BoundSource>& lower_source() const { return lower_source_; }
  const std::vector<BoundSource>& upper_source() const { return upper_source_; }

  const JointLimitShapingOptions& options() const { return options_; }

 private:
  JointLimitShapingOptions options_;
  JointLimits limits_;
  Eigen::MatrixXd stiffness_;
  Eigen::VectorXd torque_range_;  // K^-1 tau_max for a diagonal K
  bool coupled_ = false;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
  Eigen::MatrixXd torque_matrix_;
  Eigen::VectorXd torque_lower_;
  Eigen::VectorXd torque_upper_;
  Eigen::VectorXd safe_;
  Eigen::VectorXd torque_;   // K (q_v - q)
  Eigen::VectorXd product_;  // T K safe_
  std::vector<std::uint8_t> flags_;
  std::vector<BoundSource> lower_source_;
  std::vector<BoundSource> upper_source_;
  std::uint8_t combined_ = 0;
};

}  // namespace hitask
