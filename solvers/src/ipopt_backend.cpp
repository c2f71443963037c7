#include "ipopt_backend.hpp"

#include <IpSolveStatistics.hpp>
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "backend_factories.hpp"
#include "hitask/core/error.hpp"
#include "ipopt_nlopt_common.hpp"

namespace hitask::detail {

const bool kIpoptAvailable = true;

std::unique_ptr<QpBackend> make_ipopt_backend() {
  return std::make_unique<IpoptBackend>();
}

namespace {

// Ipopt's own verdict, mapped onto ours (before our residual check, see solve_unguarded).
QpStatus map_status(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return QpStatus::solved;
    case Ipopt::Solved_To_Acceptable_Level:
      return QpStatus::solved_inaccurate;
    case Ipopt::Infeasible_Problem_Detected:
      return QpStatus::infeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return QpStatus::iteration_limit;
    default:
      return QpStatus::numerical_error;
  }
}

void set_option(Ipopt::OptionsList& list, const std::string& name, const std::string& value) {
  if (!list.SetStringValue(name, value)) {
    throw std::runtime_error("ipopt backend: Ipopt rejected option " + name + " = " + value);
  }
}
void set_option(Ipopt::OptionsList& list, const std::string& name, double value) {
  if (!list.SetNumericValue(name, value)) {
    throw std::runtime_error("ipopt backend: Ipopt rejected option " + name);
  }
}
void set_option(Ipopt::OptionsList& list, const std::string& name, int value) {
  if (!list.SetIntegerValue(name, value)) {
    throw std::runtime_error("ipopt backend: Ipopt rejected option " + name);
  }
}

}  // namespace

void IpoptBackend::setup(QpDims capacity, const QpOptions& options) {
  options.validate();
  if (capacity.variables < 0 || capacity.rows < 0) {
    throw InvalidArgument("ipopt backend: capacity must be non-negative");
  }
  capacity_ = capacity;
  options_ = options;
  Cx_.setZero(capacity.variables + capacity.rows);
  grad_.setZero(capacity.variables);
  last_dims_ = QpDims{-1, -1};

  // No console journal at all: Ipopt prints nothing, whatever happens.
  app_ = new Ipopt::IpoptApplication(/*create_console_out=*/false);
  Ipopt::OptionsList& list = *app_->Options();
  set_option(list, "print_level", 0);
  set_option(list, "sb", "yes");  // no banner
  set_option(list, "linear_solver", "mumps");
  set_option(list, "hessian_constant", "yes");
  set_option(list, "jac_c_constant", "yes");
  set_option(list, "jac_d_constant", "yes");
  set_option(list, "nlp_lower_bound_inf", -kIpoptInfinity);
  set_option(list, "nlp_upper_bound_inf", kIpoptInfinity);
  // Tolerances: Ipopt's overall (scaled) tol and its absolute per-part tolerances.
  set_option(list, "tol", std::min(options.primal_tolerance, options.dual_tolerance));
  set_option(list, "constr_viol_tol", options.primal_tolerance);
  set_option(list, "dual_inf_tol", options.dual_tolerance);
  set_option(list, "compl_inf_tol", options.dual_tolerance);
  // Interior-point iteration counts hardly grow with the size: the automatic cap keeps at least
  // the 1000 that Ipopt needs on small, badly conditioned problems.
  set_option(list, "max_iter", options.iteration_cap(capacity, 1000));
  // Ipopt relaxes every bound by bound_relax_factor (1e-8 by default) and would then report
  // rows violated by that much; keep the relaxation below our primal tolerance.
  set_option(list, "bound_relax_factor", 0.1 * options.primal_tolerance);
  // Variables with lb == ub are removed from the problem (Ipopt's default, stated here).
  set_option(list, "fixed_variable_treatment", "make_parameter");

  std::istringstream no_options_file;  // never read ./ipopt.opt
  const Ipopt::ApplicationReturnStatus init = app_->Initialize(no_options_file);
  if (init != Ipopt::Solve_Succeeded) {
    throw std::runtime_error("ipopt backend: IpoptApplication::Initialize failed (status " +
                             std::to_string(static_cast<int>(init)) + ")");
  }
  tnlp_ = new QpTnlp(capacity);
  tnlp_ref_ = tnlp_;
}

