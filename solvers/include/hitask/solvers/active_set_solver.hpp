// The in-house QP solver: a dual active-set method in least-distance form with an LDL' factor of
// the working set, proximal-point iterations for positive semi-definite H, and reuse of every
// factor when only g and the bounds change between solves. See docs/solvers.md.
#pragma once

#include <memory>
#include <string_view>

#include "hitask/core/qp_backend.hpp"
#include "hitask/solvers/active_set_settings.hpp"

namespace hitask {

class ActiveSetSolver final : public QpBackend {
 public:
  /// What the last solve did, for tests and benchmarks.
  struct SolveInfo {
    /// H equaled that of the previous solve, so its Cholesky factor was reused (C may differ).
    bool reused_hessian = false;
    /// H and C equaled those of the previous solve, so the Cholesky factor and M were reused.
    bool reused_matrices = false;
    /// ...and the warm start was the previous working set, so its LDL' factor was kept too.
    bool reused_working_set = false;
    /// H was only positive semi-definite: solved by proximal-point outer iterations.
    bool proximal = false;
    /// Outer iterations (1 unless proximal).
    int outer_iterations = 0;
    /// Working-set changes over every attempt of the solve, the two-sided retry of a narrowed
    /// band included (QpSolution::iterations counts those of the attempt returned).
    int total_iterations = 0;
    /// Equality slacks eliminated (ActiveSetSettings::eliminate_equality_slacks): the flags above
    /// then describe the solve of the reduced QP. 0 if the QP was solved as given.
    int eliminated_slacks = 0;
    /// The QP was not solved as given and was solved again equilibrated
    /// (ActiveSetSettings::equilibration_passes); the flags above describe the first solve.
    bool equilibrated = false;
    /// The QP was not solved as given and was solved again without its fixed variables
    /// (lb == ub), with the equilibrated retry of that solve's own.
    bool fixed_taken_out = false;
  };

  /// Throws InvalidArgument naming the first setting out of range.
  explicit ActiveSetSolver(const ActiveSetSettings& settings = {});
  ~ActiveSetSolver() override;
  ActiveSetSolver(ActiveSetSolver&&) noexcept;
  ActiveSetSolver& operator=(ActiveSetSolver&&) noexcept;

  std::string_view name() const noexcept override { return "active_set"; }
  void setup(QpDims capacity, const QpOptions& options) override;
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start = nullptr) noexcept override;
  QpDims capacity() const noexcept override;
  /// A solver with the same settings.
  std::unique_ptr<QpBackend> fresh_instance() const override {
    return std::make_unique<ActiveSetSolver>(settings());
  }

  const ActiveSetSettings& settings() const noexcept;
  const QpOptions& options() const noexcept;
  const SolveInfo& last_solve() const noexcept;
  /// Forgets the cached factors: the next solve factors H and C afresh.
  void forget_factors() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitask
