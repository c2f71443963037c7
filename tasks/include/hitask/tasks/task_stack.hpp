// Copyright (c) hitask contributors. BSD-3-Clause.
// Task-stack files: a whole controller in YAML (reference: docs/task-stack.md). Loading has two
// steps, because the number of joints is known only once the robot is resolved (by another
// module):
//   1. read_task_stack_file(path) / parse_task_stack(text, name): syntax and field types, units
//      converted to SI, every value with its line -> TaskStackFile;
//   2. build_task_stack(file, robot_limits, registry, backends): sizes checked against the robot,
//      K and the joint limits built, tasks made by the registry -> TaskStack, whose `levels` go
//      straight into the Resolver.
// A priority level holds one task (a plain `tasks:` entry) or several (a `level:` entry).
// Every error is a FileError whose message starts with "file:line:column:" and names the field.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/resolver.hpp"
#include "hitask/core/robot_model.hpp"
#include "hitask/core/task.hpp"
#include "hitask/tasks/parameters.hpp"
#include "hitask/tasks/registry.hpp"

namespace hitask {

/// A value the file gave, with where it was written.
template <class T>
struct Located {
  T value{};
  SourceLocation location;  ///< line 0: not in the file (a documented default)
  bool given() const { return location.line > 0; }
};

/// Step 1's result: the file as written, checked for syntax and field types, in SI units.
struct TaskStackFile {
  std::string source;  ///< path or name used in messages

  /// `robot:` a built-in name ("lbr4", "iiwa14") or a URDF path (relative to the working
  /// directory), or a mapping with `name:` (built-in) or `urdf:` (a path relative to the file's
  /// folder; resolved here when the file is read from disk), and optionally `base:`, `tip:` and
  /// `frames:` (docs/task-stack.md, "Robot").
  Located<std::string> robot;
  bool robot_is_urdf = false;       ///< given as `robot.urdf`
  Located<std::string> robot_base;  ///< `robot.base`: the model's base link
  Located<std::string> robot_tip;   ///< `robot.tip`: the link that carries the tool frame
  /// `robot.frames`: name -> a link, or {link, xyz (m), rpy (rad) or rpy_deg}.
  struct Frame {
    Located<std::string> name;
    std::string link;
    Pose offset;
  };
  std::vector<Frame> robot_frames;
  Located<double> control_rate{500.0, {}};  ///< Hz; default 500
  /// K in Nm/rad: a number (K = k I), a list (diagonal) or a matrix; required.
  std::optional<ParameterValue> stiffness;

  /// One limit as written: the values in SI (degrees already converted), the key used
  /// (e.g. "velocity_deg") and whether it was in degrees.
  struct Limit {
    ParameterValue value;
    std::string key;
    bool degrees = false;
  };
  /// Joint limits. Each optional: a number for all joints or a per-joint list. Omitted ones come
  /// from the robot model.
  struct Limits {
    std::optional<Limit> position_min;  ///< rad
    std::optional<Limit> position_max;  ///< rad
    std::optional<Limit> velocity;      ///< rad/s, |qd_v| <= velocity
    std::optional<Limit> acceleration;  ///< rad/s^2, |qdd_v| <= acceleration
    std::optional<Limit> torque;        ///< Nm, |K (q_v - q)| <= torque
    /// `acceleration_step`: bound |qd_v - qd_v_prev| <= a_max T every cycle; default true.
    Located<bool> acceleration_step{true, {}};
  } limits;

  Located<double> rho{0.01, {}};  ///< regularization; default 0.01
  /// `freezing`: shifted_band | relax_violated (freezing_mode_names()).
  Located<FreezeMode> freezing{FreezeMode::shifted_band, {}};
  /// `split_blocks`: solve each level as its independent blocks (ResolverOptions::split_blocks);
  /// default false.
  Located<bool> split_blocks{false, {}};
  Located<std::string> backend{"active_set", {}};  ///< QP backend name
  /// Priority levels, first = highest; each holds at least one task, in the order written (the
  /// order of the level's stacked rows). A plain `tasks:` entry is a level of one task.
  std::vector<std::vector<TaskParameters>> levels;

  /// The reserved `simulation:` section, re-emitted as YAML text for the simulator to parse
  /// (this module does not interpret it). Empty when absent.
  Located<std::string> simulation;
};

/// Freezing modes accepted in files, in the order of hitask::FreezeMode.
std::span<const std::string_view> freezing_mode_names();

/// Reads and parses a file. Throws FileError (unreadable file, YAML syntax error with its line,
/// unknown top-level key, wrong field type, NaN, ...).
TaskStackFile read_task_stack_file(const std::string& path);
/// The same for text in memory; `source_name` is used in messages.
TaskStackFile parse_task_stack(std::string_view yaml_text, const std::string& source_name);

/// Step 2's result: everything a controller needs besides the robot model and the backend.
struct TaskStack {
  std::string robot;
  double control_rate = 0.0;  ///< Hz
  double period = 0.0;        ///< s, 1 / control_rate
  Eigen::MatrixXd stiffness;  ///< K, n x n SPD, Nm/rad
  JointLimits limits;         ///< the file's limits where given, the robot's elsewhere
  /// ResolverOptions::acceleration_step_bound (`limits.acceleration_step`).
  bool acceleration_step_bound = true;
  double rho = 0.0;
  FreezeMode freeze_mode = FreezeMode::shifted_band;
  bool split_blocks = false;  ///< ResolverOptions::split_blocks
  /// The QP backend's name (solvers/registry.hpp make_backend); the Resolver is given an instance.
  std::string backend;
  std::vector<std::unique_ptr<Task>> tasks;  ///< priority order, each prepare()d for n
  /// The file's priority levels over `tasks` (not owning; the tasks stay where they are when the
  /// stack is moved), ready for the Resolver. A level of one task is named after it, a level of
  /// several after their names joined by '+'.
  std::vector<TaskLevel> levels;
};

/// Sizes everything for the robot (n = robot_limits.size()) and builds the tasks. A file limit
/// looser than the robot's own limit is an error (the file may only tighten). If `known_backends`
/// is not empty, the backend name must be one of them (pass the names of hitask::backends() from
/// hitask/solvers/registry.hpp; this module depends only on core, so the check is the caller's
/// choice). Throws FileError.
TaskStack build_task_stack(const TaskStackFile& file, const JointLimits& robot_limits,
                           const TaskRegistry& registry,
                           std::span<const std::string_view> known_backends = {});
/// The same for a robot model: its limits, and its frames for the tasks' `frame:` fields (an
/// unknown frame is an error at the field).
TaskStack build_task_stack(const TaskStackFile& file, const RobotModel& robot,
                           const TaskRegistry& registry,
                           std::span<const std::string_view> known_backends = {});
/// Both at once; `robot` may be null.
TaskStack build_task_stack(const TaskStackFile& file, const JointLimits& robot_limits,
                           const RobotModel* robot, const TaskRegistry& registry,
                           std::span<const std::string_view> known_backends = {});

/// The resolver options the stack's file sets: period, rho, freeze_mode,
/// acceleration_step_bound and split_blocks; every other field keeps ResolverOptions' default.
ResolverOptions resolver_options(const TaskStack& stack);

}  // namespace hitask
