// ActiveSetSolver: one solve as a page of steps. Validation, the slack elimination, the factor
// cache, the proximal outer loop for semi-definite H around the dual iteration
// (active_set_dual.cpp), the judgement of the answer and the two-sided retry of narrowed bands,
// each in its own file.
#include "hitask/solvers/active_set_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "active_set_dual.hpp"
#include "active_set_equilibration.hpp"
#include "active_set_factor_cache.hpp"
#include "active_set_fixed_variables.hpp"
#include "active_set_judgement.hpp"
#include "active_set_retry.hpp"
#include "active_set_slack_elimination.hpp"
#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"
#include "hitask/core/qp_check.hpp"

namespace hitask {

struct ActiveSetSolver::Impl {
  explicit Impl(const ActiveSetSettings& s) : settings(s) { settings.validate(); }

  ActiveSetSettings settings;
  QpDims capacity;
  QpOptions options;
  SolveInfo info;

  detail::FactorCache factors;
  detail::DualActiveSet dual;
  detail::SolutionJudgement judgement;
  detail::NarrowBandRetry retry;

  // Per-solve vectors.
  Eigen::VectorXd g_shifted;  // g - eps x_k (proximal solves only)
  Eigen::VectorXd x_unc;      // unconstrained minimum of the (shifted) problem
  Eigen::VectorXd lo, hi;     // bounds in u-space, rows then variables
  std::vector<std::uint8_t> equality;
  Eigen::VectorXd x, x_center, last_x;
  bool last_x_valid = false;
  QpDims last_x_dims;
  // prepare_bounds() solves narrow bands as midpoint equalities unless `exact_bands`; `narrowed`
  // if it replaced a band (lbC < ubC) by its midpoint in the last prepare_bounds().
  bool exact_bands = false;
  bool narrowed = false;

  // With settings.eliminate_equality_slacks: the reduced QP's own solver (its options without
  // validation, its settings without elimination) and its solution.
  detail::SlackElimination elimination;
  std::unique_ptr<Impl> reduced_solver;
  QpSolution reduced_solution;
  // A second opinion on an `infeasible` verdict: the same constraints with H = I and g = 0, a
  // well-conditioned QP whose solution, if it meets every row, refutes the verdict. Only the
  // top-level solver has one (the inner solvers' verdicts are not returned as they are).
  std::unique_ptr<Impl> feasibility_solver;
  QpProblem feasibility_problem;
  QpSolution feasibility_solution;
  detail::Equilibration feasibility_scaling;  // the feasibility QP in the units of the box
  Eigen::VectorXd feasibility_point;
  // The retry of a QP not solved as given, equilibrated (settings.equilibration_passes): the
  // scaled QP's solver (its settings without the retry) and its solution. Top level only.
  detail::Equilibration equilibration;
  std::unique_ptr<Impl> equilibrated_solver;
  QpSolution equilibrated_solution;
  // The retry of a QP with fixed variables is a solve without them, by a solver that has the
  // equilibrated retry of its own (and no such solver itself: `takes_out_fixed`).
  bool takes_out_fixed = true;
  detail::FixedVariables fixed;
  std::unique_ptr<Impl> unfixed_solver;
  QpSolution unfixed_solution;
  QpSolution answer;  // the retry's answer in p's units