QpStatus IpoptBackend::solve(const QpProblem& problem, QpSolution& solution,
                             const ActiveSet*) noexcept {
  try {
    return solve_unguarded(problem, solution);
  } catch (...) {
    // Ipopt catches its own exceptions; this is for std::bad_alloc and the like.
    last_dims_ = QpDims{-1, -1};
    return fail_after_exception(problem, solution);
  }
}

QpStatus IpoptBackend::solve_unguarded(const QpProblem& problem, QpSolution& solution) {
  if (Ipopt::IsNull(app_)) {
    solution.status = QpStatus::numerical_error;  // setup() was not called
    return solution.status;
  }
  if (!accept_problem(problem, capacity_, options_, solution, takes_sparse()))
    return solution.status;
  if (all_variables_fixed(problem))
    return solve_all_fixed(problem, options_, solution, Cx_);

  const int n = problem.variables();
  const int m = problem.rows();
  // Primal warm start: the previous point if it solved a problem of the same size, else the
  // origin projected onto the box. Ipopt pushes it into the interior (bound_push) either way.
  if (last_dims_ != problem.dims())
    tnlp_->start_x().head(n).setZero();
  project_onto_bounds(problem, tnlp_->start_x().head(n));

  tnlp_->set_problem(problem);
  int equalities = 0;
  int free_variables = 0;
  for (int i = 0; i < m; ++i)
    equalities += problem.lbC()(i) == problem.ubC()(i) ? 1 : 0;
  for (int j = 0; j < n; ++j)
    free_variables += problem.lb()(j) != problem.ub()(j) ? 1 : 0;
  tnlp_->set_equality_relaxation(equalities > free_variables ? 0.5 * options_.primal_tolerance
                                                             : 0.0);
  tnlp_->clear_result();
  const Ipopt::ApplicationReturnStatus ipopt_status = app_->OptimizeTNLP(tnlp_ref_);
  QpStatus status = map_status(ipopt_status);

  const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app_->Statistics();
  solution.iterations = Ipopt::IsValid(stats) ? stats->IterationCount() : 0;

  const bool have_point = tnlp_->finalized() && tnlp_->x().head(n).allFinite() &&
                          tnlp_->y().head(m).allFinite() && tnlp_->z().head(n).allFinite();
  if (!have_point) {
    solution.x() = tnlp_->start_x().head(n);
    sanitize_failed_point(problem, solution);
    finish_solution(problem, options_, solution, Cx_);
    solution.status = status == QpStatus::solved || status == QpStatus::solved_inaccurate
                          ? QpStatus::numerical_error
                          : status;
    last_dims_ = QpDims{-1, -1};
    return solution.status;
  }

  solution.x() = tnlp_->x().head(n);
  solution.row_multipliers() = tnlp_->y().head(m);
  solution.bound_multipliers() = tnlp_->z().head(n);
  // Fixed variables were parameters for Ipopt; their multiplier is whatever balances
  // stationarity (either sign is right for an equality).
  grad_.head(n).noalias() = problem.H() * solution.x();
  grad_.head(n) += problem.g();
  grad_.head(n).noalias() += problem.C().transpose() * solution.row_multipliers();
  for (int j = 0; j < n; ++j) {
    if (problem.lb()(j) == problem.ub()(j))
      solution.bound_multipliers()(j) = -grad_(j);
  }

  const KktResiduals r = finish_solution(problem, options_, solution, Cx_);
  // Ipopt judges convergence on its scaled problem; confirm on ours. A "solved" point whose
  // residuals exceed the tolerances (times the problem scale) is downgraded to
  // solved_inaccurate, and a usable point beyond 1e3 times that to numerical_error.
  if (is_usable(status)) {
    const double primal = r.primal / (options_.primal_tolerance * r.scale);
    const double dual = std::max(r.stationarity, r.dual) / (options_.dual_tolerance * r.scale);
    const double worst = std::max(primal, dual);
    if (worst > 1e3) {
      status = QpStatus::numerical_error;
    } else if (worst > 1.0) {
      status = QpStatus::solved_inaccurate;
    }
  }
  if (!is_usable(status)) {
    sanitize_failed_point(problem, solution);
    finish_solution(problem, options_, solution, Cx_);
  }
  solution.status = status;
  tnlp_->start_x().head(n) = solution.x();
  last_dims_ = problem.dims();
  return status;
}

}  // namespace hitask::detail
