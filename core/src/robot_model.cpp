#include "hitask/core/robot_model.hpp"

#include <cmath>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask {

JointLimits JointLimits::unlimited(int n) {
  JointLimits limits;
  limits.position_min = Eigen::VectorXd::Constant(n, -kInfinity);
  limits.position_max = Eigen::VectorXd::Constant(n, kInfinity);
  limits.velocity_max = Eigen::VectorXd::Constant(n, kInfinity);
  limits.acceleration_max = Eigen::VectorXd::Constant(n, kInfinity);
  limits.torque_max = Eigen::VectorXd::Constant(n, kInfinity);
  return limits;
}

void JointLimits::validate(int n, const std::string& what) const {
  const auto check_size = [&](const Eigen::VectorXd& v, const char* field) {
    if (v.size() != n) {
      throw InvalidArgument(what + ": " + field + " has " + std::to_string(v.size()) +
                            " entries, expected " + std::to_string(n));
    }
  };
  check_size(position_min, "position_min");
  check_size(position_max, "position_max");
  check_size(velocity_max, "velocity_max");
  check_size(acceleration_max, "acceleration_max");
  check_size(torque_max, "torque_max");
  for (int j = 0; j < n; ++j) {
    const std::string joint = " of joint " + std::to_string(j + 1);
    if (std::isnan(position_min(j)) || std::isnan(position_max(j))) {
      throw InvalidArgument(what + ": position limit" + joint + " is NaN");
    }
    if (position_min(j) > position_max(j)) {
      throw InvalidArgument(
          what + ": position_min" + joint + " (" + std::to_string(position_min(j)) +
          " rad) is greater than position_max (" + std::to_string(position_max(j)) + " rad)");
    }
    const auto check_positive = [&](double v, const char* field) {
      if (!(v > 0.0)) {
        throw InvalidArgument(what + ": " + field + joint +
                              " must be > 0 (use infinity for none), got " + std::to_string(v));
      }
    };
    check_positive(velocity_max(j), "velocity_max");
    check_positive(acceleration_max(j), "acceleration_max");
    check_positive(torque_max(j), "torque_max");
  }
}

}  // namespace hitask
