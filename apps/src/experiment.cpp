#include "experiment.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <sstream>

#include "hitask/core/error.hpp"
#include "hitask/core/impedance.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/robots/simulator.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"
#include "qp_recorder.hpp"
#include "run_report.hpp"
#include "setup_checks.hpp"
#include "simulation_section.hpp"
#include "stack_robot.hpp"

namespace hitask::app {

int RunLog::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name)
      return static_cast<int>(i);
  }
  throw InvalidArgument("run log has no column '" + name + "'");
}

std::vector<double> RunLog::series(const std::string& name) const {
  const auto c = static_cast<std::size_t>(column(name));
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& row : rows)
    out.push_back(row[c]);
  return out;
}

double RunLog::value(std::size_t row, const std::string& name) const {
  return rows.at(row)[static_cast<std::size_t>(column(name))];
}

std::string sigma_column(const LevelInfo& level, int row, std::string_view bound) {
  for (const LevelTaskInfo& task : level.tasks) {
    const int k = row - task.first_row;
    if (k < 0 || k >= task.rows)
      continue;
    const std::string& axis = task.axes[static_cast<std::size_t>(k)];
    std::string name =
        task.name + "." + (axis.starts_with("row ") ? "row" + std::to_string(k + 1) : axis);
    if (!bound.empty())
      name += "." + std::string(bound);
    return name;
  }
  throw InvalidArgument("level '" + level.name + "' has no row " + std::to_string(row + 1));
}

JointUnits joint_units(const RunLog& log, int joint) {
  return log.model != nullptr ? joint_units(*log.model, joint) : kAngularUnits;
}

std::string joint_units_label(const RunLog& log, const char* JointUnits::*quantity) {
  bool angular = false;
  bool linear = false;
  for (int j = 0; j < log.dof; ++j)
    (joint_units(log, j).linear ? linear : angular) = true;
  const std::string rad = kAngularUnits.*quantity;
  const std::string m = kLinearUnits.*quantity;
  if (angular && linear)
    return rad + " | " + m;
  return linear ? m : rad;
}

std::string row_units(const RunLog& log, const LevelTaskInfo& task, int row) {
  const std::string& axis = task.axes.at(static_cast<std::size_t>(row));
  const auto is = [&](std::initializer_list<const char*> names) {
    return std::any_of(names.begin(), names.end(), [&](const char* n) { return axis == n; });
  };
  const auto joint = [&]() -> int {
    const auto found = std::find(log.joint_names.begin(), log.joint_names.end(), axis);
    return found == log.joint_names.end() ? -1 : static_cast<int>(found - log.joint_names.begin());
  };
  if (task.type == "cartesian_pose" && is({"x", "y", "z"}))
    return "m";
  if (task.type == "cartesian_pose" && is({"rx", "ry", "rz"}))
    return "rad";
  if (task.type == "wrench" && is({"fx", "fy", "fz"}))
    return "N";
  if (task.type == "wrench" && is({"tx", "ty", "tz"}))
    return "Nm";
  if ((task.type == "joint_position" || task.type == "joint_torque") && joint() >= 0) {
    const JointUnits units = joint_units(log, joint());
    return task.type == "joint_position" ? units.position : units.effort;
  }
  return "task units";
}

std::string task_units(const RunLog& log, const LevelTaskInfo& task) {
  std::vector<std::string> units;
  for (int r = 0; r < task.rows; ++r) {
    std::string unit = row_units(log, task, r);
    if (std::find(units.begin(), units.end(), unit) == units.end())
      units.push_back(std::move(unit));
  }
  std::string out;
  for (const std::string& unit : units)
    out += (out.empty() ? "" : " | ") + unit;
  return out.empty() ? "task units" : out;
}

std::string row_legend(const RunLog& log, const LevelTaskInfo& task, int row) {
  const std::string& axis = task.axes.at(static_cast<std::size_t>(row));
  if (task_units(log, task).find(" | ") == std::string::npos)
    return axis;
  return axis + " [" + row_units(log, task, row) + "]";
}

