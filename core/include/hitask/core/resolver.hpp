// The hierarchy resolver: the paper's cascade of QPs (Section III-A to III-C) that turns a
// prioritized stack of tasks into the velocity command qd_v of the virtual set point.
//
// Level i (0 = highest priority) solves, over w = [qd_v; s], s in R^{m_i}:
//
//   min 1/2 rho |qd_v|^2 + 1/2 |s|^2
//   s.t. sd_min_i <= A_i qd_v - s <= sd_max_i          (its own soft rows)
//        frozen rows of the levels j < i               (hard)
//        qd_lo <= qd_v <= qd_hi  [, torque rows]      (hard: joint-limit shaping)
//
// Rows of a level's QP are its own soft rows, then the frozen rows of levels i-1, i-2, ..., 0,
// then the torque rows of a coupled stiffness; so the level above's rows map onto this level's
// rows after its own, which the warm start uses. See docs/resolver.md.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/active_set.hpp"
#include "hitask/core/conflict_diagnosis.hpp"
#include "hitask/core/frame_kinematics.hpp"
#include "hitask/core/impedance.hpp"
#include "hitask/core/joint_limit_shaping.hpp"
#include "hitask/core/level_backends.hpp"
#include "hitask/core/qp_backend.hpp"
#include "hitask/core/qp_options.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"
#include "hitask/core/resolver_report.hpp"
#include "hitask/core/robot_model.hpp"
#include "hitask/core/task.hpp"

namespace hitask {

/// How a solved level's rows constrain the levels below.
enum class FreezeMode : std::uint8_t {
  /// The paper's rule: sd_min + s* <= A qd_v <= sd_max + s* (the whole band shifts by s*).
  shifted_band,
  /// Relax only the violated side: sd_min + min(s*,0) <= A qd_v <= sd_max + max(s*,0). The
  /// level keeps the same achieved error and the levels below get more room.
  relax_violated_side,
};

/// Where a level's warm start comes from.
enum class WarmStartMode : std::uint8_t {
  /// Cold start every solve.
  none,
  /// This level's active set of the previous cycle (when the level's size is unchanged), else
  /// the level above's active set of this cycle mapped onto this level's frozen rows and joint
  /// bounds.
  previous_cycle_or_level_above,
};

struct ResolverOptions {
  /// Control period T, s. > 0 and finite. Default 2 ms (500 Hz).
  double period = 0.002;
  /// Regularization weight rho of |qd_v|^2 against |s|^2, >= 0 and finite. Default 0.01 (the
  /// paper's value). rho = 0 is allowed; the level QPs are then only positive semi-definite.
  double rho = 0.01;
  /// Default: the paper's shifted band.
  FreezeMode freeze_mode = FreezeMode::shifted_band;
  /// Bound |qd_v - qd_v_prev| <= a_max T as well (lowest-priority joint limit: position and
  /// torque safety win where they conflict, and the joint is flagged
  /// joint_acceleration_relaxed). Default on.
  bool acceleration_step_bound = true;
  /// Default: previous cycle, else the level above.
  WarmStartMode warm_start = WarmStartMode::previous_cycle_or_level_above;
  /// Read the clock for ResolverReport::total_time_ns and qp_time_ns and each level's
  /// solve_time_ns: two reads per level and two per cycle (tens of ns each on a virtual
  /// machine's clock, docs/benchmarks.md). Off, those times
  /// stay 0 and the cycle is otherwise the same. Default on.
  bool measure_time = true;
  /// Attribute every unmet task's error to what blocks it (conflict_diagnosis.hpp), each cycle,
  /// into report().levels[i].conflicts. Default off in the library; `hitask run` turns it on.
  bool diagnose_conflicts = false;
  /// The attribution's tolerances.
  ConflictSettings conflict;
  /// Damping lambda of the wrench estimator's pseudo-inverse, >= 0 (units of J's singular
  /// values). Default 1e-3.
  double wrench_damping = 1e-3;
  /// Solve each level's QP as its independent blocks (block_splitting.hpp): the arms of a
  /// workcell that share no task are solved one by one, at a cost that grows with their number
  /// instead of with the cube of the level's size. The answer is the same up to the solvers'
  /// tolerances. The first cycle allocates the blocks' solvers. Default off.
  bool split_blocks = false;
  /// Build a level's QP in the sparse form when its backend takes it (QpBackend::takes_sparse):
  /// its pattern comes from the tasks' declared structure (Task::jacobian_pattern) and is kept
  /// while their rows keep their count and subspace (docs/resolver.md, "Sparse levels"). Off:
  /// every level's QP is dense. Default on.
  bool sparse_levels = true;
  /// Options passed to the backend's setup().
  QpOptions qp;

