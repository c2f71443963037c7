// The SI units of a joint's quantities, which follow its kind: one table for every place that
// names them (summary, plots, view page, setup checks and errors).
#pragma once

#include "hitask/robots/kdl_robot.hpp"

namespace hitask::app {

/// A joint's position, velocity, acceleration and effort units: rad, rad/s, rad/s^2 and Nm for
/// revolute and continuous joints; m, m/s, m/s^2 and N for prismatic ones.
struct JointUnits {
  bool linear = false;
  const char* position = "rad";
  const char* velocity = "rad/s";
  const char* acceleration = "rad/s^2";
  const char* effort = "Nm";
};

inline constexpr JointUnits kAngularUnits{};
inline constexpr JointUnits kLinearUnits{true, "m", "m/s", "m/s^2", "N"};

/// The units of `robot`'s joint `joint` (0-based).
inline JointUnits joint_units(const KdlRobot& robot, int joint) {
  return robot.joint_kinds()[static_cast<std::size_t>(joint)] == JointKind::prismatic
             ? kLinearUnits
             : kAngularUnits;
}

}  // namespace hitask::app