namespace {

std::vector<std::string> make_columns(int n, const std::vector<LevelInfo>& levels) {
  std::vector<std::string> c{"t"};
  const auto joint_block = [&](const std::string& prefix) {
    for (int j = 1; j <= n; ++j)
      c.push_back(prefix + std::to_string(j));
  };
  joint_block("q_");
  joint_block("q_v_");
  joint_block("qd_v_");
  joint_block("tau_");
  joint_block("q_norm_");
  for (const char* axis : {"x", "y", "z"})
    c.push_back(std::string("p_") + axis);
  for (const char* axis : {"x", "y", "z"})
    c.push_back(std::string("p_v_") + axis);
  for (const char* k : {"fx", "fy", "fz", "tx", "ty", "tz"})
    c.push_back(std::string("h_") + k);
  for (const char* k : {"fx", "fy", "fz"})
    c.push_back(std::string("h_true_") + k);
  c.push_back("wrench_conditioning");
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const std::string level = std::to_string(l + 1);
    c.push_back("slack_norm_" + level);
    c.push_back("status_" + level);
    for (int k = 0; k < levels[l].rows; ++k) {
      c.push_back(sigma_column(levels[l], k));
      c.push_back(sigma_column(levels[l], k, "min"));
      c.push_back(sigma_column(levels[l], k, "max"));
    }
  }
  c.push_back("outcome");
  c.push_back("qp_us");
  c.push_back("cycle_us");
  // The top cause of each task's unmet error this cycle (docs/resolver.md) and its share.
  for (const LevelInfo& level : levels) {
    for (const LevelTaskInfo& task : level.tasks) {
      c.push_back(task.name + ".blocker");
      c.push_back(task.name + ".blocker_share");
    }
  }
  return c;
}

// The axis each row of a task selects: a unit row of the subspace names the component of the
// full task variable it picks.
std::vector<std::string> row_axes(const Task& task, const std::vector<std::string>& joint_names) {
  static const char* const kPose[] = {"x", "y", "z", "rx", "ry", "rz"};
  static const char* const kWrench[] = {"fx", "fy", "fz", "tx", "ty", "tz"};
  const Eigen::MatrixXd& S = task.subspace();
  const bool cartesian = S.cols() == 6 && task.type() == "cartesian_pose";
  const bool wrench = S.cols() == 6 && task.type() == "wrench";
  const bool joints = static_cast<int>(joint_names.size()) == S.cols() &&
                      (task.type() == "joint_position" || task.type() == "joint_torque");
  std::vector<std::string> axes;
  for (int r = 0; r < S.rows(); ++r) {
    Eigen::Index c = 0;
    const double peak = S.row(r).cwiseAbs().maxCoeff(&c);
    const bool unit = peak == 1.0 && S.row(r).cwiseAbs().sum() == 1.0 && S(r, c) > 0.0;
    if (unit && cartesian)
      axes.emplace_back(kPose[c]);
    else if (unit && wrench)
      axes.emplace_back(kWrench[c]);
    else if (unit && joints)
      axes.push_back(joint_names[static_cast<std::size_t>(c)]);
    else
      axes.push_back("row " + std::to_string(r + 1));
  }
  return axes;
}

// A level's stacked rows in the resolver's order: its tasks' rows one after the other.
LevelInfo level_info(const TaskLevel& level, const std::vector<std::string>& joint_names) {
  LevelInfo info;
  info.name = level.name;
  for (const Task* task : level.tasks) {
    LevelTaskInfo t{task->name(), std::string(task->type()), info.rows, task->rows(), {}, false};
    t.axes = row_axes(*task, joint_names);
    t.position_only = task->type() == "cartesian_pose" && task->subspace().cols() == 6 &&
                      task->subspace().rightCols(3).isZero(0.0);
    info.tasks.push_back(std::move(t));
    info.rows += task->rows();
  }
  info.sigma_min.resize(info.rows);
  info.sigma_max.resize(info.rows);
  for (std::size_t t = 0; t < level.tasks.size(); ++t) {
    const LevelTaskInfo& rows = info.tasks[t];
    info.sigma_min.segment(rows.first_row, rows.rows) = level.tasks[t]->sigma_min();
    info.sigma_max.segment(rows.first_row, rows.rows) = level.tasks[t]->sigma_max();
  }
  return info;
}