  void setup(QpDims cap, const QpOptions& opts, bool inner_solver = false) {
    opts.validate();
    if (cap.variables < 0 || cap.rows < 0) {
      throw InvalidArgument("ActiveSetSolver::setup: capacity must be non-negative");
    }
    capacity = cap;
    options = opts;
    const int total = cap.rows + cap.variables;
    factors.setup(cap, settings, opts.validate_problem);
    dual.reserve(cap);
    dual.configure(settings);
    judgement.setup(cap, opts, settings);
    retry.reserve(cap);
    g_shifted.setZero(cap.variables);
    x_unc.setZero(cap.variables);
    lo.setZero(total);
    hi.setZero(total);
    equality.assign(static_cast<std::size_t>(total), 0);
    x.setZero(cap.variables);
    x_center.setZero(cap.variables);
    last_x.setZero(cap.variables);
    last_x_valid = false;
    // The inner solvers take QPs built from this one's validated problem, and solve them as
    // they are: no validation, no elimination, no feasibility check of their own.
    QpOptions inner = opts;
    inner.validate_problem = false;
    ActiveSetSettings inner_settings = settings;
    inner_settings.eliminate_equality_slacks = false;
    if (settings.eliminate_equality_slacks) {
      elimination.reserve(cap);
      reduced_solver = std::make_unique<Impl>(inner_settings);
      reduced_solver->setup(cap, inner, true);
      reduced_solution.reserve(cap);
    } else {
      reduced_solver.reset();
    }
    if (!inner_solver) {
      // The check of an infeasible verdict runs to the automatic cap, whatever the caller's: a
      // check cut short refutes nothing, and a verdict is rare enough to afford it.
      QpOptions uncapped = inner;
      uncapped.max_iterations = 0;
      feasibility_solver = std::make_unique<Impl>(inner_settings);
      feasibility_solver->setup(cap, uncapped, true);
      feasibility_problem.reserve(cap);
      feasibility_solution.reserve(cap);
      feasibility_scaling.reserve(cap);
      feasibility_point.setZero(cap.variables);
    }
    if (!inner_solver && settings.equilibration_passes > 0) {
      ActiveSetSettings without_retry = settings;
      without_retry.equilibration_passes = 0;
      equilibration.reserve(cap);
      equilibrated_solver = std::make_unique<Impl>(without_retry);
      equilibrated_solver->setup(cap, inner);
      equilibrated_solution.reserve(cap);
      answer.reserve(cap);
    } else {
      equilibrated_solver.reset();
    }
    if (!inner_solver && settings.equilibration_passes > 0 && takes_out_fixed) {
      fixed.reserve(cap);
      unfixed_solver = std::make_unique<Impl>(settings);
      unfixed_solver->takes_out_fixed = false;
      unfixed_solver->setup(cap, inner);
      unfixed_solution.reserve(cap);
    } else {
      unfixed_solver.reset();
    }
  }

