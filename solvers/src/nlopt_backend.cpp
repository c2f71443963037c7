#include "nlopt_backend.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <new>
#include <nlopt.hpp>
#include <stdexcept>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"
#include "ipopt_nlopt_common.hpp"

namespace hitask::detail {

const bool kNloptAvailable = true;

std::unique_ptr<QpBackend> make_nlopt_backend(NloptAlgorithm algorithm) {
  return std::make_unique<NloptBackend>(algorithm);
}

namespace {

// Evaluation caps per QpOptions::max_iterations. SLSQP needs about one objective evaluation per
// iteration (plus line-search steps); AUGLAG counts every LBFGS evaluation of every subproblem.
constexpr int kSlsqpEvaluationsPerIteration = 5;
constexpr int kAuglagEvaluationsPerIteration = 10;

// How far below our tolerances NLopt's own stopping tests are set: its tests are on steps and
// objective changes, ours on the KKT residuals, so NLopt must stop late rather than early.
constexpr double kStoppingMargin = 1e-2;

struct ObjectiveData {
  const QpProblem* problem;
  Eigen::VectorXd* work;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  const auto& d = *static_cast<ObjectiveData*>(data);
  const Eigen::Map<const Eigen::VectorXd> xv(x, n);
  auto Hx = d.work->head(n);
  Hx.noalias() = d.problem->H() * xv;
  if (grad != nullptr) {
    Eigen::Map<Eigen::VectorXd> gv(grad, n);
    gv = Hx + d.problem->g();
  }
  return 0.5 * xv.dot(Hx) + d.problem->g().dot(xv);
}

void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                 void* data) {
  const auto& set = *static_cast<NloptBackend::ConstraintSet*>(data);
  const QpProblem& p = *set.problem;
  const Eigen::Map<const Eigen::VectorXd> xv(x, n);
  const double sign = set.kind == 1 ? -1.0 : 1.0;
  for (unsigned k = 0; k < m; ++k) {
    const int i = set.rows[k];
    const double v = p.C().row(i).dot(xv);
    const double band = set.relax > 0.0 && p.lbC()(i) == p.ubC()(i) ? set.relax : 0.0;
    switch (set.kind) {
      case 0:
        result[k] = v - p.ubC()(i) - band;
        break;
      case 1:
        result[k] = p.lbC()(i) - band - v;
        break;
      default:
        result[k] = v - p.lbC()(i);
        break;
    }
    if (grad != nullptr) {
      for (unsigned j = 0; j < n; ++j)
        grad[k * n + j] = sign * p.C()(i, static_cast<int>(j));
    }
  }
}

}  // namespace

std::string_view NloptBackend::name() const noexcept {
  return algorithm_ == NloptAlgorithm::slsqp ? "nlopt_slsqp" : "nlopt_auglag";
}

void NloptBackend::setup(QpDims capacity, const QpOptions& options) {
  options.validate();
  if (capacity.variables < 0 || capacity.rows < 0) {
    throw InvalidArgument(std::string(name()) + " backend: capacity must be non-negative");
  }
  capacity_ = capacity;
  options_ = options;
  const auto n = static_cast<std::size_t>(capacity.variables);
  const auto m = static_cast<std::size_t>(capacity.rows);
  for (ConstraintSet* set : {&upper_, &lower_, &equal_})
    set->rows.reserve(m);
  upper_.kind = 0;
  lower_.kind = 1;
  equal_.kind = 2;
  x_.reserve(n);
  lb_.reserve(n);
  ub_.reserve(n);
  tol_.reserve(m);
  Cx_.setZero(capacity.variables + capacity.rows);
  grad_.setZero(capacity.variables);
  start_.setZero(capacity.variables);
  active_columns_.setZero(capacity.variables, capacity.rows + capacity.variables);
  active_index_.reserve(m + n);
  active_sign_.reserve(m + n);
  last_dims_ = QpDims{-1, -1};
}

QpStatus NloptBackend::solve(const QpProblem& problem, QpSolution& solution,
                             const ActiveSet*) noexcept {
  try {
    return solve_unguarded(problem, solution);
  } catch (...) {
    last_dims_ = QpDims{-1, -1};
    return fail_after_exception(problem, solution);
  }
}

