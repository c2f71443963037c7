// Copyright (c) hitask contributors. BSD-3-Clause.
// Fuzz target: bytes -> parse_task_stack -> build_task_stack for the LBR IV's joint limits.
// Properties: the loader either succeeds or throws FileError (the documented error type, which
// names file:line:column); any other exception, a crash or a hang is a finding. A stack that
// loads is usable by a controller: period and rho finite and positive (rho >= 0), K n x n
// symmetric positive definite and finite, limits valid and no looser than the robot's, and every
// task prepared for n with finite gains and non-NaN bounds, the levels partitioning the tasks.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_check.hpp"
#include "hitask/core/error.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"

namespace hitask::fuzz {

namespace {

struct Fixture {
  JointLimits limits;
  TaskRegistry registry = TaskRegistry::with_builtins();
  std::vector<std::string_view> backends;

  Fixture() : limits(KdlRobot::builtin("lbr4").limits()) {
    for (const BackendInfo& info : hitask::backends())
      backends.push_back(info.name);
  }
};

// The levels partition the tasks in priority order, none empty: what the Resolver relies on.
void check_levels(const TaskStack& s) {
  check(!s.levels.empty(), "a loaded stack has no levels");
  std::size_t next = 0;
  for (const TaskLevel& level : s.levels) {
    check(!level.tasks.empty(), "a loaded stack has an empty level");
    for (const Task* task : level.tasks) {
      check(next < s.tasks.size() && task == s.tasks[next].get(),
            "the levels do not list the tasks in priority order");
      ++next;
    }
  }
  check(next == s.tasks.size(), "a task belongs to no level");
}

void check_stack(const TaskStack& s, const JointLimits& robot) {
  const int n = robot.size();
  check(std::isfinite(s.period) && s.period > 0.0, "period not finite and positive");
  check(std::isfinite(s.control_rate) && s.control_rate > 0.0, "control rate not positive");
  check(std::isfinite(s.rho) && s.rho >= 0.0, "rho not finite and >= 0");
  check(s.stiffness.rows() == n && s.stiffness.cols() == n, "K has the wrong size");
  check(s.stiffness.allFinite(), "K not finite");
  check((s.stiffness - s.stiffness.transpose()).cwiseAbs().maxCoeff() <=
            1e-9 * (1.0 + s.stiffness.cwiseAbs().maxCoeff()),
        "K not symmetric");
  check(Eigen::LLT<Eigen::MatrixXd>(s.stiffness).info() == Eigen::Success,
        "K not positive definite");
  try {
    s.limits.validate(n, "fuzz");
  } catch (const InvalidArgument& e) {
    check(false, std::string("a loaded stack has invalid limits: ") + e.what());
  }
  for (int j = 0; j < n; ++j) {
    check(s.limits.position_min(j) >= robot.position_min(j) &&
              s.limits.position_max(j) <= robot.position_max(j) &&
              s.limits.velocity_max(j) <= robot.velocity_max(j) &&
              s.limits.acceleration_max(j) <= robot.acceleration_max(j) &&
              s.limits.torque_max(j) <= robot.torque_max(j),
          "a loaded stack loosened a robot limit");
  }
  check_levels(s);
  for (const auto& task : s.tasks) {
    check(task != nullptr, "null task");
    check(task->dof() == n, "task not prepared for n");
    check(task->rows() >= 1, "task without rows");
    check(task->gain().size() == task->rows() && task->gain().allFinite() &&
              (task->gain().array() > 0.0).all(),
          "task gain not finite and positive");
    check(task->sigma_min().size() == task->rows() && task->sigma_max().size() == task->rows(),
          "task bounds have the wrong size");
    for (int i = 0; i < task->rows(); ++i) {
      const double lo = task->sigma_min()(i);
      const double hi = task->sigma_max()(i);
      check(!std::isnan(lo) && !std::isnan(hi) && lo <= hi &&
                lo != std::numeric_limits<double>::infinity() &&
                hi != -std::numeric_limits<double>::infinity(),
            "task bounds NaN, crossed or empty");
    }
  }
}

}  // namespace

int task_stack_one_input(const std::uint8_t* data, std::size_t size) {
  if (size > 16384)
    return 0;  // YAML cost grows with size; the interesting structure fits in 16 KiB
  static const Fixture fixture;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const TaskStackFile file = parse_task_stack(text, "fuzz.yaml");
    const TaskStack stack =
        build_task_stack(file, fixture.limits, fixture.registry, fixture.backends);
    check_stack(stack, fixture.limits);
  } catch (const FileError& e) {
    const std::string what = e.what();
    check(what.rfind("fuzz.yaml:", 0) == 0, "FileError without file:line:column: " + what);
  } catch (const PropertyViolation&) {
    throw;
  } catch (const std::exception& e) {
    check(false, std::string("undocumented exception from the loader: ") + e.what());
  }
  return 0;
}

}  // namespace hitask::fuzz
