// The conflict attribution over a run: per task, what held it back in the cycles it was unmet
// (the resolver's LevelReport::conflicts, aggregated), and the per-cycle top blocker for the CSV.
#pragma once

#include <string>
#include <vector>

#include "hitask/core/conflict_diagnosis.hpp"
#include "hitask/core/resolver_report.hpp"

namespace hitask::app {

struct LevelInfo;

/// One cause, summed over the cycles in which the task was unmet.
struct BlockerTotal {
  BlockerKind kind = BlockerKind::higher_task;
  int level = -1;  ///< 0-based level of a blocking task; -1 for a joint limit
  int index = -1;  ///< task within its level, or joint
  ActiveSide side = ActiveSide::inactive;  ///< as first seen (a joint's two sides are one cause)
  std::string name;                        ///< the blocking task's name or the joint's name
  std::string label;  ///< e.g. "contact_force upper bound", "A1 velocity limit"
  double share_sum = 0.0;
};

/// One task's attribution over a run. Mean shares are sums / unmet_cycles.
struct TaskConflictLog {
  int level = 0;  ///< 0-based
  int task = 0;   ///< within the level
  std::string name;
  int unmet_cycles = 0;
  double unreachable_sum = 0.0;
  double regularization_sum = 0.0;
  std::vector<BlockerTotal> blockers;  ///< in order of first appearance

  /// The blockers by mean share, largest first (unreachable and regularization not included).
  std::vector<BlockerTotal> ranked() const;
};

/// Labels of causes that are not constraints.
inline constexpr const char* kUnreachableLabel = "unreachable direction";
inline constexpr const char* kRegularizationLabel = "regularization rho";

/// The invariants of the attribution over a run (checked by the tests).
struct ShareBounds {
  double worst_sum_error = 0.0;
  double smallest = 0.0;
  double largest = 0.0;
  long attributions = 0;  ///< unmet task-cycles
};

/// Aggregates the attribution of every cycle and gives each cycle's top cause per task.
class ConflictLog {
 public:
  ConflictLog(const std::vector<LevelInfo>& levels, const std::vector<std::string>& joint_names);

  /// Adds one cycle. For task t (flattened priority order) top[t] is the index of its largest
  /// cause this cycle in labels() (-1 if met) and top_share[t] that cause's share.
  void add_cycle(const ResolverReport& report, std::vector<int>& top,
                 std::vector<double>& top_share);

  const std::vector<TaskConflictLog>& tasks() const { return tasks_; }
  /// Over every unmet task of every cycle so far: the largest |sum of shares - 1| and the
  /// smallest and largest single share (unreachable and regularization included).
  const ShareBounds& share_bounds() const { return bounds_; }
  /// Every cause label seen so far (the CSV writes these for the top-cause index).
  const std::vector<std::string>& labels() const { return labels_; }

 private:
  int label_index(const std::string& label);
  std::string label_of(const Blocker& blocker) const;
  std::string name_of(const Blocker& blocker) const;

  std::vector<std::vector<std::string>> task_names_;  // per level
  std::vector<std::string> joint_names_;
  std::vector<TaskConflictLog> tasks_;
  std::vector<std::string> labels_;
  ShareBounds bounds_;
};

/// A higher task: "<task> upper bound" / "<task> lower bound" (its name alone for a band held on
/// both sides); a task of the same level: its name; a joint: "A1 velocity limit".
std::string blocker_label(const Blocker& blocker, const std::string& name);

}  // namespace hitask::app