  QpStatus solve(const QpProblem& p, QpSolution& s, const ActiveSet* warm) {
    info = SolveInfo{};
    if (!s.capacity().holds(p.dims())) {
      // Nothing can be written into a solution that is too small.
      s.status = QpStatus::invalid_problem;
      s.defect = ProblemDefect{DefectKind::dims_exceed_capacity, -1, -1};
      return s.status;
    }
    // No s.reset(): the warm start is often s.active itself and is read below.
    s.resize(p.dims());
    s.defect = ProblemDefect{};
    // The dense form only: a sparse problem is refused before anything reads H or C.
    if (const ProblemDefect form = dense_form_defect(p)) {
      s.reject(form);
      return s.status;
    }
    if (!capacity.holds(p.dims())) {
      s.reject(ProblemDefect{DefectKind::dims_exceed_capacity, -1, -1});
      return s.status;
    }
    // The elimination keeps its own copy of H (the whole QP's form is not factored while its
    // reduced QPs are solved); when the factored H is that copy, one comparison answers for both.
    const bool elimination_same_hessian = reduced_solver != nullptr && elimination.same_hessian(p);
    const detail::FactorCache::Match match =
        factors.match(p, elimination_same_hessian, elimination.hessian_version());
    if (!validate(p, s, match, elimination_same_hessian))
      return s.status;
    if (reduced_solver != nullptr) {
      if (solve_reduced(p, s, warm, elimination_same_hessian))
        return s.status;
      const int spent = reduced_solver->info.total_iterations;
      info = SolveInfo{};
      info.total_iterations = spent;
    }
    info.reused_hessian = match.same_hessian;
    info.reused_matrices = match.same_matrices;
    // The copy version matters only for a new factor; comparing H once more costs a pass over H.
    const int version =
        !match.same_hessian && reduced_solver != nullptr && elimination.same_hessian(p)
            ? elimination.hessian_version()
            : -1;
    if (!factors.update(p, match, version, dual)) {
      s.reject(ProblemDefect{});  // zero x and multipliers: there is no iterate yet
      detail::SolutionJudgement::fail(p, s, QpStatus::numerical_error);
      if (equilibrated_solver != nullptr)
        solve_again(p, s);
      if (!is_usable(s.status))
        refuse_outside_range(p, s);
      return s.status;
    }
    const bool semidefinite = factors.semidefinite();
    info.proximal = semidefinite;
    const double eps = semidefinite ? settings.proximal_weight : 0.0;
    const bool warm_usable = warm != nullptr && warm->dims() == p.dims();
    // The proximal centre starts at the last solution when warm, else at 0.
    const bool warm_centre = semidefinite && warm_usable && last_x_valid && last_x_dims == p.dims();

    exact_bands = false;
    attempt(p, s, warm_usable ? warm : nullptr, warm_centre, eps);
    if (narrowed && s.status != QpStatus::solved) {
      // exact_bands never narrows, so this happens at most once.
      const ActiveSet* start = retry.begin(p, s, warm_usable ? warm : nullptr);
      exact_bands = true;
      dual.clear();  // its equality sides belong to the midpoints
      attempt(p, s, start, warm_centre, eps);
      retry.finish(p, s);
    }
    if (s.status != QpStatus::solved && equilibrated_solver != nullptr)
      solve_again(p, s);
    if (!is_usable(s.status))
      refuse_outside_range(p, s);
    if (is_usable(s.status)) {
      last_x.head(p.variables()) = s.x();
      last_x_valid = true;
      last_x_dims = p.dims();
    }
    return s.status;
  }

  // The retries of a QP not solved as given, cold: without its fixed variables if it has any
  // (that solve has the equilibrated retry of its own), then, if still not solved, the same QP
  // in equilibrated units.
  void solve_again(const QpProblem& p, QpSolution& s) {
    if (unfixed_solver != nullptr && fixed.find(p) > 0) {
      info.fixed_taken_out = true;
      const QpStatus status = unfixed_solver->solve(fixed.reduced(), unfixed_solution, nullptr);
      info.total_iterations += unfixed_solver->info.total_iterations;
      if (is_usable(status))
        fixed.expand(p, unfixed_solution, answer);
      adopt(p, s, status);
      if (s.status == QpStatus::solved)
        return;
    }
    if (!equilibration.scale(p, settings.equilibration_passes))
      return;
    info.equilibrated = true;
    const QpStatus status =
        equilibrated_solver->solve(equilibration.scaled(), equilibrated_solution, nullptr);
    info.total_iterations += equilibrated_solver->info.total_iterations;
    if (is_usable(status))
      equilibration.unscale(p, equilibrated_solution, answer);
    adopt(p, s, status);
  }