QpStatus NloptBackend::solve_unguarded(const QpProblem& problem, QpSolution& solution) {
  if (!accept_problem(problem, capacity_, options_, solution, takes_sparse()))
    return solution.status;
  if (all_variables_fixed(problem))
    return solve_all_fixed(problem, options_, solution, Cx_);

  const int n = problem.variables();
  const int m = problem.rows();
  const auto un = static_cast<unsigned>(n);

  // Problem data in NLopt's terms.
  for (ConstraintSet* set : {&upper_, &lower_, &equal_}) {
    set->problem = &problem;
    set->rows.clear();
  }
  int equalities = 0;
  int free_variables = 0;
  for (int i = 0; i < m; ++i)
    equalities += problem.lbC()(i) == problem.ubC()(i) ? 1 : 0;
  for (int j = 0; j < n; ++j)
    free_variables += problem.lb()(j) != problem.ub()(j) ? 1 : 0;
  const bool relax_equalities = equalities > free_variables;
  upper_.relax = lower_.relax = relax_equalities ? 0.5 * options_.primal_tolerance : 0.0;
  for (int i = 0; i < m; ++i) {
    const double lo = problem.lbC()(i);
    const double hi = problem.ubC()(i);
    if (lo == hi && !relax_equalities) {
      equal_.rows.push_back(i);
      continue;
    }
    if (std::isfinite(hi))
      upper_.rows.push_back(i);
    if (std::isfinite(lo))
      lower_.rows.push_back(i);
  }
  lb_.assign(problem.lb().begin(), problem.lb().end());
  ub_.assign(problem.ub().begin(), problem.ub().end());

  // Start: the previous point for a problem of the same size, else the origin; in the box.
  const bool warm = last_dims_ == problem.dims();
  if (!warm)
    start_.head(n).setZero();
  project_onto_bounds(problem, start_.head(n));
  x_.assign(start_.data(), start_.data() + n);
  if (warm) {
    // The previous point may already solve this problem (e.g. only a far-away bound moved).
    // Checked like any other point; this also sidesteps SLSQP, which started exactly at an
    // optimum spends its whole evaluation budget without moving.
    solution.x() = start_.head(n);
    estimate_multipliers(problem, solution);
    const KktResiduals r = finish_solution(problem, options_, solution, Cx_);
    if (r.primal <= options_.primal_tolerance * r.scale &&
        std::max({r.stationarity, r.dual, r.complementarity}) <=
            options_.dual_tolerance * r.scale) {
      solution.iterations = 0;
      solution.status = QpStatus::solved;
      return solution.status;
    }
  }

  const nlopt::algorithm algorithm =
      algorithm_ == NloptAlgorithm::slsqp ? nlopt::LD_SLSQP : nlopt::AUGLAG;
  const int evaluations_per_iteration = algorithm_ == NloptAlgorithm::slsqp
                                            ? kSlsqpEvaluationsPerIteration
                                            : kAuglagEvaluationsPerIteration;
  // The automatic cap keeps at least 1000 iterations (NLopt's counts hardly grow with the size).
  const long long capped = static_cast<long long>(options_.iteration_cap(problem.dims(), 1000)) *
                           evaluations_per_iteration;
  const int max_evaluations =
      static_cast<int>(std::min<long long>(capped, std::numeric_limits<int>::max()));
  const double xtol = kStoppingMargin * options_.primal_tolerance;
  const double ftol = kStoppingMargin * options_.dual_tolerance;

  nlopt::opt opt(algorithm, un);
  ObjectiveData objective_data{&problem, &grad_};
  opt.set_min_objective(objective, &objective_data);
  opt.set_lower_bounds(lb_);
  opt.set_upper_bounds(ub_);
  const double constraint_tol = 0.1 * options_.primal_tolerance;
  for (ConstraintSet* set : {&upper_, &lower_, &equal_}) {
    if (set->rows.empty())
      continue;
    tol_.assign(set->rows.size(), constraint_tol);
    if (set->kind == 2) {
      opt.add_equality_mconstraint(constraints, set, tol_);
    } else {
      opt.add_inequality_mconstraint(constraints, set, tol_);
    }
  }
  opt.set_xtol_rel(xtol);
  opt.set_xtol_abs(xtol);
  opt.set_ftol_rel(ftol);
  opt.set_ftol_abs(ftol);
  opt.set_maxeval(max_evaluations);
  if (algorithm_ == NloptAlgorithm::auglag_lbfgs) {
    nlopt::opt local(nlopt::LD_LBFGS, un);
    // The subproblems must be solved far more accurately than the outer tolerances: with
    // LBFGS stopping on our ftol the estimated stationarity residual stalls near 1e-5.
    local.set_xtol_rel(1e-15);
    local.set_ftol_rel(0.0);
    local.set_ftol_abs(0.0);
    local.set_maxeval(max_evaluations);
    opt.set_local_optimizer(local);
  }

  // NLopt reports trouble by exceptions; x keeps the best point found so far in every case.
  bool evaluations_exhausted = false;
  const auto run = [&]() {
    double f = 0.0;
    try {
      const nlopt::result result = opt.optimize(x_, f);
      evaluations_exhausted = result == nlopt::MAXEVAL_REACHED || result == nlopt::MAXTIME_REACHED;
    } catch (const nlopt::roundoff_limited&) {
    } catch (const nlopt::forced_stop&) {
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception&) {
      // NLOPT_FAILURE or NLOPT_INVALID_ARGS: judged on the point like everything else.
    }
    return opt.get_numevals();
  };
  solution.iterations = run();

  const Eigen::Map<const Eigen::VectorXd> x_found(x_.data(), n);
  if (x_found.allFinite()) {
    solution.x() = x_found;
  } else {
    solution.x() = start_.head(n);
  }
  // Bounds are hard: NLopt's point may sit outside them by roundoff.
  project_onto_bounds(problem, solution.x());
  estimate_multipliers(problem, solution);
  const KktResiduals r = finish_solution(problem, options_, solution, Cx_);

  // Our judgement, from the residuals relative to the tolerances times the problem scale
  // (KktResiduals::scale): solved within 1x, solved_inaccurate within 1e3x; otherwise
  // iteration_limit if NLopt ran out of evaluations, infeasible if the rows are violated
  // (NLopt gives no certificate: it stopped at a point that violates them), numerical_error if
  // the rows hold but the point is not stationary.
  const double primal = r.primal / (options_.primal_tolerance * r.scale);
  const double dual =
      std::max({r.stationarity, r.dual, r.complementarity}) / (options_.dual_tolerance * r.scale);
  const double worst = std::max(primal, dual);
  QpStatus status;
  if (worst <= 1.0) {
    status = QpStatus::solved;
  } else if (worst <= 1e3) {
    status = QpStatus::solved_inaccurate;
  } else if (primal > 1e3) {
    status = QpStatus::infeasible;
  } else if (evaluations_exhausted) {
    status = QpStatus::iteration_limit;
  } else {
    status = QpStatus::numerical_error;
  }
  solution.status = status;
  start_.head(n) = solution.x();
  last_dims_ = problem.dims();
  return status;
}

