// The resolver's level QPs in the sparse form, for a backend that takes it
// (QpBackend::takes_sparse): the pattern of every level from the tasks' declared structure
// (Task::jacobian_pattern), rebuilt only when a task's rows change, and the values gathered from
// the stacked task rows each cycle (docs/resolver.md, "Sparse levels").
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "hitask/core/qp_problem.hpp"
#include "hitask/core/task.hpp"

namespace hitask {

struct TaskLevel;

namespace detail {

/// What a level's QP is made of this cycle: its m task rows, the frozen rows of the levels
/// above, then the torque rows; columns qd_v (n), then the slacks.
struct LevelLayout {
  int rows = 0;         // m
  int offset = 0;       // the level's first stacked row
  int frozen = 0;       // frozen rows after its own in the QP (stacked rows offset + m ..)
  int torque_rows = 0;  // after the frozen ones
};

class SparseLevels {
 public:
  /// Allocates for the stack: each task's full pattern, the levels' patterns at their largest.
  /// `torque`: the torque rows' matrix (n x n), or empty for none. Throws what the tasks throw.
  void setup(const std::vector<TaskLevel>& levels, const TaskStructureContext& context, int dof,
             std::span<const int> level_capacity, const Eigen::MatrixXd& torque, double rho);
  /// The capacity level i's QP needs in the sparse form.
  SparseCapacity capacity(int level) const;

  /// Re-derives the rows' patterns if a task changed its row count or its subspace since the
  /// last call (`offsets`: each level's first stacked row this cycle). No allocation.
  void refresh(const std::vector<TaskLevel>& levels, std::span<const int> offsets) noexcept;
  /// The first of the stacked rows [0, used) of A with a nonzero where its task's pattern has
  /// none, or -1. No allocation.
  int first_row_off_pattern(const Eigen::MatrixXd& A, int used) const noexcept;
  /// out(r) = |A(r, :)|^2 for the stacked rows r < out.size(), over each row's pattern: exact
  /// once first_row_off_pattern() found none off it. No allocation.
  void squared_norms(const Eigen::MatrixXd& A, Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  /// out(r) = A(first + r, :) . x over the rows' patterns, r < out.size(). No allocation.
  void row_products(const Eigen::MatrixXd& A, int first, const Eigen::VectorXd& x,
                    Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  /// Writes level i's H and C into `problem` (sparse form): the pattern when the structure
  /// changed since the level was last written, the values from A every cycle. False if the
  /// pattern does not fit the problem (cannot happen with the capacity above). No allocation.
  bool write(int level, const LevelLayout& layout, const Eigen::MatrixXd& A,
             QpProblem& problem) noexcept;

 private:
  struct LevelPattern {
    std::vector<int> h_start, h_rows, c_start, c_rows;
    std::vector<int> gather_entry;  // entries of C whose value is an entry of A ...
    std::vector<int> gather_from;   // ... at this index of A's storage
    std::vector<double> constant;   // every C entry's value when it is not gathered
    std::uint64_t epoch = 0;        // the structure it was built for (0: none yet)
    SparseCapacity capacity;
  };

  void build(int level, const LevelLayout& layout, const Eigen::MatrixXd& A) noexcept;

  int n_ = 0;
  double rho_ = 0.0;
  Eigen::MatrixXd torque_;
  std::vector<JacobianPattern> full_;  // per task (flat, priority order): its full pattern
  std::vector<int> task_rows_;         // per task: the row count the patterns were made for
  std::vector<std::uint64_t> revision_;
  std::vector<int> offsets_;  // each level's first stacked row the patterns were made for
  // Per stacked row: the joints it may touch (true), and 1.0 where it may not (for the check).
  JacobianPattern stacked_;
  Eigen::MatrixXd outside_;
  // The same per stacked row as a list of its columns: row r's are
  // row_columns_[row_start_[r] .. row_start_[r + 1]).
  std::vector<int> row_start_;
  std::vector<int> row_columns_;
  JacobianPattern rows_;  // one task's row pattern, workspace
  std::uint64_t epoch_ = 0;
  std::vector<LevelPattern> levels_;
};

}  // namespace detail
}  // namespace hitask