  // A retry's answer (`answer`, of status `second`) replaces s if it is better and meets the KKT
  // conditions of the given QP; otherwise an `infeasible` verdict that the retry does not repeat
  // becomes numerical_error (the two solves disagree, so neither verdict stands).
  void adopt(const QpProblem& p, QpSolution& s, QpStatus second) {
    const QpStatus first = s.status;
    if (first == QpStatus::infeasible && second != QpStatus::infeasible)
      s.status = QpStatus::numerical_error;  // unless the answer below replaces it
    if (!is_usable(second) || (first == QpStatus::solved_inaccurate && second != QpStatus::solved))
      return;
    detail::SolutionJudgement::fail(p, answer, answer.status);  // onto [lb, ub] against rounding
    const KktResiduals r =
        kkt_residuals(p, answer.x(), answer.row_multipliers(), answer.bound_multipliers());
    const double limit = settings.equilibrated_residual;
    QpStatus status = second;
    if (r.scaled() > limit)
      status = r.scaled() <= settings.inaccurate_factor * limit ? QpStatus::solved_inaccurate
                                                                : QpStatus::not_run;
    if (status == QpStatus::not_run ||
        (first == QpStatus::solved_inaccurate && status != QpStatus::solved))
      return;
    s.x() = answer.x();
    s.row_multipliers() = answer.row_multipliers();
    s.bound_multipliers() = answer.bound_multipliers();
    s.active.assign(answer.active);
    s.objective = answer.objective;
    s.primal_residual = r.primal;
    s.dual_residual = r.stationarity;
    s.status = status;
    s.iterations += answer.iterations;
  }

  // A failed solve of a problem with an entry outside the supported range (qp_check.hpp) is
  // reported as invalid_problem naming that entry: the failure is the input's, not the solver's.
  // Checked only after a failure, since the check is a pass over every entry.
  void refuse_outside_range(const QpProblem& p, QpSolution& s) {
    if (!options.validate_problem)
      return;
    if (const ProblemDefect defect = find_range_defect(p))
      s.reject(defect);
  }

  // Validation of the parts that may have changed: an H and C equal to validated copies need no
  // second check. False (s invalid) if p has a defect.
  bool validate(const QpProblem& p, QpSolution& s, detail::FactorCache::Match match,
                bool elimination_same_hessian) {
    if (!options.validate_problem)
      return true;
    DefectScope scope = DefectScope::all;
    if (match.same_matrices && factors.validated()) {
      scope = DefectScope::vectors;
    } else if ((match.same_hessian && factors.validated()) || elimination_same_hessian) {
      // The elimination copies H only after it passed this check (validation is fixed at
      // setup), so a copy equal to H is a validated one.
      scope = DefectScope::without_hessian;
    }
    const ProblemDefect defect =
        scope == DefectScope::all ? find_defect(p, capacity) : find_defect(p, scope);
    if (!defect)
      return true;
    s.reject(defect);
    return false;
  }

  // Solves p without its equality slacks if it has any; false if it has none or the reduced QP
  // was not solved (then p is solved as given, which overwrites s). `warm` is read before s is
  // written, so it may be s.active.
  bool solve_reduced(const QpProblem& p, QpSolution& s, const ActiveSet* warm, bool same_hessian) {
    if (elimination.find(p, same_hessian) == 0)
      return false;
    const QpProblem& reduced = elimination.reduce(p);
    const ActiveSet* reduced_warm = warm != nullptr && warm->dims() == p.dims()
                                        ? &elimination.reduce_warm_start(*warm)
                                        : nullptr;
    if (reduced_solver->solve(reduced, reduced_solution, reduced_warm) != QpStatus::solved)
      return false;
    elimination.expand(p, reduced_solution, s);
    if (!all_finite(s.x().data(), p.variables()) ||
        !all_finite(s.row_multipliers().data(), p.rows()))
      return false;
    const int eliminated = p.variables() - reduced.variables();
    info = reduced_solver->info;
    info.eliminated_slacks = eliminated;
    return true;
  }

