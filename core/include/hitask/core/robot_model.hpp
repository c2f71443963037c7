// The abstract kinematic model the resolver needs: dimension, limits, and the poses and Jacobians
// of the tool frame and of named frames.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace hitask {

/// Pose of a frame (the tool, a link, a frame fixed to a link) in base axes.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< m
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< frame axes in base axes
};

/// 6 x n geometric Jacobian in base axes: rows 0-2 linear velocity of the frame's origin (m/s),
/// rows 3-5 angular velocity (rad/s), per unit joint velocity.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// Per-joint limits, SI units. A limit that does not exist is +infinity (or -infinity for
/// position_min).
struct JointLimits {
  Eigen::VectorXd position_min;      ///< rad
  Eigen::VectorXd position_max;      ///< rad
  Eigen::VectorXd velocity_max;      ///< rad/s, > 0
  Eigen::VectorXd acceleration_max;  ///< rad/s^2, > 0
  Eigen::VectorXd torque_max;        ///< Nm, > 0

  /// All vectors of size n, position_min = -inf, the rest +inf.
  static JointLimits unlimited(int n);
  int size() const { return static_cast<int>(position_min.size()); }
  /// Throws InvalidArgument naming the field and joint: wrong size, NaN, min > max,
  /// non-positive maxima. `what` prefixes the message (e.g. a file name).
  void validate(int n, const std::string& what = "joint limits") const;
};

/// A robot's kinematics: a serial chain or a fixed-base tree. Frame 0 is the tool frame, the one
/// `forward_kinematics` and `jacobian` report; a model may name more frames (links, frames fixed
/// to links), which tasks select by name (docs/robots.md, "Frames"). Implementations keep internal
/// workspaces, so one instance must not be used from two threads at once; the calls below do not
/// allocate after construction.
class RobotModel {
 public:
  virtual ~RobotModel() = default;

  /// Number of joints n.
  virtual int dof() const = 0;
  virtual const std::vector<std::string>& joint_names() const = 0;
  virtual const JointLimits& limits() const = 0;

  /// Tool pose at joint positions q (size n, finite; not checked here).
  virtual void forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& tool) const = 0;
  /// Jacobian at q; `jacobian` must have n columns.
  virtual void jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Jacobian& jacobian) const = 0;

  /// Both at once; implementations may share work. Default: the two calls above.
  virtual void pose_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& tool,
                                 Jacobian& jacobian) const {
    forward_kinematics(q, tool);
    this->jacobian(q, jacobian);
  }

  /// Number of frames, >= 1 (frame 0 is the tool frame). Default: 1.
  virtual int frame_count() const { return 1; }
  /// Name of frame `frame` (0 <= frame < frame_count()). Default: "tool".
  virtual const std::string& frame_name(int frame) const;
  /// False when the model has no tool frame (a branching tree loaded without a tip link): frame
  /// 0 then stays at the base with a zero Jacobian and a task must name its frame.
  virtual bool has_tool_frame() const { return true; }
  /// The joints on the path from the base to `frame`, ascending: the only columns of its
  /// Jacobian that can be nonzero. Default: every joint. For setup (allocates).
  virtual std::vector<int> frame_joints(int frame) const;
  /// Poses and Jacobians (6 x n each) of the frames `frames` at q, computed together:
  /// `poses[i]` and `jacobians[i]` belong to `frames[i]`. The vectors must already have
  /// frames.size() entries and the Jacobians n columns; no allocation. Default: frame 0 only.
  virtual void frames_pose_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const std::vector<int>& frames, std::vector<Pose>& poses,
                                        std::vector<Jacobian>& jacobians) const;

  /// Index of the frame called `name`, -1 if there is none (the tool frame of a model without
  /// one is not found).
  int find_frame(std::string_view name) const;
  /// The frame names, comma separated, for error messages.
  std::string frame_list() const;
};

}  // namespace hitask
