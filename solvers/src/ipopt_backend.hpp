// The "ipopt" QP backend (private to hitask::solvers; reach it through make_backend("ipopt")).
//
// What it guarantees, and what it does not:
// - Solves through Ipopt's TNLP interface with MUMPS, the Hessian and the (linear) constraint
//   Jacobians declared constant; rows are passed as two-sided g_l <= Cx <= g_u, bounds as
//   x_l <= x <= x_u. Nothing is printed; no options file is read.
// - The IpoptApplication is created and configured once, in setup(). Each solve still allocates
//   inside Ipopt (its NLP adapter, vectors and the MUMPS factorization are rebuilt per
//   OptimizeTNLP call): the no-allocation guarantee of QpBackend::solve holds for the in-house
//   backend only. Expect milliseconds per solve.
// - solve() never throws (everything is caught and reported as numerical_error) and never
//   returns NaN; a point that is not usable is projected onto [lb, ub].
// - Warm start: the primal point (and Ipopt's multipliers, see below) of the previous solve is
//   the starting point when the dimensions match; the ActiveSet warm start is ignored (an
//   interior-point method has no use for it).
#pragma once

#include <Eigen/Core>
#include <IpIpoptApplication.hpp>

#include "hitask/core/qp_backend.hpp"
#include "ipopt_qp_tnlp.hpp"

namespace hitask::detail {

class IpoptBackend final : public QpBackend {
 public:
  IpoptBackend() = default;

  std::string_view name() const noexcept override { return "ipopt"; }
  void setup(QpDims capacity, const QpOptions& options) override;
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start = nullptr) noexcept override;
  QpDims capacity() const noexcept override { return capacity_; }

 private:
  QpStatus solve_unguarded(const QpProblem& problem, QpSolution& solution);

  QpDims capacity_;
  QpOptions options_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  QpTnlp* tnlp_ = nullptr;  // owned by tnlp_ref_
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp_ref_;
  Eigen::VectorXd Cx_;        // variables() + rows() workspace of finish_solution
  Eigen::VectorXd grad_;      // variables() workspace
  QpDims last_dims_{-1, -1};  // dims of the last solve that produced a point
};

}  // namespace hitask::detail