  // One solve from the current factors: the proximal outer loop (one pass for definite H)
  // around the dual iteration, then the solution and its judged status in s.
  void attempt(const QpProblem& p, QpSolution& s, const ActiveSet* warm, bool warm_centre,
               double eps) {
    const int n = p.variables();
    const int m = p.rows();
    const bool semidefinite = factors.semidefinite();
    const detail::LeastDistanceForm& form = factors.form();
    if (warm_centre) {
      x_center.head(n) = last_x.head(n);
    } else if (semidefinite) {
      x_center.head(n).setZero();
    }
    const detail::DualSettings dual_settings{
        options.iteration_cap(p.dims(), settings.minimum_iteration_cap), options.primal_tolerance};
    int iterations = 0;
    detail::DualOutcome outcome = detail::DualOutcome::optimal;
    bool converged = !semidefinite;
    const int max_outer = semidefinite ? settings.max_proximal_iterations : 1;
    for (int outer = 0; outer < max_outer; ++outer) {
      // A definite H has no proximal term: g itself.
      const double* g = p.g().data();
      if (semidefinite) {
        for (int j = 0; j < n; ++j)
          g_shifted[j] = g[j] - eps * x_center[j];
        g = g_shifted.data();
      }
      prepare_bounds(p, g);
      if (outer == 0) {
        if (warm == nullptr) {
          dual.clear();
        } else if (info.reused_matrices && dual.matches(*warm, m, bounds(p))) {
          info.reused_working_set = true;  // keep the LDL' factor as it is
        } else {
          dual.load(*warm, form, bounds(p));
        }
      }
      // Later outer iterations continue from the working set and factor of the last one.
      outcome = dual.run(form, bounds(p), dual_settings, iterations);
      info.outer_iterations = outer + 1;
      if (outcome != detail::DualOutcome::optimal)
        dual.update_primal(form, bounds(p));
      primal_from_dual(m, n);
      if (outcome != detail::DualOutcome::optimal || !semidefinite)
        break;
      // The proximal solve's stationarity differs from the original one by eps (x - x_k).
      double step = 0.0;
      for (int j = 0; j < n; ++j)
        step = std::max(step, std::abs(x[j] - x_center[j]));
      x_center.head(n) = x.head(n);
      if (eps * step <= 0.5 * options.dual_tolerance) {
        converged = true;
        break;
      }
    }

    info.total_iterations += iterations;
    judgement.fill(p, form, dual, x, s, iterations);
    if (outcome == detail::DualOutcome::infeasible) {
      detail::SolutionJudgement::fail(p, s, QpStatus::infeasible);
      // The verdict rests on a rounded certificate. A point that meets every constraint
      // refutes it: the returned one, or the solution of the well-conditioned feasibility QP
      // (then the solve failed numerically).
      if (judgement.satisfies_constraints(p, form, s.x()) || feasible_point_found(p))
        s.status = QpStatus::numerical_error;
    } else if (outcome == detail::DualOutcome::iteration_limit) {
      detail::SolutionJudgement::fail(p, s, QpStatus::iteration_limit);
    } else {
      judgement.judge(p, form, s, converged);
    }
  }

  // True if a point in [lb, ub] meets every row of p: the point the feasibility QP (p's
  // constraints, H = I, g = 0) ends at.
  bool feasible_point_found(const QpProblem& p) {
    if (feasibility_solver == nullptr)
      return false;
    QpProblem& f = feasibility_problem;
    f.resize(p.dims());
    f.H().setIdentity();
    f.g().setZero();
    f.C() = p.C();
    f.lbC() = p.lbC();
    f.ubC() = p.ubC();
    f.lb() = p.lb();
    f.ub() = p.ub();
    feasibility_solution.resize(p.dims());
    // Whatever its status, its x is finite and in [lb, ub]: the test is whether it meets the rows.
    feasibility_solver->solve(f, feasibility_solution, nullptr);
    if (judgement.satisfies_constraints(p, factors.form(), feasibility_solution.x()))
      return true;
    // The same in the units of the box, where bounds and rows of very different sizes meet.
    if (!feasibility_scaling.scale_box(p))
      return false;
    feasibility_solver->solve(feasibility_scaling.scaled(), feasibility_solution, nullptr);
    auto x_box = feasibility_point.head(p.variables());
    feasibility_scaling.unscale_point(feasibility_solution.x(), x_box);
    project_onto_bounds(p, x_box);
    return judgement.satisfies_constraints(p, factors.form(), x_box);
  }

