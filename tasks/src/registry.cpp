// Copyright (c) hitask contributors. BSD-3-Clause.
#include "hitask/tasks/registry.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <utility>

#include "hitask/core/error.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "hitask/tasks/rotation.hpp"

namespace hitask {

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) {
    if (!out.empty())
      out += ", ";
    out += n;
  }
  return out;
}

// reference_orientation: initial | a 3 x 3 rotation matrix; or reference_rpy / reference_rpy_deg
// [roll, pitch, yaw]; or reference_quaternion [w, x, y, z].
void read_reference(CartesianPoseTask& task, const TaskParameters& p) {
  const char* keys[] = {"reference_orientation", "reference_rpy", "reference_rpy_deg",
                        "reference_quaternion"};
  const char* given = nullptr;
  for (const char* k : keys) {
    if (!p.has(k))
      continue;
    if (given != nullptr)
      p.fail(k, std::string("give only one of '") + given + "' and '" + k + "'");
    given = k;
  }
  if (given == nullptr) {
    task.use_initial_orientation();
    return;
  }
  const Eigen::MatrixXd& S = task.subspace();
  if (S.rightCols<3>().cwiseAbs().maxCoeff() == 0.0) {
    p.fail(given, "a reference orientation is given but the subspace selects no orientation rows");
  }
  const std::string key = given;
  Eigen::Matrix3d R;
  if (key == "reference_orientation") {
    const ParameterValue& v = p.value(key);
    if (v.kind == ParameterValue::Kind::words) {
      const std::string w = p.word(key);
      if (w != "initial") {
        p.fail(key, "expected 'initial' or a 3 x 3 rotation matrix, got the word '" + w + "'");
      }
      task.use_initial_orientation();
      return;
    }
    R = p.matrix(key, 3, 3);
  } else if (key == "reference_quaternion") {
    const Eigen::VectorXd q = p.vector(key, 4);
    if (q.norm() < 1e-12)
      p.fail(key, "the quaternion [w, x, y, z] must not be zero");
    R = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
  } else {
    Eigen::VectorXd rpy = p.vector(key, 3);
    if (key == "reference_rpy_deg")
      rpy *= std::numbers::pi / 180.0;
    R = rotation_from_rpy(rpy(0), rpy(1), rpy(2));
  }
  try {
    task.set_reference_orientation(R);
  } catch (const InvalidArgument& e) {
    p.fail(key, e.what());
  }
}

// The robot's joint names, for `joints:` given by name (none without a robot).
std::span<const std::string> joint_names(const TaskSetup& setup) {
  if (setup.robot == nullptr)
    return {};
  return setup.robot->joint_names();
}

// The optional `frame:` of a Cartesian task, checked against the robot when there is one.
std::string read_frame(const TaskParameters& p, const TaskSetup& setup) {
  const std::string frame = p.has("frame") ? p.word("frame") : std::string();
  if (setup.robot == nullptr)
    return frame;
  if (frame.empty()) {
    if (!setup.robot->has_tool_frame()) {
      p.fail(
          "the robot has no tool frame (its tree branches and no robot.tip is given): give "
          "the task a 'frame', one of: " +
          setup.robot->frame_list());
    }
  } else if (setup.robot->find_frame(frame) < 0) {
    p.fail("frame",
           "unknown frame '" + frame + "'; the robot's frames are: " + setup.robot->frame_list());
  }
  return frame;
}

std::unique_ptr<Task> make_pose(const TaskParameters& p, const TaskSetup& setup) {
  auto task = std::make_unique<CartesianPoseTask>(p.name(), read_frame(p, setup));
  apply_common_parameters(*task, p, cartesian_axis_names());
  read_reference(*task, p);
  return task;
}

std::unique_ptr<Task> make_joint_position(const TaskParameters& p, const TaskSetup& setup) {
  auto task = std::make_unique<JointPositionTask>(p.name(), setup.dof);
  apply_common_parameters(*task, p, {}, /*allow_degrees=*/true, joint_names(setup));
  return task;
}

