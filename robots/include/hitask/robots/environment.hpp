// What the simulated robot touches and who pushes it: spring-damper contacts with planes and
// boxes at a frame's origin (the tool by default), and scripted external forces on a frame.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hitask {

/// Contact law shared by planes and boxes: along the surface normal n, with penetration depth
/// delta >= 0 and normal velocity v_n, f = max(0, stiffness * delta - damping * v_n) n.
/// The force never pulls (no adhesion) and there is no friction.
struct ContactLaw {
  double stiffness = 5000.0;  ///< N/m
  double damping = 100.0;     ///< Ns/m
};

/// The half-space behind a plane: `normal` (unit) points out of the obstacle into free space.
struct ContactPlane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< m, base axes
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit
  ContactLaw law;
  int frame = 0;  ///< the robot frame whose origin touches it (RobotModel index; 0: the tool)
};

/// An axis-aligned solid box; the tool is pushed out through the nearest face.
struct ContactBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d max = Eigen::Vector3d::Zero();  ///< m
  ContactLaw law;
  int frame = 0;  ///< the robot frame whose origin touches it (RobotModel index; 0: the tool)
};

/// A force on the tool (base axes) ramped up linearly over `ramp` s from `start`, held, and
/// ramped down over `ramp` s to end at `start + duration`.
struct Push {
  double start = 0.0;                               ///< s
  double duration = 1.0;                            ///< s, >= 2 ramp
  double ramp = 0.2;                                ///< s
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< N
  int frame = 0;  ///< the robot frame it acts at (RobotModel index; 0: the tool)

  Eigen::Vector3d at(double t) const;
};

struct Environment {
  std::vector<ContactPlane> planes;
  std::vector<ContactBox> boxes;
  std::vector<Push> pushes;

  /// Throws InvalidArgument naming the item: non-unit normal, min > max, negative stiffness or
  /// damping, push durations shorter than two ramps, NaN anywhere.
  void validate() const;

  /// Contact force of the planes and boxes of `frame` on its origin at `position` moving with
  /// `velocity`.
  Eigen::Vector3d contact_force(int frame, const Eigen::Vector3d& position,
                                const Eigen::Vector3d& velocity) const;
  /// Sum of the scripted pushes on `frame` at time t.
  Eigen::Vector3d push_force(int frame, double t) const;
  /// The frames that planes, boxes and pushes act on, ascending, each once.
  std::vector<int> frames() const;
};

}  // namespace hitask