void NloptBackend::estimate_multipliers(const QpProblem& problem, QpSolution& solution) {
  const int n = problem.variables();
  const int m = problem.rows();
  const auto x = solution.x();
  auto y = solution.row_multipliers();
  auto z = solution.bound_multipliers();
  y.setZero();
  z.setZero();

  // grad = H x + g; the fit is  min | grad + A mu |  over the active constraints' columns A.
  grad_.head(n).noalias() = problem.H() * x;
  grad_.head(n) += problem.g();
  const KktResiduals scale_only = kkt_residuals(problem, x, y, z);
  const double tol = active_distance_tolerance(options_, scale_only.scale);
  Cx_.head(m).noalias() = problem.C() * x;

  active_index_.clear();
  active_sign_.clear();
  const auto consider = [&](int index, double v, double lo, double hi) {
    const bool at_lower = std::isfinite(lo) && v - lo <= tol;
    const bool at_upper = std::isfinite(hi) && hi - v <= tol;
    if (!at_lower && !at_upper)
      return;
    active_index_.push_back(index);
    active_sign_.push_back(lo == hi || (at_lower && at_upper) ? 0 : (at_upper ? 1 : -1));
  };
  for (int i = 0; i < m; ++i)
    consider(i, Cx_(i), problem.lbC()(i), problem.ubC()(i));
  for (int j = 0; j < n; ++j)
    consider(-(j + 1), x(j), problem.lb()(j), problem.ub()(j));

  // Sign-constrained least squares (Lawson-Hanson NNLS with free entries):
  //   min |A mu + grad|  s.t.  sign_c * mu_c >= 0 for the one-sided constraints.
  // Columns are flipped so that every constrained entry must be >= 0.
  const auto k = static_cast<Eigen::Index>(active_index_.size());
  if (k == 0)
    return;
  auto A = active_columns_.topLeftCorner(n, k);
  for (Eigen::Index c = 0; c < k; ++c) {
    const int index = active_index_[static_cast<std::size_t>(c)];
    if (index >= 0) {
      A.col(c) = problem.C().row(index).transpose();
    } else {
      A.col(c).setZero();
      A(-index - 1, c) = 1.0;
    }
    if (active_sign_[static_cast<std::size_t>(c)] < 0)
      A.col(c) = -A.col(c);
  }
  const auto is_free = [&](Eigen::Index c) {
    return active_sign_[static_cast<std::size_t>(c)] == 0;
  };
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(k);
  Eigen::VectorXd trial(k);
  std::vector<char> passive(static_cast<std::size_t>(k), 0);
  std::vector<Eigen::Index> columns;
  columns.reserve(static_cast<std::size_t>(k));
  // Least squares over the passive columns (minimum norm), zero elsewhere.
  const auto fit_passive = [&]() {
    columns.clear();
    for (Eigen::Index c = 0; c < k; ++c) {
      if (passive[static_cast<std::size_t>(c)])
        columns.push_back(c);
    }
    trial.setZero();
    if (columns.empty())
      return;
    Eigen::MatrixXd Ap(n, static_cast<Eigen::Index>(columns.size()));
    for (std::size_t c = 0; c < columns.size(); ++c)
      Ap.col(static_cast<Eigen::Index>(c)) = A.col(columns[c]);
    const Eigen::VectorXd sol =
        Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(Ap).solve(-grad_.head(n));
    for (std::size_t c = 0; c < columns.size(); ++c)
      trial(columns[c]) = sol(static_cast<Eigen::Index>(c));
  };
  for (Eigen::Index c = 0; c < k; ++c)
    passive[static_cast<std::size_t>(c)] = is_free(c) ? 1 : 0;
  fit_passive();
  mu = trial;
  const double gradient_tol =
      1e-14 * (1.0 + grad_.head(n).cwiseAbs().maxCoeff()) * scale_only.scale;
  for (int outer = 0; outer < 3 * static_cast<int>(k) + 3; ++outer) {
    const Eigen::VectorXd w = -A.transpose() * (A * mu + grad_.head(n));
    Eigen::Index best = -1;
    for (Eigen::Index c = 0; c < k; ++c) {
      if (passive[static_cast<std::size_t>(c)])
        continue;
      if (w(c) > gradient_tol && (best < 0 || w(c) > w(best)))
        best = c;
    }
    if (best < 0)
      break;
    passive[static_cast<std::size_t>(best)] = 1;
    for (int inner = 0; inner <= static_cast<int>(k); ++inner) {
      fit_passive();
      double alpha = 1.0;
      bool blocked = false;
      for (Eigen::Index c = 0; c < k; ++c) {
        if (!passive[static_cast<std::size_t>(c)] || is_free(c) || trial(c) > 0.0)
          continue;
        const double step = mu(c) / (mu(c) - trial(c));
        if (step < alpha)
          alpha = step;
        blocked = true;
      }
      if (!blocked)
        break;
      mu += alpha * (trial - mu);
      for (Eigen::Index c = 0; c < k; ++c) {
        if (passive[static_cast<std::size_t>(c)] && !is_free(c) && mu(c) <= 1e-15) {
          passive[static_cast<std::size_t>(c)] = 0;
          mu(c) = 0.0;
        }
      }
    }
    mu = trial;
    for (Eigen::Index c = 0; c < k; ++c) {
      if (!is_free(c))
        mu(c) = std::max(mu(c), 0.0);
    }
  }
  for (Eigen::Index c = 0; c < k; ++c) {
    const auto cs = static_cast<std::size_t>(c);
    const double value = active_sign_[cs] < 0 ? -mu(c) : mu(c);
    if (!std::isfinite(value))
      continue;
    const int index = active_index_[cs];
    if (index >= 0) {
      y(index) = value;
    } else {
      z(-index - 1) = value;
    }
  }
}

}  // namespace hitask::detail
