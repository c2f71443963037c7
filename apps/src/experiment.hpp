// One simulated run of a task stack: the resolver drives the simulated impedance-controlled arm
// at the control rate and every cycle is logged. Shared by `hitask run` and the scenario tests.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "conflict_log.hpp"
#include "hitask/core/robot_model.hpp"
#include "hitask/robots/environment.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/tasks/registry.hpp"
#include "joint_units.hpp"

namespace hitask::app {

/// Command-line choices that replace what the file says.
struct RunOverrides {
  std::optional<std::string> solver;
  std::optional<double> rho;
  std::optional<double> duration;  ///< s
  /// Write every level QP of every cycle to this JSON Lines file (docs/qp-recording.md).
  std::optional<std::string> record_qps;
  /// Attribute every unmet task's error to its blockers each cycle (ResolverOptions::
  /// diagnose_conflicts). On by default; its cost is part of the cycle's latency.
  bool diagnose = true;
  /// Where the run's files will go: created and checked for writing after setup, before the
  /// first cycle (prepare_output_directory), so that a bad --out fails before a long run.
  std::optional<std::string> output_directory;
  /// The task types the file may use; null: the built-in ones. A program that adds its own
  /// types (examples/dual_arm_carry) passes its registry; it must outlive the call.
  const TaskRegistry* registry = nullptr;
};

/// One task of a priority level and where its rows sit among the level's rows.
struct LevelTaskInfo {
  std::string name;
  std::string type;
  int first_row = 0;  ///< 0-based, within the level
  int rows = 0;
  /// Per row, the axis it selects when the subspace row is a unit vector (x, ry, fz, a joint's
  /// name), else "row k".
  std::vector<std::string> axes;
  /// A Cartesian pose task whose rows are all position rows (unit m, not m | rad).
  bool position_only = false;
};

/// What a run's summary needs to know about one priority level: its stacked rows and the tasks
/// they come from, in row order.
struct LevelInfo {
  std::string name;
  std::vector<LevelTaskInfo> tasks;
  int rows = 0;  ///< sum of the tasks' rows
  Eigen::VectorXd sigma_min;
  Eigen::VectorXd sigma_max;
};

/// The run.csv column of the level's row `row` (0-based, counted across the level's tasks):
/// "<task>.<axis>" (position.x, contact_force.fz, joint_centre.A4; a row that selects no single
/// axis is row<k>, k counted within the task), and with `bound` "min" or "max" the column of its
/// bound, "<task>.<axis>.min" (docs/experiments.md).
std::string sigma_column(const LevelInfo& level, int row, std::string_view bound = {});

/// Every cycle of a run, column-wise addressable. Columns are documented in docs/experiments.md.
struct RunLog {
  std::string stack_path;
  std::string robot;
  std::string solver;
  double rho = 0.0;
  double period = 0.0;
  int dof = 0;
  std::vector<std::string> joint_names;
  JointLimits limits;
  std::vector<LevelInfo> levels;
  /// The run's robot model (with the stack's limits) and environment, for drawing the run
  /// (view.html): link poses come from the model, not from the log.
  std::shared_ptr<const KdlRobot> model;
  Environment environment;

  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< one per cycle, values in column order
  std::vector<std::int64_t> cycle_ns;     ///< resolve() wall time per cycle
  std::vector<std::int64_t> qp_ns;        ///< QP part of resolve() per cycle
  int failed_cycles = 0;                  ///< cycles whose outcome was not ok
  /// Whether the shaping bounded |qd_v - qd_v_prev| <= a_max T (limits.acceleration_step).
  bool acceleration_step_bound = true;
  /// Per joint: cycles in which position or torque safety overrode the acceleration step bound
  /// (JointShapingFlag joint_acceleration_relaxed), so the step of qd_v could exceed a_max T.
  std::vector<int> acceleration_overrides;

  /// Whether the conflict attribution ran (RunOverrides::diagnose); per task (flattened
  /// priority order) what held it back, and the labels the `<task>.blocker` columns index.
  bool diagnosed = false;
  std::vector<TaskConflictLog> conflicts;
  ShareBounds share_bounds;
  std::vector<std::string> blocker_labels;
  /// Columns whose values are indices into blocker_labels (-1 or NaN: none).
  std::vector<int> label_columns;

  /// Setup warnings, each "file:line:column: message" (start pose outside the position limits,
  /// a joint target outside them, a Cartesian target beyond the arm's reach); the run went on.
  std::vector<std::string> warnings;

  int column(const std::string& name) const;  ///< throws InvalidArgument if unknown
  std::vector<double> series(const std::string& name) const;
  double value(std::size_t row, const std::string& name) const;
};

/// Joint `joint`'s units (joint_units.hpp), from the run's model (revolute where the log carries no
/// model).
JointUnits joint_units(const RunLog& log, int joint);
/// One quantity's unit over all joints: "rad/s" or "m/s", or "rad/s | m/s" where the kinds mix.
std::string joint_units_label(const RunLog& log, const char* JointUnits::*quantity);
/// The unit of row `row` (0-based) of a task: m or rad for a pose task's x..z and rx..rz, N or Nm
/// for a wrench task's fx..fz and tx..tz, the joint's own unit for a joint task's rows, "task
/// units" where the row selects no known axis.
std::string row_units(const RunLog& log, const LevelTaskInfo& task, int row);
/// The units of a task's rows, each once, in row order ("m | rad" for a full pose task).
std::string task_units(const RunLog& log, const LevelTaskInfo& task);
/// A row's legend entry: its axis, with its unit where the task's rows mix units ("x [m]").
std::string row_legend(const RunLog& log, const LevelTaskInfo& task, int row);

using ProgressCallback = std::function<void(double simulated_seconds, double total_seconds)>;
/// Sees each setup warning ("file:line:column: message") once setup is done, before the run.
using WarningCallback = std::function<void(const std::string& warning)>;

/// Throws InvalidArgument "<option>: unknown backend '<name>', expected one of: ..." unless `name`
/// is a backend of hitask::backends() that was compiled in (an empty name is an error too).
void check_backend_choice(std::string_view option, std::string_view name);

/// Loads the task-stack file (and its `simulation:` section), builds robot, tasks, backend and
/// simulator, and runs. Throws InvalidArgument/FileError on bad input, naming file and field (or
/// the override's command-line option): a duration shorter than one control period is an error.
RunLog run_experiment(const std::string& stack_path, const RunOverrides& overrides = {},
                      const ProgressCallback& progress = {}, const WarningCallback& warn = {});

}  // namespace hitask::app