  /// Throws InvalidArgument naming the first field that is out of range.
  void validate() const;
  /// The shaping options implied by these options.
  JointLimitShapingOptions shaping() const;
};

/// One priority level: one or more tasks whose rows are stacked (same priority).
struct TaskLevel {
  std::string name;
  std::vector<Task*> tasks;  ///< not owned; must outlive the resolver
};

/// The priority levels a Resolver solves, highest first: the levels themselves (several tasks
/// may share one), or a list of tasks, one per level, each level named after its task.
/// Converts implicitly from either, so a Resolver is built the same way from both.
struct TaskHierarchy {
  TaskHierarchy(std::vector<TaskLevel> levels);
  TaskHierarchy(std::span<Task* const> one_task_per_level);
  TaskHierarchy(const std::vector<Task*>& one_task_per_level)
      : TaskHierarchy(std::span<Task* const>(one_task_per_level)) {}
  TaskHierarchy(std::initializer_list<Task*> one_task_per_level)
      : TaskHierarchy(
            std::span<Task* const>(one_task_per_level.begin(), one_task_per_level.size())) {}

  std::vector<TaskLevel> levels;
};

/// Setup (constructor; allocates, throws InvalidArgument on misuse), then resolve() every cycle
/// (no allocation, no exception, no I/O). Not thread-safe; the robot model, tasks and backend
/// are used by this resolver only while it runs.
namespace detail {
class SparseLevels;
struct LevelLayout;
}  // namespace detail

class Resolver {
 public:
  /// `model`, the tasks and `backend` are not owned and must outlive the resolver. `stiffness`
  /// is K (n x n, SPD). The tasks are prepare()d for model.dof() and sized now: a task whose
  /// row count later exceeds its size at setup makes resolve() report invalid_input.
  Resolver(const RobotModel& model, const Eigen::MatrixXd& stiffness, TaskHierarchy hierarchy,
           QpBackend& backend, const ResolverOptions& options = {});
  /// As above, owning the backend (e.g. `make_backend("active_set")` from solvers/).
  Resolver(const RobotModel& model, const Eigen::MatrixXd& stiffness, TaskHierarchy hierarchy,
           std::unique_ptr<QpBackend> backend, const ResolverOptions& options = {});

  ~Resolver();
  Resolver(const Resolver&) = delete;
  Resolver& operator=(const Resolver&) = delete;

  /// One control cycle: from the physical position q, the set point q_v and the previous
  /// command qd_v_prev (all size n) computes qd_v (size n). Returns the report of this cycle
  /// (also report()). No allocation, no exception, no I/O.
  const ResolverReport& resolve(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& q_v,
                                const Eigen::Ref<const Eigen::VectorXd>& qd_v_prev,
                                Eigen::Ref<Eigen::VectorXd> qd_v) noexcept;

  /// Forgets the warm starts (e.g. after a jump of the state).
  void reset_warm_start() noexcept;

  const ResolverReport& report() const { return report_; }
  const ResolverOptions& options() const { return options_; }
  int dof() const { return n_; }
  int level_count() const { return static_cast<int>(levels_.size()); }
  const TaskLevel& level(int i) const { return levels_[static_cast<std::size_t>(i)]; }
  /// The joint-limit shaping of the last cycle (bounds, torque rows, flags).
  const JointLimitShaper& shaper() const { return shaper_; }
  const WrenchEstimator& wrench_estimator() const { return wrench_; }
  /// The named frames the tasks read, as evaluated in the last resolve().
  const FrameKinematics& frame_kinematics() const { return frames_; }
  /// The backend given at construction. It solves level 1; levels 2.. use fresh instances of
  /// it (QpBackend::fresh_instance) when it provides them, else it solves every level.
  QpBackend& backend() { return *backend_; }
  /// Where each row of level i's QP comes from this cycle: its own soft rows
  /// (same_level_task), the frozen rows of the levels above (higher_task, with level and task),
  /// the torque rows (joint_torque, index = joint). Allocates; for recordings and tools.
  std::vector<ConstraintOrigin> row_origins(int level) const;
  /// The blocking task's name, or the joint's name for a joint limit (no allocation).
  std::string_view blocker_name(const Blocker& blocker) const;
  /// The backend that solves level i.
  QpBackend& level_backend(int level) {
    return level_backends_.backend(static_cast<std::size_t>(level));
  }

  /// This cycle's stacked task quantities of level i (views, rows() of the level): A, the rate
  /// bounds, sigma and the frozen band the level imposed on the levels below.
  Eigen::Block<const Eigen::MatrixXd> task_matrix(int level) const;
  Eigen::VectorBlock<const Eigen::VectorXd> rate_lower(int level) const;
  Eigen::VectorBlock<const Eigen::VectorXd> rate_upper(int level) const;
  Eigen::VectorBlock<const Eigen::VectorXd> sigma(int level) const;
  Eigen::VectorBlock<const Eigen::VectorXd> frozen_lower(int level) const;
  Eigen::VectorBlock<const Eigen::VectorXd> frozen_upper(int level) const;
  /// The optimal w = [qd_v; s] of level i this cycle (valid if its status is usable). The
  /// slack vector is also in report().levels[i].slack().
  const QpSolution& level_solution(int level) const {
    return solutions_[static_cast<std::size_t>(level)];
  }

