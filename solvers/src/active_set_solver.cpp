// ActiveSetSolver: validation, the cache that decides when to refactor, the proximal outer loop
// for semi-definite H, and filling the solution. The iteration itself is in active_set_dual.cpp.
#include "hitask/solvers/active_set_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "active_set_dual.hpp"
#include "active_set_kernels.hpp"
#include "active_set_least_distance.hpp"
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

  detail::LeastDistanceForm form;
  detail::DualActiveSet dual;

  // The factors describe the H and C copied into `form`; `validated` if they passed
  // find_defect then (so an identical H and C need no second check).
  bool factors_valid = false;
  bool validated = false;
  bool semidefinite = false;

  // Per-solve vectors.
  Eigen::VectorXd g_shifted;  // g - eps x_k (proximal solves only)
  Eigen::VectorXd x_unc;      // unconstrained minimum of the (shifted) problem
  Eigen::VectorXd lo, hi;     // bounds in u-space, rows then variables
  std::vector<std::uint8_t> equality;
  Eigen::VectorXd x, x_center, last_x;
  Eigen::VectorXd row_values;     // scaled C x, then x, of a projected x (judge())
  Eigen::VectorXd row_magnitude;  // sum_j |C_ij x_j| per row (satisfies_constraints())
  bool last_x_valid = false;
  QpDims last_x_dims;
  // Largest violation relative to max(1, |C(i, :)|) (rows) or absolute (bounds).
  double scaled_primal_residual = 0.0;
  bool inside_bounds = false;  // the last residuals() found x in [lb, ub]
  // fill_solution(): the largest multiplier of the wrong sign for its member's side, and
  // whether any member is a row (else C'y is zero).
  double multiplier_sign_error = 0.0;
  bool any_row_multiplier = false;
  // prepare_bounds() solves narrow bands as midpoint equalities unless `exact_bands`; `narrowed` if
  // it replaced a band (lbC < ubC) by its midpoint in the last prepare_bounds().
  bool exact_bands = false;
  bool narrowed = false;
  // A solved_inaccurate verdict on midpoint bands, kept while the two-sided retry runs, and
  // the retry's warm start made from it.
  QpSolution first;
  ActiveSet retry_start;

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
  int factored_version = -1;  // elimination.hessian_version() of the H factored, or -1

  void setup(QpDims cap, const QpOptions& opts, bool inner_solver = false) {
    opts.validate();
    if (cap.variables < 0 || cap.rows < 0) {
      throw InvalidArgument("ActiveSetSolver::setup: capacity must be non-negative");
    }
    capacity = cap;
    options = opts;
    const int total = cap.rows + cap.variables;
    form.reserve(cap);
    dual.reserve(cap);
    g_shifted.setZero(cap.variables);
    x_unc.setZero(cap.variables);
    lo.setZero(total);
    hi.setZero(total);
    equality.assign(static_cast<std::size_t>(total), 0);
    x.setZero(cap.variables);
    x_center.setZero(cap.variables);
    last_x.setZero(cap.variables);
    row_values.setZero(cap.rows + cap.variables);
    row_magnitude.setZero(cap.rows);
    first.reserve(cap);
    retry_start.reserve(cap);
    factors_valid = false;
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
      feasibility_solver = std::make_unique<Impl>(inner_settings);
      feasibility_solver->setup(cap, inner, true);
      feasibility_problem.reserve(cap);
      feasibility_solution.reserve(cap);
    }
  }

  // Violation of row i of p by its scaled value v (scaled C(i, :) x), in the row's scaled units.
  double scaled_row_violation(const QpProblem& p, int i, double v) const {
    const double scale = form.row_scale(i);
    return std::max(scale * p.lbC()(i) - v, v - scale * p.ubC()(i));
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
    return satisfies_constraints(p, feasibility_solution.x());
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

  // Factors H, adding the proximal weight if H is only semi-definite. Returns false if even
  // H + eps I cannot be factored (H indefinite).
  bool refactor(const QpProblem& p) {
    const int n = p.variables();
    dual.clear();
    double diag_max = 0.0;
    for (int j = 0; j < n; ++j)
      diag_max = std::max(diag_max, std::abs(p.H()(j, j)));
    const double floor = settings.semidefinite_pivot * (1.0 + diag_max);
    semidefinite = !form.factor(p, 0.0, floor);
    // H + eps I has pivots of at least about eps if H is semi-definite.
    factors_valid =
        !semidefinite || form.refactor(settings.proximal_weight, 1e-3 * settings.proximal_weight);
    validated = options.validate_problem;
    return factors_valid;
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
    form.unconstrained_minimum(g, x_unc.data());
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

  detail::DualBounds bounds() const {
    return {lo.data(), hi.data(), equality.data(), x_unc.data()};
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

  static void invalid(QpSolution& s, ProblemDefect defect) {
    s.x().setZero();
    s.row_multipliers().setZero();
    s.bound_multipliers().setZero();
    s.active.clear();
    s.iterations = 0;
    s.objective = 0.0;
    s.primal_residual = 0.0;
    s.dual_residual = 0.0;
    s.defect = defect;
    s.status = QpStatus::invalid_problem;
  }

  // Copies the solution's entries for `dims` (no allocation: both hold at least dims).
  static void copy_solution(const QpSolution& from, QpSolution& to, QpDims dims) {
    to.resize(dims);
    to.x() = from.x();
    to.row_multipliers() = from.row_multipliers();
    to.bound_multipliers() = from.bound_multipliers();
    to.active.assign(from.active);
    to.status = from.status;
    to.iterations = from.iterations;
    to.objective = from.objective;
    to.primal_residual = from.primal_residual;
    to.dual_residual = from.dual_residual;
  }

  static void fail(const QpProblem& p, QpSolution& s, QpStatus status) {
    s.status = status;
    project_onto_bounds(p, s.x());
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
    if (!capacity.holds(p.dims())) {
      invalid(s, ProblemDefect{DefectKind::dims_exceed_capacity, -1, -1});
      return s.status;
    }
    // Compare H and C with the factored copies rather than trusting any flag. An unchanged H
    // keeps its factor (and its validation) even when C changed, as in a control loop where
    // only the constraint rows move. The elimination keeps its own copy of H (the whole QP's
    // form is not factored while its reduced QPs are solved).
    const bool elimination_same_hessian = reduced_solver != nullptr && elimination.same_hessian(p);
    // The factored H is the elimination's copy when both were taken from the same H: then one
    // comparison answers for both.
    const bool same_hessian =
        factors_valid &&
        ((elimination_same_hessian && factored_version == elimination.hessian_version()) ||
         form.same_hessian(p));
    const bool same_matrices = same_hessian && form.same_constraints(p);
    if (options.validate_problem) {
      DefectScope scope = DefectScope::all;
      if (same_matrices && validated) {
        scope = DefectScope::vectors;
      } else if ((same_hessian && validated) || elimination_same_hessian) {
        // The elimination copies H only after it passed this check (validation is fixed at
        // setup), so a copy equal to H is a validated one.
        scope = DefectScope::without_hessian;
      }
      const ProblemDefect defect =
          scope == DefectScope::all ? find_defect(p, capacity) : find_defect(p, scope);
      if (defect) {
        invalid(s, defect);
        return s.status;
      }
    }
    if (reduced_solver != nullptr) {
      if (solve_reduced(p, s, warm, elimination_same_hessian))
        return s.status;
      const int spent = reduced_solver->info.total_iterations;
      info = SolveInfo{};
      info.total_iterations = spent;
    }
    info.reused_hessian = same_hessian;
    info.reused_matrices = same_matrices;
    const int n = p.variables();
    if (!same_hessian) {
      factored_version = reduced_solver != nullptr && elimination.same_hessian(p)
                             ? elimination.hessian_version()
                             : -1;
      if (!refactor(p)) {
        invalid(s, ProblemDefect{});  // zero x and multipliers: there is no iterate yet
        fail(p, s, QpStatus::numerical_error);
        return s.status;
      }
    } else if (!info.reused_matrices) {
      dual.clear();  // the working set's factor belongs to the old C
      form.set_constraints(p);
    }
    info.proximal = semidefinite;
    const double eps = semidefinite ? settings.proximal_weight : 0.0;
    const bool warm_usable = warm != nullptr && warm->dims() == p.dims();
    // The proximal centre starts at the last solution when warm, else at 0.
    const bool warm_centre = semidefinite && warm_usable && last_x_valid && last_x_dims == p.dims();

    exact_bands = false;
    attempt(p, s, warm_usable ? warm : nullptr, warm_centre, eps);
    if (narrowed && s.status != QpStatus::solved) {
      // Midpoint equalities restrict the feasible set, so a verdict short of solved is only
      // given for the problem's own bands: solve again with the bands two-sided, keeping a
      // usable first answer unless the retry is solved (docs/solvers.md, "Narrow bands").
      // exact_bands never narrows, so this happens at most once.
      const bool keep = is_usable(s.status);
      const ActiveSet* start = warm_usable ? warm : nullptr;
      if (keep) {
        copy_solution(s, first, p.dims());
        start_from_multipliers(p, s);
        start = &retry_start;
      }
      exact_bands = true;
      dual.clear();  // its equality sides belong to the midpoints
      attempt(p, s, start, warm_centre, eps);
      if (keep && s.status != QpStatus::solved)
        copy_solution(first, s, p.dims());
    }
    if (is_usable(s.status)) {
      last_x.head(n) = s.x();
      last_x_valid = true;
      last_x_dims = p.dims();
    }
    return s.status;
  }

  // The retry's warm start from a usable midpoint answer: its working set, each midpoint
  // equality on the band edge its multiplier pushes against (a two-sided band would drop an
  // `equality` guess, and re-adding those rows one by one costs an iteration each).
  void start_from_multipliers(const QpProblem& p, const QpSolution& s) {
    retry_start.assign(s.active);
    const auto side_of = [](double multiplier) {
      return multiplier > 0.0   ? ActiveSide::upper
             : multiplier < 0.0 ? ActiveSide::lower
                                : ActiveSide::inactive;
    };
    for (int i = 0; i < p.rows(); ++i) {
      if (retry_start.row(i) == ActiveSide::equality && p.lbC()(i) < p.ubC()(i))
        retry_start.set_row(i, side_of(s.row_multipliers()(i)));
    }
    for (int j = 0; j < p.variables(); ++j) {
      if (retry_start.bound(j) == ActiveSide::equality && p.lb()(j) < p.ub()(j))
        retry_start.set_bound(j, side_of(s.bound_multipliers()(j)));
    }
  }

  // One solve from the current factors: the proximal outer loop (one pass for definite H)
  // around the dual iteration, then the solution and its judged status in s.
  void attempt(const QpProblem& p, QpSolution& s, const ActiveSet* warm, bool warm_centre,
               double eps) {
    const int n = p.variables();
    const int m = p.rows();
    if (warm_centre) {
      x_center.head(n) = last_x.head(n);
    } else if (semidefinite) {
      x_center.head(n).setZero();
    }
    const detail::DualSettings dual_settings{
        options.iteration_cap(p.dims(), settings.minimum_iteration_cap), options.primal_tolerance,
        settings.anti_cycling};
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
        } else if (info.reused_matrices && dual.matches(*warm, m, bounds())) {
          info.reused_working_set = true;  // keep the LDL' factor as it is
        } else {
          dual.load(*warm, form, bounds());
        }
      }
      // Later outer iterations continue from the working set and factor of the last one.
      outcome = dual.run(form, bounds(), dual_settings, iterations);
      info.outer_iterations = outer + 1;
      if (outcome != detail::DualOutcome::optimal)
        dual.update_primal(form, bounds());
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
    fill_solution(p, s, iterations);
    if (outcome == detail::DualOutcome::infeasible) {
      fail(p, s, QpStatus::infeasible);
      // The verdict rests on a rounded certificate. A point that meets every constraint
      // refutes it: the returned one, or the solution of the well-conditioned feasibility QP
      // (then the solve failed numerically).
      if (satisfies_constraints(p, s.x()) || feasible_point_found(p))
        s.status = QpStatus::numerical_error;
    } else if (outcome == detail::DualOutcome::iteration_limit) {
      fail(p, s, QpStatus::iteration_limit);
    } else {
      judge(p, s, converged);
    }
  }

  // True if x (inside [lb, ub]) meets every row of p to the primal tolerance (relative to the
  // row's norm, as the status is judged) or to the rounding of C(i, :) x itself, whichever is
  // larger: an infeasibility smaller than that rounding cannot be told from none.
  bool satisfies_constraints(const QpProblem& p, Eigen::Ref<const Eigen::VectorXd> xs) {
    const int m = p.rows();
    const int n = p.variables();
    const auto C = p.C();
    double* magnitude = row_magnitude.data();  // sum_j |C_ij x_j|
    for (int i = 0; i < m; ++i)
      magnitude[i] = 0.0;
    for (int j = 0; j < n; ++j) {
      const double xj = std::abs(xs[j]);
      for (int i = 0; i < m; ++i)
        magnitude[i] += std::abs(C(i, j)) * xj;
    }
    form.row_products(xs.data(), row_values.data());  // scaled C x
    const double rounding =
        settings.row_rounding * (n + 1) * std::numeric_limits<double>::epsilon();
    for (int i = 0; i < m; ++i) {
      const double violation = scaled_row_violation(p, i, row_values[i]);
      const double allowed =
          std::max(options.primal_tolerance, rounding * form.row_scale(i) * magnitude[i]);
      if (!(violation <= allowed))
        return false;
    }
    return true;
  }

  void fill_solution(const QpProblem& p, QpSolution& s, int iterations) {
    const int n = p.variables();
    const int m = p.rows();
    s.iterations = iterations;
    s.x() = x.head(n);
    auto y = s.row_multipliers();
    auto z = s.bound_multipliers();
    y.setZero();
    z.setZero();
    // The members' sign errors are taken here, in the one pass over them; residuals() reports them.
    multiplier_sign_error = 0.0;
    any_row_multiplier = false;
    for (int q = 0; q < dual.size(); ++q) {
      const int k = dual.constraint(q);
      const double mult = dual.multiplier(q);
      if (k < m) {
        y[k] = mult * form.row_scale(k);  // the dual works on the scaled row
        any_row_multiplier = true;
      } else {
        z[k - m] = mult;
      }
      if (dual.side(q) == detail::Side::upper)
        multiplier_sign_error = std::max(multiplier_sign_error, -mult);
      if (dual.side(q) == detail::Side::lower)
        multiplier_sign_error = std::max(multiplier_sign_error, mult);
    }
    dual.export_to(s.active, m);
    residuals(p, s, dual.values());
  }

  // Objective and residuals of s.x() with the multipliers in s, from the original data:
  // stationarity Hx + g + C'y + z, the multipliers' signs (taken by fill_solution()), and the
  // violations of C x and x against the problem's own bounds, absolute (reported) and relative
  // to max(1, |C(i, :)|) (judged). `values` holds the scaled C x of s.x() followed by s.x()
  // itself. One pass over the variables does everything per variable (the loops are a few
  // entries long, so their set-up is what a separate pass costs).
  void residuals(const QpProblem& p, QpSolution& s, const double* values) {
    const int n = p.variables();
    const int m = p.rows();
    const auto H = p.H();
    const auto C = p.C();
    const double* xs = s.x().data();
    const double* g = p.g().data();
    const double* lb = p.lb().data();
    const double* ub = p.ub().data();
    const double* y = s.row_multipliers().data();
    const double* z = s.bound_multipliers().data();
    const bool any_row = any_row_multiplier;
    const bool diagonal = form.diagonal();
    double objective = 0.0;
    double stationarity = 0.0;
    double primal = 0.0;  // the bounds' violations count the same absolute and scaled
    for (int j = 0; j < n; ++j) {
      const double hx = diagonal ? H(j, j) * xs[j] : detail::dot(&H.coeffRef(0, j), xs, n);
      objective += xs[j] * (0.5 * hx + g[j]);
      // C'y by C's contiguous columns: y is zero off the working set.
      double r = hx + (g[j] + z[j]);
      if (any_row)
        r += detail::dot(&C.coeffRef(0, j), y, m);
      stationarity = std::max(stationarity, std::abs(r));
      primal = std::max({primal, lb[j] - values[m + j], values[m + j] - ub[j]});
    }
    inside_bounds = !(primal > 0.0);  // so far only the bounds: x needs no projection
    double primal_scaled = primal;
    for (int i = 0; i < m; ++i) {
      // In the row's scaled units; unscaled (one division) only where the row is violated.
      const double violation = scaled_row_violation(p, i, values[i]);
      if (violation > 0.0) {
        primal = std::max(primal, violation / form.row_scale(i));
        primal_scaled = std::max(primal_scaled, violation);
      }
    }
    s.objective = objective;
    s.primal_residual = primal;
    scaled_primal_residual = primal_scaled;
    s.dual_residual = std::max(stationarity, multiplier_sign_error);
  }

  // A bound on x that is not in the working set is only held to the primal tolerance, so x can
  // leave [lb, ub] by rounding. QpStatus promises that the bounds hold for solved and
  // solved_inaccurate: project x onto them and recompute the residuals at the projected point
  // (the multipliers are kept), so the status judges the x that is returned.
  void project_and_recheck(const QpProblem& p, QpSolution& s) {
    if (inside_bounds)
      return;
    const int n = p.variables();
    const int m = p.rows();
    auto xs = s.x();
    bool moved = false;
    for (int j = 0; j < n; ++j) {
      const double clamped = std::clamp(xs[j], p.lb()(j), p.ub()(j));
      moved = moved || clamped != xs[j];
      xs[j] = clamped;
    }
    if (!moved)
      return;
    form.row_products(xs.data(), row_values.data());  // scaled C x
    for (int j = 0; j < n; ++j)
      row_values[m + j] = xs[j];
    residuals(p, s, row_values.data());
  }

  void judge(const QpProblem& p, QpSolution& s, bool converged) {
    const bool finite = all_finite(s.x().data(), p.variables()) && std::isfinite(s.dual_residual) &&
                        std::isfinite(s.objective);
    if (!finite) {
      fail(p, s, QpStatus::numerical_error);
      return;
    }
    project_and_recheck(p, s);
    const double pt = options.primal_tolerance;
    const double dt = options.dual_tolerance;
    const double primal = scaled_primal_residual;
    if (primal <= pt && s.dual_residual <= dt) {
      s.status = QpStatus::solved;
    } else if (primal <= settings.inaccurate_factor * pt &&
               s.dual_residual <= settings.inaccurate_factor * dt) {
      s.status = QpStatus::solved_inaccurate;
    } else {
      fail(p, s, converged ? QpStatus::numerical_error : QpStatus::iteration_limit);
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
  impl_->factors_valid = false;
}

}  // namespace hitask