  // The unconstrained minimum for g (p's, or g_shifted in a proximal solve), and the bounds in one
  // array (row bounds in the form's scaled units). A band narrower than settings.narrow_band primal
  // tolerances (the frozen rows of the levels above: lbC and ubC a few 1e-9 apart) is an equality
  // at its midpoint, which lies inside the band; as an equality the row can never flip sides inside
  // a band the working-set solve cannot resolve. With `exact_bands` (the retry after a failed
  // verdict, see solve()) bands keep their own edges; only lbC == ubC is an equality.
  void prepare_bounds(const QpProblem& p, const double* g) {
    const int n = p.variables();
    const int m = p.rows();
    detail::LeastDistanceForm& form = factors.form();
    form.unconstrained_minimum(g, x_unc.data());  // keeps the rows' offsets for the iteration
    // Raw pointers and the width in locals: stores through the arrays could otherwise alias
    // the members the test reads.
    const double width = exact_bands ? -kInfinity : settings.narrow_band * options.primal_tolerance;
    double* lower = lo.data();
    double* upper = hi.data();
    std::uint8_t* is_equality = equality.data();
    bool any_narrowed = false;
    const auto set_bound = [&](int k, double l, double h) {
      const bool narrow = l == h || h - l <= width;
      if (narrow && l != h) {
        l = h = l + 0.5 * (h - l);
        any_narrowed = true;
      }
      lower[k] = l;
      upper[k] = h;
      is_equality[k] = narrow ? 1 : 0;
    };
    const double* lbc = p.lbC().data();
    const double* ubc = p.ubC().data();
    for (int i = 0; i < m; ++i) {
      const double scale = form.row_scale(i);
      set_bound(i, scale * lbc[i], scale * ubc[i]);
    }
    const double* lb = p.lb().data();
    const double* ub = p.ub().data();
    for (int j = 0; j < n; ++j)
      set_bound(m + j, lb[j], ub[j]);
    narrowed = any_narrowed;
  }

  detail::DualBounds bounds(const QpProblem& p) const {
    return {lo.data(), hi.data(), equality.data(), x_unc.data(), &p};
  }

  // The bounds' entries of the dual's values are x itself; a bound in the working set holds x
  // exactly at that bound (its value differs from it only by rounding).
  void primal_from_dual(int m, int n) {
    const double* v = dual.values();
    for (int j = 0; j < n; ++j)
      x[j] = v[m + j];
    for (int q = 0; q < dual.size(); ++q) {
      const int k = dual.constraint(q);
      if (k >= m)
        x[k - m] = dual.side(q) == detail::Side::upper ? hi[k] : lo[k];
    }
  }
};

ActiveSetSolver::ActiveSetSolver(const ActiveSetSettings& settings)
    : impl_(std::make_unique<Impl>(settings)) {}
ActiveSetSolver::~ActiveSetSolver() = default;
ActiveSetSolver::ActiveSetSolver(ActiveSetSolver&&) noexcept = default;
ActiveSetSolver& ActiveSetSolver::operator=(ActiveSetSolver&&) noexcept = default;

void ActiveSetSolver::setup(QpDims capacity, const QpOptions& options) {
  impl_->setup(capacity, options);
}

QpStatus ActiveSetSolver::solve(const QpProblem& problem, QpSolution& solution,
                                const ActiveSet* warm_start) noexcept {
  return impl_->solve(problem, solution, warm_start);
}

QpDims ActiveSetSolver::capacity() const noexcept {
  return impl_->capacity;
}
const ActiveSetSettings& ActiveSetSolver::settings() const noexcept {
  return impl_->settings;
}
const QpOptions& ActiveSetSolver::options() const noexcept {
  return impl_->options;
}
const ActiveSetSolver::SolveInfo& ActiveSetSolver::last_solve() const noexcept {
  return impl_->info;
}
void ActiveSetSolver::forget_factors() noexcept {
  impl_->factors.forget();
}

}  // namespace hitask
