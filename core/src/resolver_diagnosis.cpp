// The resolver's side of the conflict attribution: it hands a solved level's rows, binding
// constraints and bound sources to the ConflictAnalyzer (conflict_diagnosis.hpp).
#include <algorithm>

#include "hitask/core/resolver.hpp"

namespace hitask {

void Resolver::setup_diagnosis() {
  int max_task_rows = 0;
  int max_level_rows = 0;
  int tasks = 0;
  for (std::size_t i = 0; i < levels_.size(); ++i)
    max_level_rows = std::max(max_level_rows, level_capacity_[i]);
  for (int rows : task_capacity_)
    max_task_rows = std::max(max_task_rows, rows);
  for (const TaskLevel& level : levels_)
    tasks += static_cast<int>(level.tasks.size());
  // Candidates: the joint bounds, every stacked row (own or frozen) and the torque rows. Groups
  // of one task: a joint limit per joint, a torque row per joint, every other task.
  const int torque_rows = shaper_.torque_row_count();
  analyzer_.setup(n_, max_task_rows, n_ + total_rows_ + torque_rows, 2 * n_ + tasks,
                  options_.conflict);
  normal_.setZero(n_);
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    report_.levels[i].conflicts.clear();
    for (std::size_t t = 0; t < levels_[i].tasks.size(); ++t)
      report_.levels[i].conflicts.push_back(analyzer_.make_conflict());
  }
}

std::vector<ConstraintOrigin> Resolver::row_origins(int level) const {
  const auto i = static_cast<std::size_t>(level);
  std::vector<ConstraintOrigin> origins;
  for (std::size_t t = 0; t < levels_[i].tasks.size(); ++t) {
    for (int r = 0; r < levels_[i].tasks[t]->rows(); ++r)
      origins.push_back({BlockerKind::same_level_task, level, static_cast<int>(t)});
  }
  // Frozen rows: the level above first, each level's tasks in order.
  for (int above = level - 1; above >= 0; --above) {
    const TaskLevel& from = levels_[static_cast<std::size_t>(above)];
    for (std::size_t t = 0; t < from.tasks.size(); ++t) {
      for (int r = 0; r < from.tasks[t]->rows(); ++r)
        origins.push_back({BlockerKind::higher_task, above, static_cast<int>(t)});
    }
  }
  for (int j = 0; j < shaper_.torque_row_count(); ++j)
    origins.push_back({BlockerKind::joint_torque, -1, j});
  return origins;
}

std::string_view Resolver::blocker_name(const Blocker& blocker) const {
  if (blocker.level < 0) {
    const std::vector<std::string>& joints = model_.joint_names();
    const auto j = static_cast<std::size_t>(blocker.index);
    return j < joints.size() ? std::string_view(joints[j]) : std::string_view();
  }
  return levels_.at(static_cast<std::size_t>(blocker.level))
      .tasks.at(static_cast<std::size_t>(blocker.index))
      ->name();
}

void Resolver::diagnose_level(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  const TaskLevel& current = levels_[i];
  const QpSolution& solution = solutions_[i];
  const auto slack = report_.levels[i].slack_storage.head(level_rows_[i]);
  analyzer_.begin_level(level, static_cast<int>(current.tasks.size()));

  int row = level_offset_[i];
  for (std::size_t t = 0; t < current.tasks.size(); ++t) {
    for (int r = 0; r < current.tasks[t]->rows(); ++r, ++row) {
      normal_ = A_.row(row).transpose();
      analyzer_.add_task_row(static_cast<int>(t), normal_, slack(row - level_offset_[i]));
    }
  }

  const auto y = solution.row_multipliers();
  int q = level_rows_[i];  // the first frozen row of the level's QP
  for (int above = level - 1; above >= 0; --above) {
    const TaskLevel& from = levels_[static_cast<std::size_t>(above)];
    int stacked = level_offset_[static_cast<std::size_t>(above)];
    for (std::size_t t = 0; t < from.tasks.size(); ++t) {
      const ConstraintOrigin origin{BlockerKind::higher_task, above, static_cast<int>(t)};
      for (int r = 0; r < from.tasks[t]->rows(); ++r, ++q, ++stacked) {
        const ActiveSide side = solution.active.row(q);
        if (side == ActiveSide::inactive)
          continue;
        normal_ = A_.row(stacked).transpose();
        analyzer_.add_hard_row(origin, normal_, side, y(q));
      }
    }
  }
  for (int j = 0; j < shaper_.torque_row_count(); ++j, ++q) {
    const ActiveSide side = solution.active.row(q);
    if (side == ActiveSide::inactive)
      continue;
    normal_ = shaper_.torque_matrix().row(j).transpose();
    analyzer_.add_hard_row({BlockerKind::joint_torque, -1, j}, normal_, side, y(q));
  }

  const auto z = solution.bound_multipliers();
  for (int j = 0; j < n_; ++j) {
    const ActiveSide side = solution.active.bound(j);
    if (side == ActiveSide::inactive)
      continue;
    // A box collapsed to a point is held on the side its multiplier pushes against.
    const bool upper = side == ActiveSide::upper || (side == ActiveSide::equality && z(j) > 0.0);
    const auto& sources = upper ? shaper_.upper_source() : shaper_.lower_source();
    analyzer_.add_joint_bound(j, side, z(j), sources[static_cast<std::size_t>(j)]);
  }
  analyzer_.finish(report_.levels[i].conflicts);
}

}  // namespace hitask
