#include "setup_checks.hpp"

#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>

#include "hitask/core/numeric.hpp"
#include "hitask/core/task.hpp"
#include "joint_units.hpp"

namespace hitask::app {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// Values that equal a limit up to rounding (e.g. 120 deg against a 120 deg limit, both converted
// to rad) are inside it.
constexpr double kTolerance = 1e-9;

std::string format(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// The column a subspace row selects if it is a unit vector, else nullopt.
std::optional<int> unit_column(const Eigen::MatrixXd& S, int row) {
  Eigen::Index c = 0;
  const double peak = S.row(row).cwiseAbs().maxCoeff(&c);
  if (peak == 1.0 && S.row(row).cwiseAbs().sum() == 1.0 && S(row, c) > 0.0)
    return static_cast<int>(c);
  return std::nullopt;
}

// The bound key a task's bounds were given with (target, target_deg, min, ...), "" if none.
std::string bound_key(const TaskParameters& p) {
  for (const char* key : {"target", "target_deg", "min", "min_deg", "max", "max_deg"}) {
    if (p.has(key))
      return key;
  }
  return "";
}

std::string band_text(double lo, double hi, double scale, const std::string& unit) {
  std::ostringstream out;
  if (lo == hi)
    out << lo / scale << " " << unit;
  else
    out << "[" << lo / scale << ", " << hi / scale << "] " << unit;
  return out.str();
}

std::string at(const SourceLocation& where, const std::string& message) {
  return where.str() + ": " + message;
}

void check_start_pose(const SimulationSpec& sim, const JointLimits& limits, const KdlRobot& robot,
                      const std::string& file, std::vector<std::string>& out) {
  const std::vector<std::string>& joint_names = robot.joint_names();
  const double scale = sim.start_pose_degrees ? kDeg : 1.0;
  const std::string field = sim.start_pose_degrees ? "start_pose_deg" : "start_pose";
  for (int j = 0; j < sim.start_pose.size(); ++j) {
    const double q = sim.start_pose(j);
    const double lo = limits.position_min(j);
    const double hi = limits.position_max(j);
    if (q >= lo - kTolerance && q <= hi + kTolerance)
      continue;
    const auto i = static_cast<std::size_t>(j);
    const std::string unit = sim.start_pose_degrees ? "deg" : joint_units(robot, j).position;
    const SourceLocation where =
        i < sim.start_pose_at.size() ? sim.start_pose_at[i] : SourceLocation{file, 0, 0};
    out.push_back(at(where, "simulation." + field + ": joint " + std::to_string(j + 1) + " (" +
                                joint_names[i] + ") starts at " + format(q / scale) + " " + unit +
                                ", outside its position range " + band_text(lo, hi, scale, unit) +
                                "; the position limit does not hold at the start"));
  }
}

void check_joint_task(const TaskParameters& p, const Task& task, const JointLimits& limits,
                      const KdlRobot& robot, std::vector<std::string>& out) {
  const std::string key = bound_key(p);
  if (key.empty())
    return;
  const std::vector<std::string>& joint_names = robot.joint_names();
  const bool degrees = key.ends_with("_deg");
  const double scale = degrees ? kDeg : 1.0;
  std::string joints;
  for (int r = 0; r < task.rows(); ++r) {
    const std::optional<int> c = unit_column(task.subspace(), r);
    if (!c || *c >= limits.size())
      continue;
    const double lo = task.sigma_min()(r);
    const double hi = task.sigma_max()(r);
    const double q_min = limits.position_min(*c);
    const double q_max = limits.position_max(*c);
    if (hi >= q_min - kTolerance && lo <= q_max + kTolerance)
      continue;
    const std::string unit = degrees ? "deg" : joint_units(robot, *c).position;
    if (!joints.empty())
      joints += "; ";
    joints += "joint " + std::to_string(*c + 1) + " (" + joint_names[static_cast<std::size_t>(*c)] +
              "): " + band_text(lo, hi, scale, unit) + " is outside its position range " +
              band_text(q_min, q_max, scale, unit);
  }
  if (!joints.empty()) {
    out.push_back(at(p.value(key).location, p.describe() + ": field '" + key + "': " + joints +
                                                "; the position limit wins over the task"));
  }
}

void check_cartesian_task(const TaskParameters& p, const Task& task, double reach,
                          std::vector<std::string>& out) {
  const std::string key = bound_key(p);
  if (key.empty() || !std::isfinite(reach))
    return;
  static const char* const kAxes[] = {"x", "y", "z"};
  double distance2 = 0.0;
  std::string bands;
  for (int r = 0; r < task.rows(); ++r) {
    const std::optional<int> c = unit_column(task.subspace(), r);
    if (!c || *c > 2)
      continue;
    const double lo = task.sigma_min()(r);
    const double hi = task.sigma_max()(r);
    // The point of [lo, hi] nearest to the base on this axis.
    const double nearest = lo > 0.0 ? lo : (hi < 0.0 ? -hi : 0.0);
    distance2 += nearest * nearest;
    if (!bands.empty())
      bands += ", ";
    bands += kAxes[*c];
    bands += lo == hi ? " = " + format(lo) : " in [" + format(lo) + ", " + format(hi) + "]";
  }
  const double distance = std::sqrt(distance2);
  if (!(distance > reach))
    return;
  out.push_back(at(p.value(key).location,
                   p.describe() + ": field '" + key + "': the position " + bands +
                       " m lies at least " + format(distance) +
                       " m from the base, beyond the arm's reach (at most " + format(reach) +
                       " m, the sum of its link lengths); the task cannot be met"));
}

// "joint 2 (slide) is prismatic: its <what> is in m/s, not in degrees; give '<si_field>' in SI
// units (rad/s for revolute joints, m/s for prismatic ones)", for one of JointUnits' quantities.
std::string prismatic_message(const KdlRobot& robot, int joint, const std::string& what,
                              const char* JointUnits::*quantity, const std::string& si_field) {
  const std::string unit = kLinearUnits.*quantity;
  return "joint " + std::to_string(joint + 1) + " (" +
         robot.joint_names()[static_cast<std::size_t>(joint)] + ") is prismatic: its " + what +
         " is in " + unit + ", not in degrees; give '" + si_field + "' in SI units (" +
         kAngularUnits.*quantity + " for revolute joints, " + unit + " for prismatic ones)";
}

}  // namespace

double reach_bound(const KdlRobot& robot) {
  for (JointKind kind : robot.joint_kinds()) {
    if (kind == JointKind::prismatic)
      return kInfinity;
  }
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(robot.dof());
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  double reach = 0.0;
  Pose pose;
  for (int i = 0; i < static_cast<int>(robot.bodies().size()); ++i) {
    robot.body_pose(q, i, pose);
    reach += (pose.position - previous).norm();
    previous = pose.position;
  }
  robot.forward_kinematics(q, pose);
  return reach + (pose.position - previous).norm();
}

void refuse_degree_limits_on_prismatic_joints(const TaskStackFile& file, const KdlRobot& robot) {
  struct Quantity {
    const std::optional<TaskStackFile::Limit>* limit;
    const char* what;
    const char* JointUnits::*unit;
  };
  const TaskStackFile::Limits& L = file.limits;
  const Quantity quantities[] = {
      {&L.position_min, "position limit", &JointUnits::position},
      {&L.position_max, "position limit", &JointUnits::position},
      {&L.velocity, "velocity limit", &JointUnits::velocity},
      {&L.acceleration, "acceleration limit", &JointUnits::acceleration},
  };
  for (const Quantity& quantity : quantities) {
    const std::optional<TaskStackFile::Limit>& limit = *quantity.limit;
    if (!limit || !limit->degrees)
      continue;
    const int entries = static_cast<int>(limit->value.numbers.size());
    for (int j = 0; j < robot.dof(); ++j) {
      // A single number applies to every joint; a list gives one per joint.
      if (!joint_units(robot, j).linear || (entries > 1 && j >= entries))
        continue;
      const std::string si = limit->key.substr(0, limit->key.size() - 4);
      throw FileError(limit->value.location,
                      "field 'limits." + limit->key +
                          "': " + prismatic_message(robot, j, quantity.what, quantity.unit, si));
    }
  }
}

void refuse_degrees_on_prismatic_joints(const TaskStackFile& file, const TaskStack& stack,
                                        const KdlRobot& robot, const SimulationSpec& simulation) {
  if (simulation.start_pose_degrees) {
    for (int j = 0; j < simulation.start_pose.size(); ++j) {
      if (!joint_units(robot, j).linear)
        continue;
      const auto i = static_cast<std::size_t>(j);
      throw FileError(i < simulation.start_pose_at.size() ? simulation.start_pose_at[i]
                                                          : SourceLocation{file.source, 0, 0},
                      "field 'simulation.start_pose_deg': " +
                          prismatic_message(robot, j, "position", &JointUnits::position,
                                            "simulation.start_pose"));
    }
  }
  std::size_t k = 0;
  for (const std::vector<TaskParameters>& level : file.levels) {
    for (const TaskParameters& p : level) {
      if (k >= stack.tasks.size())
        return;
      const Task& task = *stack.tasks[k++];
      const std::string key = bound_key(p);
      if (task.type() != "joint_position" || !key.ends_with("_deg"))
        continue;
      for (int r = 0; r < task.rows(); ++r) {
        const std::optional<int> c = unit_column(task.subspace(), r);
        if (!c || *c >= robot.dof() || !joint_units(robot, *c).linear)
          continue;
        const std::string si = key.substr(0, key.size() - 4);
        throw FileError(p.value(key).location,
                        p.describe() + ": field '" + key +
                            "': " + prismatic_message(robot, *c, si, &JointUnits::position, si));
      }
    }
  }
}

std::vector<std::string> setup_warnings(const TaskStackFile& file, const TaskStack& stack,
                                        const KdlRobot& robot, const SimulationSpec& simulation) {
  std::vector<std::string> out = robot.load_warnings();
  check_start_pose(simulation, stack.limits, robot, file.source, out);
  const double reach = reach_bound(robot);
  std::size_t k = 0;
  for (const std::vector<TaskParameters>& level : file.levels) {
    for (const TaskParameters& p : level) {
      if (k >= stack.tasks.size())
        return out;
      const Task& task = *stack.tasks[k++];
      if (task.type() == "joint_position")
        check_joint_task(p, task, stack.limits, robot, out);
      else if (task.type() == "cartesian_pose")
        check_cartesian_task(p, task, reach, out);
    }
  }
  return out;
}

}  // namespace hitask::app
