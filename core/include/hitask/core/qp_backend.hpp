// The interface every QP backend implements.
#pragma once

#include <memory>
#include <string_view>

#include "hitask/core/active_set.hpp"
#include "hitask/core/qp_options.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"

namespace hitask {

/// A QP solver behind a uniform interface. Use: setup once (may allocate, may throw), then
/// solve any number of problems that fit the capacity (never allocates, never throws).
/// An instance is not thread-safe; use one per thread.
class QpBackend {
 public:
  virtual ~QpBackend() = default;

  /// Registry name, e.g. "active_set".
  virtual std::string_view name() const noexcept = 0;

  /// Allocates every workspace for problems up to `capacity`. Throws InvalidArgument if the
  /// options are out of range (naming the field) or the capacity is negative.
  virtual void setup(QpDims capacity, const QpOptions& options) = 0;

  /// Solves `problem` into `solution` (which must have capacity for problem.dims()) and returns
  /// solution.status. `warm_start`, if given and of the same dims, is a guess of the active set;
  /// a wrong guess costs iterations, never correctness. Does not allocate or throw.
  virtual QpStatus solve(const QpProblem& problem, QpSolution& solution,
                         const ActiveSet* warm_start = nullptr) noexcept = 0;

  /// True if solve() takes problems in the sparse form (QpForm::sparse) as well as the dense
  /// one; false (the default) if it takes the dense form only and answers a sparse problem with
  /// invalid_problem (DefectKind::form_not_taken). The resolver builds each level's QP in the
  /// sparse form for a backend that takes it.
  virtual bool takes_sparse() const noexcept { return false; }

  /// The capacity given to setup().
  virtual QpDims capacity() const noexcept = 0;

  /// A new backend of the same kind and configuration, not yet set up, or null (the default)
  /// if this backend cannot be duplicated. The resolver gives each priority level its own
  /// instance when it can, so that what a backend caches between solves (the active-set
  /// solver's factor of H) belongs to one level and survives from one cycle to the next.
  virtual std::unique_ptr<QpBackend> fresh_instance() const { return nullptr; }
};

}  // namespace hitask