std::string format(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::vector<std::string_view> backend_names() {
  std::vector<std::string_view> names;
  for (const BackendInfo& info : backends())
    names.push_back(info.name);
  return names;
}

}  // namespace

void check_backend_choice(std::string_view option, std::string_view name) {
  std::string names;
  for (const BackendInfo& info : backends())
    names += (names.empty() ? "" : ", ") + std::string(info.name);
  const std::string prefix = std::string(option) + ": ";
  if (name.empty())
    throw InvalidArgument(prefix + "expected a backend name (one of: " + names + "), got ''");
  for (const BackendInfo& info : backends()) {
    if (info.name != name)
      continue;
    if (!info.available) {
      throw InvalidArgument(prefix + "backend '" + std::string(name) +
                            "' is not compiled into this build (build with -D" +
                            std::string(info.cmake_option) + "=ON)");
    }
    return;
  }
  throw InvalidArgument(prefix + "unknown backend '" + std::string(name) +
                        "', expected one of: " + names);
}

RunLog run_experiment(const std::string& stack_path, const RunOverrides& overrides,
                      const ProgressCallback& progress, const WarningCallback& warn) {
  // Overrides first: a bad command-line value is reported as the option's, not as the file's.
  if (overrides.solver)
    check_backend_choice("--solver", *overrides.solver);
  if (overrides.rho && !(std::isfinite(*overrides.rho) && *overrides.rho >= 0))
    throw InvalidArgument("--rho must be a finite number >= 0, got " + format(*overrides.rho));
  if (overrides.duration && !(std::isfinite(*overrides.duration) && *overrides.duration > 0)) {
    throw InvalidArgument("--duration must be a finite number > 0 s, got " +
                          format(*overrides.duration));
  }
  TaskStackFile file = read_task_stack_file(stack_path);
  if (overrides.solver)
    file.backend.value = *overrides.solver;
  if (overrides.rho)
    file.rho.value = *overrides.rho;

  KdlRobot robot = load_stack_robot(file);
  if (!robot.has_tool_frame()) {
    throw FileError(file.robot.location,
                    "robot: the run reports the tool frame and its contacts act on it, but this "
                    "robot has none (its tree branches below the base '" +
                        robot.base_link() + "'); name the tool's link with robot.tip");
  }
  refuse_degree_limits_on_prismatic_joints(file, robot);
  const std::vector<std::string_view> names = backend_names();
  const TaskRegistry builtins = TaskRegistry::with_builtins();
  const TaskRegistry& registry = overrides.registry != nullptr ? *overrides.registry : builtins;
  TaskStack stack = build_task_stack(file, robot, registry, names);
  robot.set_limits(stack.limits);
  const int n = robot.dof();

  SimulationSpec sim_spec = read_simulation_section(stack_path, robot);
  if (overrides.duration)
    sim_spec.duration = *overrides.duration;
  refuse_degrees_on_prismatic_joints(file, stack, robot, sim_spec);

  ResolverOptions options = resolver_options(stack);
  options.diagnose_conflicts = overrides.diagnose;
  options.validate();
  // Fewer than one cycle would run nothing and leave an empty summary and empty plots.
  if (sim_spec.duration < options.period) {
    const std::string what = format(sim_spec.duration) + " s is shorter than one control period (" +
                             format(options.period) + " s at control_rate " +
                             format(stack.control_rate) + " Hz)";
    if (overrides.duration)
      throw InvalidArgument("--duration " + what);
    throw FileError(sim_spec.duration_at, "simulation.duration: " + what);
  }

  // Every cycle is kept in memory (about 1 kB each): a bound far above any experiment that
  // turns an absurd duration into a clear error instead of a failed allocation.
  constexpr double kMaxCycles = 1e7;
  if (sim_spec.duration / options.period > kMaxCycles) {
    const std::string what =
        format(sim_spec.duration) + " s is " + format(sim_spec.duration / options.period) +
        " control cycles; at most 1e7 cycles (" + format(kMaxCycles * options.period / 3600.0) +
        " h at " + format(stack.control_rate) + " Hz) are supported";
    if (overrides.duration)
      throw InvalidArgument("--duration " + what);
    throw FileError(sim_spec.duration_at, "simulation.duration: " + what);
  }

  std::unique_ptr<QpBackend> backend = make_backend(stack.backend);
  RecordingBackend* recorder = nullptr;
  std::unique_ptr<QpJsonlWriter> writer;
  // The recorded rows' origins (for replay --explain) come from the resolver, made below.
  const Resolver* recorded_resolver = nullptr;
  if (overrides.record_qps) {
    writer = std::make_unique<QpJsonlWriter>(*overrides.record_qps);
    auto recording = std::make_unique<RecordingBackend>(
        std::move(backend), [w = writer.get(), &recorded_resolver, &robot](const RecordedQp& r) {
          if (recorded_resolver == nullptr) {
            w->write(r);
            return;
          }
          const LevelOrigins origins =
              level_origins(*recorded_resolver, r.level, robot.joint_names());
          w->write(r, &origins);
        });
    recorder = recording.get();
    backend = std::move(recording);
  }
  Resolver resolver(robot, stack.stiffness, stack.levels, std::move(backend), options);
  recorded_resolver = &resolver;

  ImpedanceSimulator sim(robot, stack.stiffness, sim_spec.environment, sim_spec.simulator);
  sim.reset(sim_spec.start_pose);

  RunLog log;
  log.stack_path = stack_path;
  log.robot = file.robot.value;
  log.solver = stack.backend;
  log.rho = options.rho;
  log.period = options.period;
  log.dof = n;
  log.joint_names = robot.joint_names();
  log.limits = stack.limits;
  log.model = std::make_shared<const KdlRobot>(robot);
  log.environment = sim_spec.environment;
  for (const TaskLevel& level : stack.levels)
    log.levels.push_back(level_info(level, log.joint_names));
  log.columns = make_columns(n, log.levels);
  log.acceleration_step_bound = options.acceleration_step_bound;
  log.acceleration_overrides.assign(static_cast<std::size_t>(n), 0);
  log.diagnosed = overrides.diagnose;
  for (std::size_t c = 0; c < log.columns.size(); ++c) {
    const std::string& name = log.columns[c];
    if (name.size() > 8 && name.compare(name.size() - 8, 8, ".blocker") == 0)
      log.label_columns.push_back(static_cast<int>(c));
  }
  ConflictLog conflicts(log.levels, log.joint_names);
  std::vector<int> top;
  std::vector<double> top_share;
  log.warnings = setup_warnings(file, stack, robot, sim_spec);
  if (warn) {
    for (const std::string& w : log.warnings)
      warn(w);
  }

  if (overrides.output_directory)
    prepare_output_directory(*overrides.output_directory);

  const long cycles = std::lround(sim_spec.duration / options.period);
  log.rows.reserve(static_cast<std::size_t>(cycles));
  Eigen::VectorXd q_v = sim_spec.start_pose;
  Eigen::VectorXd qd_prev = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd_v = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd tau(n);
  Pose tool, tool_v;
  std::vector<double> row(log.columns.size());

  for (long k = 0; k < cycles; ++k) {
    const Eigen::VectorXd q = sim.q();
    if (recorder != nullptr)
      recorder->begin_cycle(k);
    const ResolverReport& report = resolver.resolve(q, q_v, qd_prev, qd_v);
    joint_torque(stack.stiffness, q_v, q, tau);
    robot.forward_kinematics(q, tool);
    robot.forward_kinematics(q_v, tool_v);
    const Eigen::Vector3d f_env = sim.external_force();

    std::size_t c = 0;
    row[c++] = sim.time();
    for (const Eigen::VectorXd* v :
         std::initializer_list<const Eigen::VectorXd*>{&q, &q_v, &qd_v, &tau}) {
      for (int j = 0; j < n; ++j)
        row[c++] = (*v)(j);
    }
    for (int j = 0; j < n; ++j) {
      const double lo = stack.limits.position_min(j);
      const double hi = stack.limits.position_max(j);
      row[c++] = std::isfinite(hi - lo) ? 2.0 * (q(j) - lo) / (hi - lo) - 1.0 : std::nan("");
    }
    for (int a = 0; a < 3; ++a)
      row[c++] = tool.position(a);
    for (int a = 0; a < 3; ++a)
      row[c++] = tool_v.position(a);
    for (int a = 0; a < 6; ++a)
      row[c++] = resolver.wrench_estimator().wrench()(a);
    for (int a = 0; a < 3; ++a)
      row[c++] = -f_env(a);  // what the robot exerts on the world
    row[c++] = resolver.wrench_estimator().conditioning();
    for (int l = 0; l < resolver.level_count(); ++l) {
      const LevelReport& level = report.levels[static_cast<std::size_t>(l)];
      row[c++] = level.slack_norm;
      row[c++] = static_cast<double>(level.status);
      const auto sigma = resolver.sigma(l);
      const LevelInfo& info = log.levels[static_cast<std::size_t>(l)];
      for (int i = 0; i < info.rows; ++i) {
        row[c++] = i < sigma.size() ? sigma(i) : std::nan("");
        row[c++] = info.sigma_min(i);
        row[c++] = info.sigma_max(i);
      }
    }
    row[c++] = static_cast<double>(report.outcome);
    row[c++] = 1e-3 * static_cast<double>(report.qp_time_ns);
    row[c++] = 1e-3 * static_cast<double>(report.total_time_ns);
    if (log.diagnosed)
      conflicts.add_cycle(report, top, top_share);
    for (std::size_t t = 0; t < conflicts.tasks().size(); ++t) {
      const bool unmet = log.diagnosed && top[t] >= 0;
      row[c++] = unmet ? top[t] : std::nan("");
      row[c++] = unmet ? top_share[t] : std::nan("");
    }
    log.rows.push_back(row);
    log.cycle_ns.push_back(report.total_time_ns);
    log.qp_ns.push_back(report.qp_time_ns);
    if (report.outcome != ResolveOutcome::ok)
      ++log.failed_cycles;
    const std::vector<std::uint8_t>& flags = resolver.shaper().flags();
    for (int j = 0; j < n; ++j) {
      if (flags[static_cast<std::size_t>(j)] & joint_acceleration_relaxed)
        ++log.acceleration_overrides[static_cast<std::size_t>(j)];
    }

    q_v += options.period * qd_v;
    qd_prev = qd_v;
    sim.set_virtual_setpoint(q_v);
    sim.advance(options.period);
    if (progress && k % 50 == 0)
      progress(sim.time(), sim_spec.duration);
  }
  if (recorder != nullptr) {
    recorder->begin_cycle(cycles);  // writes a pending record while the resolver is whole
    recorded_resolver = nullptr;
  }
  if (progress)
    progress(sim_spec.duration, sim_spec.duration);
  log.conflicts = conflicts.tasks();
  log.share_bounds = conflicts.share_bounds();
  log.blocker_labels = conflicts.labels();
  return log;
}

}  // namespace hitask::app
