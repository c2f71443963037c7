// The abstract kinematic model the resolver needs: dimension, limits, tool pose and Jacobian.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hitask {

/// Tool pose in base axes.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< m
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< tool axes in base axes
};

/// 6 x n geometric Jacobian in base axes: rows 0-2 linear velocity of the tool point (m/s),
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

/// A serial robot's kinematics. Implementations keep internal workspaces, so one instance must
/// not be used from two threads at once; the calls below do not allocate after construction.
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
};

}  // namespace hitask
