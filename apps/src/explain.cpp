#include "explain.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "conflict_log.hpp"
#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"
#include "hitask/solvers/registry.hpp"

namespace hitask::app {

namespace {

std::string at_line(const QpRecording& recording, const QpRecord& record) {
  return recording.source + ":" + std::to_string(record.line);
}

struct LevelSolve {
  QpSolution solution;
  QpStatus status = QpStatus::not_run;
};

LevelSolve solve(const QpProblem& problem, std::string_view backend_name) {
  std::unique_ptr<QpBackend> backend = make_backend(backend_name);
  backend->setup(problem.dims(), QpOptions{});
  LevelSolve out;
  out.solution.reserve(problem.dims());
  out.status = backend->solve(problem, out.solution, nullptr);
  return out;
}

// The slack of task `task` of the record's level: its rows' slack variables.
double task_slack_squared(const LevelOrigins& origins, int task, const Eigen::VectorXd& x) {
  double sum = 0.0;
  int own = 0;
  for (const ConstraintOrigin& o : origins.rows) {
    if (o.kind != BlockerKind::same_level_task)
      continue;
    if (o.index == task)
      sum += std::pow(x(origins.dof + own), 2);
    ++own;
  }
  return sum;
}

// Removes a blocker from a copy of the level QP: a task's rows become free, a joint bound on the
// blocker's side (both sides for a point) is dropped, a torque limit's rows and bound too.
void relax(QpProblem& problem, const LevelOrigins& origins, const Blocker& blocker) {
  const bool joint = blocker.level < 0;
  for (int q = 0; q < problem.rows(); ++q) {
    const ConstraintOrigin& o = origins.rows[static_cast<std::size_t>(q)];
    const bool task_row = !joint && o.level == blocker.level && o.index == blocker.index &&
                          o.kind != BlockerKind::joint_torque;
    const bool torque_row = joint && blocker.kind == BlockerKind::joint_torque &&
                            o.kind == BlockerKind::joint_torque && o.index == blocker.index;
    if (task_row || torque_row) {
      problem.lbC()(q) = -kInfinity;
      problem.ubC()(q) = kInfinity;
    }
  }
  if (joint) {
    const int j = blocker.index;
    if (blocker.side != ActiveSide::upper)
      problem.lb()(j) = -kInfinity;
    if (blocker.side != ActiveSide::lower)
      problem.ub()(j) = kInfinity;
  }
}

std::string cause_label(const Blocker& blocker, const LevelOrigins& origins) {
  if (blocker.level < 0) {
    const std::string& joint = origins.joints.at(static_cast<std::size_t>(blocker.index));
    const char* side = blocker.side == ActiveSide::upper   ? " (upper)"
                       : blocker.side == ActiveSide::lower ? " (lower)"
                                                           : "";
    return blocker_label(blocker, joint) + side;
  }
  const std::string& name = origins.tasks.at(static_cast<std::size_t>(blocker.level))
                                .at(static_cast<std::size_t>(blocker.index));
  return blocker_label(blocker, name) + " (level " + std::to_string(blocker.level + 1) + ")";
}

}  // namespace

std::vector<ExplainedTask> explain_cycle(const QpRecording& recording, long cycle,
                                         std::string_view backend,
                                         const ConflictSettings& settings) {
  std::vector<const QpRecord*> records;
  for (const QpRecord& r : recording.records) {
    if (r.cycle == cycle)
      records.push_back(&r);
  }
  if (records.empty()) {
    throw InvalidArgument("--explain: cycle " + std::to_string(cycle) + " is not in " +
                          recording.source + " (its cycles run from " +
                          std::to_string(recording.records.front().cycle) + " to " +
                          std::to_string(recording.records.back().cycle) + ")");
  }
  std::vector<ExplainedTask> out;
  for (const QpRecord* record : records) {
    if (!record->origins) {
      throw InvalidArgument(at_line(recording, *record) +
                            ": --explain needs the row origins of recording format 2 (fields "
                            "format, dof, row_origin, ...); record the run again with this "
                            "version's hitask run --record-qps");
    }
    const LevelOrigins& origins = *record->origins;
    const QpProblem& problem = record->problem;
    const int dof = origins.dof;
    if (problem.variables() - dof != origins.own_rows) {
      throw InvalidArgument(at_line(recording, *record) + ": level " +
                            std::to_string(record->level + 1) + " has " +
                            std::to_string(problem.variables() - dof) + " slack variables for " +
                            std::to_string(origins.own_rows) +
                            " own rows: it was recorded by a version that dropped equality "
                            "slacks in the resolver (equality_slacks), which --explain does not "
                            "take; record it again");
    }
    const LevelSolve base = solve(problem, backend);
    if (!is_usable(base.status)) {
      throw InvalidArgument(at_line(recording, *record) + ": level " +
                            std::to_string(record->level + 1) + " could not be re-solved with " +
                            std::string(backend) + " (" + std::string(to_string(base.status)) +
                            ")");
    }
    const int tasks =
        static_cast<int>(origins.tasks.at(static_cast<std::size_t>(record->level)).size());
    int total_tasks = 0;
    for (const auto& level : origins.tasks)
      total_tasks += static_cast<int>(level.size());
    ConflictAnalyzer analyzer;
    analyzer.setup(dof, origins.own_rows, dof + problem.rows(), 2 * dof + total_tasks, settings);
    analyzer.begin_level(record->level, tasks);
    const auto x = base.solution.x();
    const auto y = base.solution.row_multipliers();
    const auto z = base.solution.bound_multipliers();
    int own = 0;
    for (int q = 0; q < problem.rows(); ++q) {
      const ConstraintOrigin& o = origins.rows[static_cast<std::size_t>(q)];
      const Eigen::VectorXd normal = problem.C().row(q).head(dof).transpose();
      if (o.kind == BlockerKind::same_level_task) {
        analyzer.add_task_row(o.index, normal, x(dof + own++));
        continue;
      }
      const ActiveSide side = base.solution.active.row(q);
      if (side != ActiveSide::inactive)
        analyzer.add_hard_row(o, normal, side, y(q));
    }
    for (int j = 0; j < dof; ++j) {
      const ActiveSide side = base.solution.active.bound(j);
      if (side == ActiveSide::inactive)
        continue;
      const bool upper = side == ActiveSide::upper || (side == ActiveSide::equality && z(j) > 0);
      analyzer.add_joint_bound(
          j, side, z(j),
          (upper ? origins.upper_source : origins.lower_source)[static_cast<std::size_t>(j)]);
    }
    std::vector<TaskConflict> conflicts;
    for (int t = 0; t < tasks; ++t)
      conflicts.push_back(analyzer.make_conflict());
    analyzer.finish(conflicts);

    for (int t = 0; t < tasks; ++t) {
      const TaskConflict& conflict = conflicts[static_cast<std::size_t>(t)];
      if (!conflict.unmet)
        continue;
      ExplainedTask task;
      task.level = record->level;
      task.name =
          origins.tasks[static_cast<std::size_t>(record->level)][static_cast<std::size_t>(t)];
      task.slack_norm = conflict.slack_norm;
      const double s2 = conflict.slack_norm * conflict.slack_norm;
      const auto recovered_by = [&](const QpProblem& relaxed) {
        const LevelSolve what_if = solve(relaxed, backend);
        if (!is_usable(what_if.status))
          return std::nan("");
        const Eigen::VectorXd xr = what_if.solution.x();
        return 1.0 - task_slack_squared(origins, t, xr) / s2;
      };
      QpProblem all = problem;
      for (const Blocker& blocker : conflict.blockers()) {
        QpProblem relaxed = problem;
        relax(relaxed, origins, blocker);
        relax(all, origins, blocker);
        task.causes.push_back(
            {cause_label(blocker, origins), blocker.share, recovered_by(relaxed)});
      }
      task.causes.push_back({kUnreachableLabel, conflict.unreachable, std::nan("")});
      task.causes.push_back({kRegularizationLabel, conflict.regularization, std::nan("")});
      task.recovered_all = conflict.blockers().empty() ? std::nan("") : recovered_by(all);
      out.push_back(std::move(task));
    }
  }
  return out;
}

std::string explain_text(const std::vector<ExplainedTask>& tasks, long cycle,
                         const QpRecording& recording) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1);
  out << "cycle " << cycle << " of " << recording.source
      << ": why each unmet task misses its rate (share of |s|^2), and how much of it the level "
         "recovers with that cause removed (docs/resolver.md)\n";
  if (tasks.empty())
    out << "  every task met its rate in this cycle\n";
  for (const ExplainedTask& task : tasks) {
    out << "\n"
        << task.name << " (level " << task.level + 1 << "), |s| = " << std::setprecision(6)
        << task.slack_norm << std::setprecision(1) << "\n";
    out << "  " << std::left << std::setw(9) << "share" << std::setw(46) << "cause"
        << "recovered if removed\n";
    for (const ExplainedCause& cause : task.causes) {
      std::ostringstream share;
      share << std::fixed << std::setprecision(1) << 100.0 * cause.share << " %";
      std::ostringstream recovered;
      recovered << std::fixed << std::setprecision(1);
      if (std::isnan(cause.recovered))
        recovered << "-";
      else if (cause.recovered < 0.0)  // the level trades the task for a smaller |qd|
        recovered << "none: |s| grows x" << std::sqrt(1.0 - cause.recovered);
      else
        recovered << 100.0 * cause.recovered << " %";
      out << "  " << std::left << std::setw(9) << share.str() << std::setw(46) << cause.label
          << recovered.str() << "\n";
    }
    if (!std::isnan(task.recovered_all)) {
      out << "  " << std::setw(9) << "" << std::setw(46) << "all blockers removed"
          << 100.0 * task.recovered_all << " %\n";
    }
  }
  return out.str();
}

}  // namespace hitask::app