 private:
  // resolver.cpp: setup and the cycle's steps.
  void setup(const Eigen::MatrixXd& stiffness);
  void bind_task_frames();
  void clear_report() noexcept;
  bool fill_tasks() noexcept;
  // The primal tolerance in the solver's scaled units for a row of this squared norm:
  // tol * max(1, |a_r|).
  double scaled_margin(double squared_norm) const noexcept;
  // frozen_margin_ of the stacked rows r < used from their squared norms held there.
  void take_margins(int used) noexcept;
  // Solves level's QP (cold again if a warm start fails) into its solution and report; false if
  // the status is not usable.
  bool solve_level(int level, bool timed) noexcept;
  void write_safe_command(Eigen::Ref<Eigen::VectorXd> qd_v) noexcept;
  // level_builder.cpp: a level's QP in place, then its slack and frozen rows once solved.
  // False if a sparse level's pattern does not fit its QP (a bug: setup sized it).
  bool build_level(int level) noexcept;
  void write_dense_matrices(int level, const detail::LevelLayout& layout) noexcept;
  // Sparse levels: the patterns of this cycle's rows, and whether the rows keep to them (false,
  // with the failed level in the report, if a row has a nonzero off its task's pattern).
  bool follow_sparse_patterns() noexcept;
  detail::LevelLayout level_layout(int level) const noexcept;
  void store_slack(int level) noexcept;
  void freeze_level(int level) noexcept;
  // warm_start.cpp.
  void prepare_warm_start(int level) noexcept;
  // resolver_diagnosis.cpp.
  void setup_diagnosis();
  void diagnose_level(int level) noexcept;

  const RobotModel& model_;
  std::unique_ptr<QpBackend> owned_backend_;
  QpBackend* backend_ = nullptr;
  ResolverOptions options_;
  std::vector<TaskLevel> levels_;
  int n_ = 0;

  // Fixed after setup.
  Eigen::MatrixXd stiffness_;
  bool stiffness_diagonal_ = true;   // is_diagonal(stiffness_), taken at setup
  std::vector<int> level_capacity_;  // rows allocated per level
  std::vector<int> task_capacity_;   // rows allocated per task (flattened, priority order)
  std::vector<int> level_offset_;    // first row of each level in the stacked storage
  int total_rows_ = 0;

  // Per-cycle workspace.
  Eigen::VectorXd q_;
  Eigen::VectorXd q_v_;
  Pose tool_v_;
  Pose tool_;
  Jacobian jacobian_v_;
  Jacobian jacobian_;
  WrenchEstimator wrench_;
  FrameKinematics frames_;  // the named frames the tasks read
  JointLimitShaper shaper_;
  std::vector<int> level_rows_;  // rows of each level this cycle
  // Stacked task rows, lowest priority first so that the frozen rows of levels i-1..0 form one
  // contiguous block at the end.
  Eigen::MatrixXd A_;
  Eigen::VectorXd sd_min_;
  Eigen::VectorXd sd_max_;
  Eigen::VectorXd sigma_;
  Eigen::VectorXd frozen_min_;
  Eigen::VectorXd frozen_max_;
  Eigen::VectorXd achieved_;
  // How far a frozen row is widened beyond the achieved value: the primal tolerance in the
  // units the solver judges the row in, tol * max(1, |a_r|) (task rows of this cycle; the
  // torque rows' from setup).
  Eigen::VectorXd frozen_margin_;
  Eigen::VectorXd torque_margin_;
  Eigen::VectorXd torque_min_;  // torque rows' band of this cycle (widened like frozen rows)
  Eigen::VectorXd torque_max_;
  Eigen::VectorXd torque_product_;
  Eigen::VectorXd command_;  // the last good level's qd_v, clamped into the shaped box
  // One backend and one problem per level: a level's matrices keep their structure (H, the -I
  // of the slacks) from cycle to cycle, and a backend's caches belong to one level.
  LevelBackends level_backends_;
  std::vector<QpProblem> problems_;
  std::vector<int> structure_rows_;  // the row count each level's structure was written for
  // The sparse form's patterns, when a level's backend takes it (null otherwise).
  std::unique_ptr<detail::SparseLevels> sparse_;
  std::vector<QpSolution> solutions_;
  ActiveSet warm_;
  std::vector<std::uint8_t> has_previous_;
  ConflictAnalyzer analyzer_;
  Eigen::VectorXd normal_;  // one row of A or C, contiguous, for the analyzer
  ResolverReport report_;
};

}  // namespace hitask