std::unique_ptr<Task> make_wrench(const TaskParameters& p, const TaskSetup& setup) {
  auto task = std::make_unique<WrenchTask>(p.name(), read_frame(p, setup));
  apply_common_parameters(*task, p, cartesian_axis_names());
  return task;
}

std::unique_ptr<Task> make_joint_torque(const TaskParameters& p, const TaskSetup& setup) {
  auto task = std::make_unique<JointTorqueTask>(p.name(), setup.dof);
  apply_common_parameters(*task, p, {}, /*allow_degrees=*/false, joint_names(setup));
  return task;
}

}  // namespace

TaskRegistry TaskRegistry::with_builtins() {
  TaskRegistry r;
  r.add(std::string(CartesianPoseTask::kType), make_pose,
        "position (m) and orientation error (rotation vector, rad) of a frame of the virtual robot "
        "(frame:, default the tool)");
  r.add(std::string(JointPositionTask::kType), make_joint_position,
        "virtual joint positions q_v (rad)");
  r.add(std::string(WrenchTask::kType), make_wrench,
        "static wrench at a frame h = (J_f^T)^+ K (q_v - q): force (N), torque (Nm) (frame:, "
        "default the tool)");
  r.add(std::string(JointTorqueTask::kType), make_joint_torque,
        "static joint torque K (q_v - q) (Nm)");
  return r;
}

void TaskRegistry::add(std::string type, TaskFactory factory, std::string description) {
  if (type.empty())
    throw InvalidArgument("task registry: the type name must not be empty");
  if (!factory)
    throw InvalidArgument("task registry: empty factory for type '" + type + "'");
  if (entries_.contains(type)) {
    throw InvalidArgument("task registry: type '" + type + "' is already registered");
  }
  entries_.emplace(std::move(type), Entry{std::move(factory), std::move(description)});
}

bool TaskRegistry::contains(std::string_view type) const {
  return entries_.find(type) != entries_.end();
}

std::vector<std::string> TaskRegistry::types() const {
  std::vector<std::string> out;
  for (const auto& [name, entry] : entries_)
    out.push_back(name);
  return out;
}

const std::string& TaskRegistry::description(std::string_view type) const {
  const auto it = entries_.find(type);
  if (it == entries_.end()) {
    throw InvalidArgument("task registry: unknown task type '" + std::string(type) + "'");
  }
  return it->second.description;
}

std::unique_ptr<Task> TaskRegistry::make(const TaskParameters& p, const TaskSetup& setup) const {
  const auto it = entries_.find(p.type());
  if (it == entries_.end()) {
    p.fail("unknown task type '" + p.type() + "', expected one of: " + join(types()));
  }
  std::unique_ptr<Task> task;
  try {
    task = it->second.factory(p, setup);
  } catch (const FileError&) {
    throw;  // already located
  } catch (const InvalidArgument& e) {
    p.fail(e.what());
  }
  if (!task)
    p.fail("the factory for type '" + p.type() + "' returned no task");
  const std::vector<std::string> unknown = p.unused();
  if (!unknown.empty()) {
    // 'level' next to 'type' is most likely a level entry written inside a task.
    const std::string hint =
        unknown.front() == "level"
            ? "; an entry with 'type' is one task: to put several tasks at one priority, list "
              "them under an entry of their own, '- level: [...]'"
            : "";
    p.fail(unknown.front(),
           "unknown field for task type '" + p.type() + "'" +
               (unknown.size() > 1
                    ? " (also unknown: " + join({unknown.begin() + 1, unknown.end()}) + ")"
                    : std::string()) +
               hint);
  }
  try {
    task->prepare(setup.dof);
  } catch (const InvalidArgument& e) {
    p.fail(e.what());
  }
  return task;
}

}  // namespace hitask
