#include "simulation_section.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include "hitask/tasks/parameters.hpp"

namespace hitask::app {

namespace {

class SectionReader {
 public:
  explicit SectionReader(std::string file) : file_(std::move(file)) {}

  SourceLocation at(const YAML::Node& node) const {
    if (!node.IsDefined())
      return {file_, 0, 0};
    const YAML::Mark mark = node.Mark();
    return {file_, mark.line + 1, mark.column + 1};
  }

  /// parent[key], or an error at the parent naming the missing field.
  YAML::Node child(const YAML::Node& parent, const char* key, const std::string& field) const {
    const YAML::Node node = parent[key];
    if (!node.IsDefined())
      fail(parent, field, std::string("missing field '") + key + "'");
    return node;
  }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& field,
                         const std::string& message) const {
    throw FileError(at(node), "simulation." + field + ": " + message);
  }

  void require_map(const YAML::Node& node, const std::string& field,
                   const std::set<std::string>& allowed) const {
    if (!node.IsMap())
      fail(node, field, "expected a mapping");
    for (const auto& entry : node) {
      const std::string key = entry.first.as<std::string>();
      if (!allowed.contains(key)) {
        std::string names;
        for (const std::string& a : allowed)
          names += (names.empty() ? "" : ", ") + a;
        fail(entry.first, field.empty() ? key : field + "." + key,
             "unknown field; expected one of " + names);
      }
    }
  }

  double number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar())
      fail(node, field, "expected a number");
    double value = 0.0;
    if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
      fail(node, field, "expected a finite number, got '" + node.Scalar() + "'");
    }
    return value;
  }

  Eigen::VectorXd vector(const YAML::Node& node, const std::string& field, int size) const {
    if (!node.IsSequence() || static_cast<int>(node.size()) != size) {
      fail(node, field, "expected a list of " + std::to_string(size) + " numbers");
    }
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) {
      v(i) = number(node[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
    }
    return v;
  }

  ContactLaw law(const YAML::Node& node, const std::string& field) const {
    ContactLaw law;
    if (node["stiffness"])
      law.stiffness = number(node["stiffness"], field + ".stiffness");
    if (node["damping"])
      law.damping = number(node["damping"], field + ".damping");
    if (law.stiffness < 0)
      fail(node["stiffness"], field + ".stiffness", "expected >= 0 N/m");
    if (law.damping < 0)
      fail(node["damping"], field + ".damping", "expected >= 0 Ns/m");
    return law;
  }

 private:
  std::string file_;
};

