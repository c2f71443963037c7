// The sparse interior-point backend, registered as "sparse_ldl_ip": Mehrotra's
// predictor-corrector on the quasi-definite KKT system, factored by a sparse LDL' (SuiteSparse
// LDL with an AMD ordering). For large sparse QPs (hundreds to thousands of variables, block
// structured rows). Compiled in with HITASK_WITH_SUITESPARSE; without it the constructor throws
// NotAvailable. See docs/solvers.md.
#pragma once

#include <memory>
#include <string_view>

#include "hitask/core/qp_backend.hpp"
#include "hitask/solvers/sparse_ldl_ip_settings.hpp"

namespace hitask {

class SparseLdlIpSolver final : public QpBackend {
 public:
  /// Throws InvalidArgument for settings out of range, NotAvailable when not compiled in.
  explicit SparseLdlIpSolver(const SparseLdlIpSettings& settings = {});
  ~SparseLdlIpSolver() override;
  SparseLdlIpSolver(const SparseLdlIpSolver&) = delete;
  SparseLdlIpSolver& operator=(const SparseLdlIpSolver&) = delete;

  std::string_view name() const noexcept override { return "sparse_ldl_ip"; }
  void setup(QpDims capacity, const QpOptions& options) override;
  /// An interior point starts from the interior whatever the guess: `warm_start` is accepted
  /// and ignored.
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start = nullptr) noexcept override;
  /// Both forms. A sparse problem's pattern is taken as given (explicit zeros are entries) and
  /// analysed once: later problems with the same index arrays reuse the analysis.
  bool takes_sparse() const noexcept override { return true; }
  QpDims capacity() const noexcept override;
  std::unique_ptr<QpBackend> fresh_instance() const override;

  const SparseLdlIpSettings& settings() const noexcept;
  /// What the last solve did; `analyses` counts since setup.
  const SparseLdlIpStatistics& statistics() const noexcept;

  /// True when this build has the backend (HITASK_WITH_SUITESPARSE).
  static bool available() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitask
