// What one resolver cycle did: per-level diagnostics and the overall outcome. Sized at setup;
// filling it never allocates. `summary()` builds a string and is for use off the real-time path.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/conflict_diagnosis.hpp"
#include "hitask/core/qp_status.hpp"

namespace hitask {

/// Diagnostics of one priority level's QP.
struct LevelReport {
  /// not_run if the cascade stopped above this level.
  QpStatus status = QpStatus::not_run;
  /// m_i: soft rows of this level (its tasks' rows after the subspace).
  int rows = 0;
  /// Rows of the level's QP: m_i soft rows + frozen rows of the levels above + torque rows.
  int qp_rows = 0;
  /// Euclidean norm of the optimal slack s* (the achieved task error in rate units).
  double slack_norm = 0.0;
  /// Number of active rows and bounds at the solution.
  int active_constraints = 0;
  /// Backend iterations.
  int iterations = 0;
  /// Wall time of the backend's solve() call, ns (std::chrono::steady_clock); 0 unless
  /// ResolverOptions::measure_time.
  std::int64_t solve_time_ns = 0;
  /// The warm start given to the backend: 0 none, 1 this level's previous cycle, 2 the level
  /// above in this cycle.
  std::uint8_t warm_start_source = 0;

  /// s*, size rows (a view into preallocated storage).
  Eigen::VectorBlock<const Eigen::VectorXd> slack() const { return slack_storage.head(rows); }
  Eigen::VectorXd slack_storage;
  /// One per task of the level, in order: why it is not met this cycle (unmet = false for met
  /// tasks, for levels not solved, and when ResolverOptions::diagnose_conflicts is off).
  std::vector<TaskConflict> conflicts;
};

enum class ResolveOutcome : std::uint8_t {
  /// Every level was solved (status is_usable).
  ok,
  /// A level below the top failed; qd_v is the solution of the last good level above it.
  level_failed,
  /// The top level failed; qd_v is the safe command (zero clamped into the shaped bounds).
  top_level_failed,
  /// q, q_v or qd_v_prev had a wrong size or a non-finite entry, or a task changed its row
  /// count beyond what setup allocated; qd_v is zero (or the safe command if it could be
  /// computed). Nothing was solved.
  invalid_input,
};

std::string_view to_string(ResolveOutcome outcome);

struct ResolverReport {
  ResolveOutcome outcome = ResolveOutcome::ok;
  /// Index (0 = highest priority) of the level that failed, -1 if none.
  int failed_level = -1;
  /// Index of the level whose solution is the command, -1 if none (safe command used).
  int command_level = -1;
  /// One entry per level, priority order.
  std::vector<LevelReport> levels;
  /// OR of the joint-limit shaping flags (JointShapingFlag) of this cycle.
  std::uint8_t shaping_flags = 0;
  /// Wall time of the whole cycle, ns; 0 unless ResolverOptions::measure_time.
  std::int64_t total_time_ns = 0;
  /// Sum of the levels' solve_time_ns.
  std::int64_t qp_time_ns = 0;

  /// Several lines, one per level. Allocates; not for the real-time path.
  std::string summary() const;
};

}  // namespace hitask