SimulationSpec read_section(const std::string& path, int dof, const RobotModel* robot) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw FileError({path, 0, 0}, "cannot read the file");
  } catch (const YAML::ParserException& e) {
    throw FileError({path, e.mark.line + 1, e.mark.column + 1}, e.msg);
  }
  const SectionReader r(path);
  const YAML::Node section = root["simulation"];
  if (!section) {
    throw FileError({path, 0, 0},
                    "simulation: section missing; a run needs at least "
                    "simulation.start_pose_deg (or start_pose) and duration");
  }
  r.require_map(section, "",
                {"duration", "start_pose", "start_pose_deg", "physics_rate", "damping_ratio",
                 "planes", "boxes", "pushes"});

  SimulationSpec spec;
  spec.duration_at = r.at(section);
  if (section["duration"]) {
    spec.duration = r.number(section["duration"], "duration");
    spec.duration_at = r.at(section["duration"]);
  }
  if (!(spec.duration > 0))
    r.fail(section["duration"], "duration", "expected > 0 s");

  if (section["start_pose"] && section["start_pose_deg"]) {
    r.fail(section["start_pose_deg"], "start_pose_deg",
           "give start_pose (rad) or start_pose_deg, not both");
  }
  if (section["start_pose"]) {
    spec.start_pose = r.vector(section["start_pose"], "start_pose", dof);
  } else if (section["start_pose_deg"]) {
    spec.start_pose =
        r.vector(section["start_pose_deg"], "start_pose_deg", dof) * (std::numbers::pi / 180.0);
    spec.start_pose_degrees = true;
  } else {
    r.fail(section, "start_pose_deg", "missing: the joint positions at t = 0");
  }
  const YAML::Node pose = section[spec.start_pose_degrees ? "start_pose_deg" : "start_pose"];
  for (int i = 0; i < dof; ++i)
    spec.start_pose_at.push_back(r.at(pose[static_cast<std::size_t>(i)]));
  if (section["physics_rate"]) {
    spec.simulator.physics_rate = r.number(section["physics_rate"], "physics_rate");
    if (spec.simulator.physics_rate < 2000) {
      r.fail(section["physics_rate"], "physics_rate", "expected >= 2000 Hz");
    }
  }
  if (section["damping_ratio"]) {
    spec.simulator.damping_ratio = r.number(section["damping_ratio"], "damping_ratio");
    if (!(spec.simulator.damping_ratio > 0)) {
      r.fail(section["damping_ratio"], "damping_ratio", "expected > 0");
    }
  }

  // An item's `frame:`: a frame of the robot (default: the tool frame, 0).
  const auto frame_of = [&](const YAML::Node& item, const std::string& field) {
    const YAML::Node node = item["frame"];
    if (!node) {
      if (robot != nullptr && !robot->has_tool_frame()) {
        r.fail(item, field + ".frame",
               "missing: the robot has no tool frame (its tree branches), so each contact names "
               "its frame, one of: " +
                   robot->frame_list());
      }
      return 0;
    }
    if (!node.IsScalar())
      r.fail(node, field + ".frame", "expected a frame name");
    if (robot == nullptr)
      r.fail(node, field + ".frame", "frames need the robot model");
    const int f = robot->find_frame(node.Scalar());
    if (f < 0) {
      r.fail(node, field + ".frame",
             "unknown frame '" + node.Scalar() + "'; the robot's frames are: " +
                 robot->frame_list());
    }
    return f;
  };
  const auto list = [&](const char* key) {
    const YAML::Node node = section[key];
    if (node && !node.IsSequence())
      r.fail(node, key, "expected a list");
    return node;
  };
  if (const YAML::Node planes = list("planes")) {
    for (std::size_t i = 0; i < planes.size(); ++i) {
      const std::string field = "planes[" + std::to_string(i) + "]";
      const YAML::Node p = planes[i];
      r.require_map(p, field, {"point", "normal", "stiffness", "damping", "frame"});
      ContactPlane plane;
      plane.point = r.vector(r.child(p, "point", field), field + ".point", 3);
      const Eigen::VectorXd normal = r.vector(r.child(p, "normal", field), field + ".normal", 3);
      if (normal.norm() < 1e-12)
        r.fail(p["normal"], field + ".normal", "expected a non-zero vector");
      plane.normal = normal.normalized();
      plane.law = r.law(p, field);
      plane.frame = frame_of(p, field);
      spec.environment.planes.push_back(plane);
    }
  }
  if (const YAML::Node boxes = list("boxes")) {
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const std::string field = "boxes[" + std::to_string(i) + "]";
      const YAML::Node b = boxes[i];
      r.require_map(b, field, {"min", "max", "stiffness", "damping", "frame"});
      ContactBox box;
      box.min = r.vector(r.child(b, "min", field), field + ".min", 3);
      box.max = r.vector(r.child(b, "max", field), field + ".max", 3);
      if ((box.min.array() > box.max.array()).any()) {
        r.fail(b["max"], field + ".max", "expected max >= min on every axis");
      }
      box.law = r.law(b, field);
      box.frame = frame_of(b, field);
      spec.environment.boxes.push_back(box);
    }
  }
  if (const YAML::Node pushes = list("pushes")) {
    for (std::size_t i = 0; i < pushes.size(); ++i) {
      const std::string field = "pushes[" + std::to_string(i) + "]";
      const YAML::Node p = pushes[i];
      r.require_map(p, field, {"start", "duration", "ramp", "force", "frame"});
      Push push;
      push.start = r.number(r.child(p, "start", field), field + ".start");
      push.duration = r.number(r.child(p, "duration", field), field + ".duration");
      if (p["ramp"])
        push.ramp = r.number(p["ramp"], field + ".ramp");
      push.force = r.vector(r.child(p, "force", field), field + ".force", 3);
      if (push.ramp < 0 || push.duration < 2 * push.ramp) {
        r.fail(p, field, "expected ramp >= 0 and duration >= 2 ramp");
      }
      push.frame = frame_of(p, field);
      spec.environment.pushes.push_back(push);
    }
  }
  return spec;
}

}  // namespace

SimulationSpec read_simulation_section(const std::string& path, int dof) {
  return read_section(path, dof, nullptr);
}

SimulationSpec read_simulation_section(const std::string& path, const RobotModel& robot) {
  return read_section(path, robot.dof(), &robot);
}

}  // namespace hitask::app
