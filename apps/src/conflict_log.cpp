#include "conflict_log.hpp"

#include <algorithm>
#include <cmath>

#include "experiment.hpp"

namespace hitask::app {

namespace {

const char* limit_word(BlockerKind kind) {
  switch (kind) {
    case BlockerKind::joint_position:
      return "position";
    case BlockerKind::joint_velocity:
      return "velocity";
    case BlockerKind::joint_acceleration:
      return "acceleration";
    case BlockerKind::joint_torque:
      return "torque";
    default:
      return "";
  }
}

bool is_joint(BlockerKind kind) {
  return kind != BlockerKind::higher_task && kind != BlockerKind::same_level_task;
}

}  // namespace

std::string blocker_label(const Blocker& blocker, const std::string& name) {
  if (is_joint(blocker.kind))
    return name + " " + limit_word(blocker.kind) + " limit";
  if (blocker.kind == BlockerKind::same_level_task)
    return name;
  switch (blocker.side) {
    case ActiveSide::upper:
      return name + " upper bound";
    case ActiveSide::lower:
      return name + " lower bound";
    default:
      return name;
  }
}

std::vector<BlockerTotal> TaskConflictLog::ranked() const {
  std::vector<BlockerTotal> out = blockers;
  std::stable_sort(out.begin(), out.end(), [](const BlockerTotal& a, const BlockerTotal& b) {
    return a.share_sum > b.share_sum;
  });
  return out;
}

ConflictLog::ConflictLog(const std::vector<LevelInfo>& levels,
                         const std::vector<std::string>& joint_names)
    : joint_names_(joint_names) {
  for (std::size_t l = 0; l < levels.size(); ++l) {
    task_names_.emplace_back();
    for (std::size_t t = 0; t < levels[l].tasks.size(); ++t) {
      task_names_.back().push_back(levels[l].tasks[t].name);
      TaskConflictLog task;
      task.level = static_cast<int>(l);
      task.task = static_cast<int>(t);
      task.name = levels[l].tasks[t].name;
      tasks_.push_back(std::move(task));
    }
  }
}

int ConflictLog::label_index(const std::string& label) {
  const auto found = std::find(labels_.begin(), labels_.end(), label);
  if (found != labels_.end())
    return static_cast<int>(found - labels_.begin());
  labels_.push_back(label);
  return static_cast<int>(labels_.size()) - 1;
}

std::string ConflictLog::name_of(const Blocker& blocker) const {
  const auto index = static_cast<std::size_t>(blocker.index);
  if (is_joint(blocker.kind))
    return index < joint_names_.size() ? joint_names_[index] : "joint " + std::to_string(index + 1);
  return task_names_.at(static_cast<std::size_t>(blocker.level)).at(index);
}

std::string ConflictLog::label_of(const Blocker& blocker) const {
  return blocker_label(blocker, name_of(blocker));
}

void ConflictLog::add_cycle(const ResolverReport& report, std::vector<int>& top,
                            std::vector<double>& top_share) {
  top.assign(tasks_.size(), -1);
  top_share.assign(tasks_.size(), 0.0);
  for (std::size_t f = 0; f < tasks_.size(); ++f) {
    TaskConflictLog& log = tasks_[f];
    const auto& conflicts = report.levels[static_cast<std::size_t>(log.level)].conflicts;
    if (static_cast<std::size_t>(log.task) >= conflicts.size())
      continue;
    const TaskConflict& conflict = conflicts[static_cast<std::size_t>(log.task)];
    if (!conflict.unmet)
      continue;
    ++log.unmet_cycles;
    ++bounds_.attributions;
    bounds_.worst_sum_error =
        std::max(bounds_.worst_sum_error, std::abs(conflict.total_share() - 1.0));
    for (double share : {conflict.unreachable, conflict.regularization}) {
      bounds_.smallest = std::min(bounds_.smallest, share);
      bounds_.largest = std::max(bounds_.largest, share);
    }
    for (const Blocker& blocker : conflict.blockers()) {
      bounds_.smallest = std::min(bounds_.smallest, blocker.share);
      bounds_.largest = std::max(bounds_.largest, blocker.share);
    }
    log.unreachable_sum += conflict.unreachable;
    log.regularization_sum += conflict.regularization;
    std::string best = kRegularizationLabel;
    double best_share = conflict.regularization;
    if (conflict.unreachable > best_share) {
      best = kUnreachableLabel;
      best_share = conflict.unreachable;
    }
    for (const Blocker& blocker : conflict.blockers()) {
      // One entry per label: a joint's limit on either side counts as one cause.
      const std::string label = label_of(blocker);
      auto found = std::find_if(log.blockers.begin(), log.blockers.end(),
                                [&](const BlockerTotal& b) { return b.label == label; });
      if (found == log.blockers.end()) {
        log.blockers.push_back(BlockerTotal{blocker.kind, blocker.level, blocker.index,
                                            blocker.side, name_of(blocker), label, 0.0});
        found = log.blockers.end() - 1;
      }
      found->share_sum += blocker.share;
      if (blocker.share > best_share) {
        best = found->label;
        best_share = blocker.share;
      }
    }
    top[f] = label_index(best);
    top_share[f] = best_share;
  }
}

}  // namespace hitask::app
