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

const std::string& RobotModel::frame_name(int frame) const {
  static const std::string tool = "tool";
  (void)frame;
  return tool;
}

std::vector<int> RobotModel::frame_joints(int frame) const {
  (void)frame;
  std::vector<int> joints(static_cast<std::size_t>(dof()));
  for (int j = 0; j < dof(); ++j)
    joints[static_cast<std::size_t>(j)] = j;
  return joints;
}

void RobotModel::frames_pose_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                                          const std::vector<int>& frames, std::vector<Pose>& poses,
                                          std::vector<Jacobian>& jacobians) const {
  for (std::size_t i = 0; i < frames.size(); ++i)
    pose_and_jacobian(q, poses[i], jacobians[i]);
}

int RobotModel::find_frame(std::string_view name) const {
  for (int f = has_tool_frame() ? 0 : 1; f < frame_count(); ++f) {
    if (frame_name(f) == name)
      return f;
  }
  return -1;
}

std::string RobotModel::frame_list() const {
  std::string out;
  for (int f = has_tool_frame() ? 0 : 1; f < frame_count(); ++f)
    out += (out.empty() ? "" : ", ") + frame_name(f);
  return out;
}

}  // namespace hitask
