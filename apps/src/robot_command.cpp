// `hitask robot info|fk`: inspect a built-in or URDF robot model.
#include <Eigen/Geometry>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli_options.hpp"
#include "commands.hpp"
#include "hitask/core/error.hpp"
#include "hitask/robots/kdl_robot.hpp"

namespace hitask::app {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct RobotArgs {
  std::string robot;
  std::string base_link;
  std::string tip_link;
  std::string frame;
  std::vector<double> tool_xyz;
  std::vector<double> tool_rpy;
  bool degrees = false;
  int precision = 6;
  const CLI::Option* tool_option = nullptr;
  const CLI::Option* rpy_option = nullptr;
};

void add_robot_options(CLI::App* cmd, RobotArgs& args) {
  std::string names;
  for (const std::string& n : builtin_robot_names())
    names += (names.empty() ? "" : ", ") + n;
  cmd->add_option("robot", args.robot, "Built-in robot name (" + names + ") or URDF file path")
      ->required();
  cmd->add_option("--base", args.base_link,
                  "Base link of the model: it holds every link below (default: the URDF root)");
  cmd->add_option("--tip", args.tip_link,
                  "Link of the tool frame (default: follow the tree while it does not branch; "
                  "where it branches there is no tool frame)");
  args.tool_option = cmd->add_option("--tool", args.tool_xyz,
                                     "Tool point in the tip link frame: X Y Z [m], finite")
                         ->expected(3);
  args.rpy_option = cmd->add_option("--tool-rpy", args.tool_rpy,
                                    "Tool axes relative to the tip link: roll pitch yaw about "
                                    "fixed x, y, z as in URDF [rad, or deg with --deg], finite")
                        ->expected(3);
  cmd->add_flag("--deg", args.degrees,
                "Angles on the command line (q, --tool-rpy) are in degrees instead of radians");
  cmd->add_option("--precision", args.precision, "Digits after the decimal point (default 6)")
      ->check(CLI::Range(0, 17));
}

KdlRobot load(const RobotArgs& args) {
  check_finite(*args.tool_option, args.tool_xyz);
  check_finite(*args.rpy_option, args.tool_rpy);
  ChainOptions options;
  options.base_link = args.base_link;
  options.tip_link = args.tip_link;
  if (!args.tool_xyz.empty()) {
    options.tool_offset.position =
        Eigen::Vector3d(args.tool_xyz[0], args.tool_xyz[1], args.tool_xyz[2]);
  }
  if (!args.tool_rpy.empty()) {
    const double s = args.degrees ? kDeg : 1.0;
    options.tool_offset.rotation =
        (Eigen::AngleAxisd(s * args.tool_rpy[2], Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(s * args.tool_rpy[1], Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(s * args.tool_rpy[0], Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
  }
  KdlRobot robot = load_robot(args.robot, options);
  for (const std::string& warning : robot.load_warnings())
    std::cerr << "hitask: warning: " << warning << "\n";
  return robot;
}

std::string number(double value, int precision) {
  if (std::isinf(value))
    return value > 0 ? "unlimited" : "-unlimited";
  // No "-0.000": values that round to zero print as zero.
  if (std::abs(value) < 0.5 * std::pow(10.0, -precision))
    value = 0.0;
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << value;
  return out.str();
}

const char* kind_name(JointKind kind) {
  switch (kind) {
    case JointKind::revolute:
      return "revolute";
    case JointKind::continuous:
      return "continuous";
    case JointKind::prismatic:
      return "prismatic";
  }
  return "?";
}

// "1-7, 9": joint numbers (1-based) as ranges.
std::string joint_ranges(const std::vector<int>& joints) {
  std::string out;
  for (std::size_t i = 0; i < joints.size();) {
    std::size_t k = i;
    while (k + 1 < joints.size() && joints[k + 1] == joints[k] + 1)
      ++k;
    out += (out.empty() ? "" : ", ") + std::to_string(joints[i] + 1);
    if (k > i)
      out += "-" + std::to_string(joints[k] + 1);
    i = k + 1;
  }
  return out.empty() ? "none" : out;
}

void describe_model(const KdlRobot& robot, int precision) {
  std::cout << "robot: " << robot.robot_name() << " (" << robot.source() << ")\n";
  std::cout << "model: base " << robot.base_link() << ", " << robot.dof() << " joints, "
            << (robot.is_chain() ? "one chain" : "a tree") << "\n";
  if (!robot.has_tool_frame()) {
    std::cout << "tool frame: none (the tree branches below the base; name a link with --tip, or "
                 "a frame with --frame)\n";
    return;
  }
  const Pose& tool = robot.tool_offset();
  if (!tool.position.isZero(0.0) || !tool.rotation.isIdentity(0.0)) {
    const Eigen::Vector3d rpy = tool.rotation.eulerAngles(2, 1, 0).reverse();
    std::cout << "tool frame: offset in " << robot.tip_link() << " frame: position [m] "
              << number(tool.position.x(), precision) << " " << number(tool.position.y(), precision)
              << " " << number(tool.position.z(), precision) << ", rpy [rad] "
              << number(rpy.x(), precision) << " " << number(rpy.y(), precision) << " "
              << number(rpy.z(), precision) << "\n";
  } else {
    std::cout << "tool frame: the " << robot.tip_link() << " frame (no offset)\n";
  }
}

// Columns as wide as their widest cell; the first `left` columns left-aligned.
void print_table(const std::vector<std::vector<std::string>>& rows, std::size_t left) {
  std::vector<std::size_t> width(rows.front().size(), 0);
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c)
      width[c] = std::max(width[c], row[c].size());
  }
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      const bool last = c + 1 == row.size();
      std::cout << (c == 0 ? "" : "  ") << (c < left ? std::left : std::right)
                << std::setw(last && c < left ? 0 : static_cast<int>(width[c])) << row[c];
    }
    std::cout << "\n";
  }
}

void print_info(const KdlRobot& robot, const RobotArgs& args) {
  const int p = args.precision;
  describe_model(robot, p);
  double mass = 0.0;
  for (const BodyInertial& body : robot.bodies())
    mass += body.mass;
  std::cout << "moving mass: " << number(mass, 3) << " kg (sum over the model's links)\n";
  const Eigen::Vector3d& g = robot.gravity_vector();
  std::cout << "gravity [m/s^2]: " << g.x() << " " << g.y() << " " << g.z() << "\n\n";

  std::cout << "Joint limits. Revolute joints: position in deg and rad, velocity in deg/s and "
               "rad/s,\nacceleration in rad/s^2, torque in Nm. Prismatic joints: m, m/s, m/s^2, "
               "N (SI columns only).\n";
  const std::vector<std::string> header{"#",           "joint",        "type",
                                        "min [deg]",   "max [deg]",    "min [rad|m]",
                                        "max [rad|m]", "vel [deg/s]",  "vel [rad/s|m/s]",
                                        "acc [SI]",    "torque [Nm|N]"};
  std::vector<std::vector<std::string>> rows{header};
  const JointLimits& l = robot.limits();
  for (int j = 0; j < robot.dof(); ++j) {
    const JointKind kind = robot.joint_kinds()[static_cast<std::size_t>(j)];
    const bool angular = kind != JointKind::prismatic;
    const auto deg = [&](double v) { return angular ? number(v / kDeg, 2) : std::string("-"); };
    rows.push_back({std::to_string(j + 1), robot.joint_names()[static_cast<std::size_t>(j)],
                    kind_name(kind), deg(l.position_min(j)), deg(l.position_max(j)),
                    number(l.position_min(j), p), number(l.position_max(j), p),
                    deg(l.velocity_max(j)), number(l.velocity_max(j), p),
                    number(l.acceleration_max(j), p), number(l.torque_max(j), 2)});
  }
  print_table(rows, 3);

  std::cout << "\nFrames (a task names one with frame:; its Jacobian is zero outside the joints "
               "on its path):\n";
  std::vector<std::vector<std::string>> frames{{"frame", "on link", "joints on its path"}};
  for (int f = robot.has_tool_frame() ? 0 : 1; f < robot.frame_count(); ++f)
    frames.push_back(
        {robot.frame_name(f), robot.frame_link(f), joint_ranges(robot.frame_joints(f))});
  print_table(frames, 3);
}

void print_fk(const KdlRobot& robot, const RobotArgs& args, const std::vector<double>& values) {
  Eigen::VectorXd q =
      Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  robot.check_configuration(q, "fk: q");
  if (args.degrees) {
    for (int j = 0; j < robot.dof(); ++j) {
      if (robot.joint_kinds()[static_cast<std::size_t>(j)] != JointKind::prismatic)
        q(j) *= kDeg;
    }
  }
  int frame = 0;
  if (!args.frame.empty()) {
    frame = robot.find_frame(args.frame);
    if (frame < 0) {
      throw InvalidArgument("--frame: unknown frame '" + args.frame +
                            "'; the robot's frames are: " + robot.frame_list());
    }
  } else if (!robot.has_tool_frame()) {
    throw InvalidArgument(
        "the robot has no tool frame (its tree branches below the base): give "
        "--frame (one of: " +
        robot.frame_list() + ") or --tip");
  }
  const int p = args.precision;
  describe_model(robot, p);
  bool prismatic = false;
  for (JointKind kind : robot.joint_kinds())
    prismatic = prismatic || kind == JointKind::prismatic;
  std::cout << "q [rad" << (prismatic ? "; m for prismatic joints" : "") << "]:";
  for (int j = 0; j < robot.dof(); ++j)
    std::cout << " " << number(q(j), p);
  std::cout << "\n";
  std::vector<Pose> poses(1);
  std::vector<Jacobian> jacobians(1, Jacobian::Zero(6, robot.dof()));
  robot.frames_pose_and_jacobian(q, {frame}, poses, jacobians);
  const Pose& pose = poses.front();
  std::cout << "frame: " << robot.frame_name(frame) << " (on link " << robot.frame_link(frame)
            << ", joints " << joint_ranges(robot.frame_joints(frame)) << ")\n";
  std::cout << "position [m], base axes:\n";
  for (int r = 0; r < 3; ++r)
    std::cout << "  " << std::setw(p + 4) << number(pose.position(r), p);
  std::cout << "\nrotation (columns: frame axes in base axes), one row per line:\n";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      std::cout << "  " << std::setw(p + 4) << number(pose.rotation(r, c), p);
    }
    std::cout << "\n";
  }
}

}  // namespace

void add_robot_command(CLI::App& app) {
  CLI::App* robot = app.add_subcommand("robot", "Inspect robot models (built-in or URDF)");
  robot->require_subcommand(1);

  auto info_args = std::make_shared<RobotArgs>();
  CLI::App* info = robot->add_subcommand("info", "Print the model's joints, limits and frames");
  add_robot_options(info, *info_args);
  info->callback([info_args] { print_info(load(*info_args), *info_args); });

  auto fk_args = std::make_shared<RobotArgs>();
  auto q = std::make_shared<std::vector<double>>();
  CLI::App* fk = robot->add_subcommand(
      "fk", "Print a frame's position and rotation at joint positions q (rad, or deg with --deg)");
  add_robot_options(fk, *fk_args);
  fk->add_option("q", *q, "Joint positions q1 ... qn (rad unless --deg; prismatic joints in m)")
      ->required();
  fk->add_option("--frame", fk_args->frame,
                 "The frame to report: a link or 'tool' (default: the tool frame)");
  fk->callback([fk_args, q] { print_fk(load(*fk_args), *fk_args, *q); });
}

}  // namespace hitask::app
