// The sparse interior-point backend: Mehrotra's predictor-corrector on the reduced
// (quasi-definite) KKT system
//
//   [ H + Sigma_x + dp I        C'          ] [dx]   [r1]
//   [ C                  -(D_c + dd I)      ] [dy] = [r2]
//
// factored by SuiteSparse LDL with an AMD ordering, which is computed once per sparsity pattern
// (sparse_ldl_ip_kkt.cpp).
// Equality rows have D_c = 0, an inequality row lbC <= C_i x <= ubC has a slack s_i = C_i x with
// the row's bounds and D_c = 1 / Sigma_s (its barrier weight, eliminated), a row without finite
// bounds and a fixed variable (lb = ub) are replaced by an identity row of the same pattern.
// Static regularization dp, dd makes every pivot nonzero; iterative refinement against the
// unregularized matrix takes its error out of each step.
#include "hitask/solvers/sparse_ldl_ip_solver.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "backend_factories.hpp"
#include "hitask/core/error.hpp"
#include "ipopt_nlopt_common.hpp"
#include "sparse_ldl_ip_impl.hpp"

namespace hitask {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
using detail::RowKind;
using detail::SparsePattern;
}  // namespace

void SparseLdlIpSolver::Impl::allocate(QpDims cap) {
  const int n = cap.variables;
  const int m = cap.rows;
  const int big = n + m;
  for (Eigen::VectorXd* vec :
       {&v,  &a,     &b,   &lo,  &hi,  &dv,   &da,     &db,     &dv_aff, &da_aff, &db_aff,
        &rd, &sigma, &rhs, &sol, &res, &corr, &backup, &v_last, &a_last, &b_last, &ccx}) {
    vec->setZero(big);
  }
  for (Eigen::VectorXd* vec : {&y, &dy, &rp, &cx, &row_scale, &y_last, &polished_y})
    vec->setZero(m);
  for (Eigen::VectorXd* vec : {&hx, &cty, &polished_x, &polished_z})
    vec->setZero(n);
  row_kind.assign(static_cast<std::size_t>(m), RowKind::free);
  fixed.assign(static_cast<std::size_t>(n), 0);
  has_lo.assign(static_cast<std::size_t>(big), 0);
  has_hi.assign(static_cast<std::size_t>(big), 0);
  masked.assign(static_cast<std::size_t>(big), 0);
  held.assign(static_cast<std::size_t>(big), 0);
  for (std::vector<int>* vec : {&lp, &parent, &lnz, &flag, &pat, &perm, &pinv, &kdiag})
    vec->assign(static_cast<std::size_t>(big + 1), 0);
  d.assign(static_cast<std::size_t>(big + 1), 0.0);
  ywork.assign(static_cast<std::size_t>(big + 1), 0.0);
  pattern = SparsePattern{};
}

// Residuals at the current iterate: rd (stationarity, N entries: x part and s part), rp (rows).
void SparseLdlIpSolver::Impl::residuals(const QpProblem& p) {
  const int n = pattern.n;
  const int m = pattern.m;
  cx.head(m).setZero();
  for (int j = 0; j < n; ++j) {
    double hj = 0.0;
    for (int k = pattern.hp[static_cast<std::size_t>(j)];
         k < pattern.hp[static_cast<std::size_t>(j) + 1]; ++k) {
      hj += hv[static_cast<std::size_t>(k)] * v(pattern.hi[static_cast<std::size_t>(k)]);
    }
    hx(j) = hj;
    double cj = 0.0;
    for (int k = pattern.cp[static_cast<std::size_t>(j)];
         k < pattern.cp[static_cast<std::size_t>(j) + 1]; ++k) {
      const int i = pattern.ci[static_cast<std::size_t>(k)];
      cj += cv[static_cast<std::size_t>(k)] * y(i);
      cx(i) += cv[static_cast<std::size_t>(k)] * v(j);
    }
    cty(j) = cj;
    rd(j) = fixed[static_cast<std::size_t>(j)] != 0 ? 0.0 : hj + p.g()(j) + cj - a(j) + b(j);
  }
  for (int i = 0; i < m; ++i) {
    switch (row_kind[static_cast<std::size_t>(i)]) {
      case RowKind::equality:
        rp(i) = cx(i) - lo(n + i);
        rd(n + i) = 0.0;
        break;
      case RowKind::inequality:
        rp(i) = cx(i) - v(n + i);
        rd(n + i) = -y(i) - a(n + i) + b(n + i);
        break;
      case RowKind::free:
        rp(i) = 0.0;
        rd(n + i) = 0.0;
        break;
    }
  }
}

// Average complementarity at v + step dv (multipliers + step d), or at the iterate.
double SparseLdlIpSolver::Impl::complementarity(double step, bool with_direction) const {
  const int big = pattern.n + pattern.m;
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < big; ++k) {
    const double vk = with_direction ? v(k) + step * dv(k) : v(k);
    if (has_lo[static_cast<std::size_t>(k)] != 0) {
      sum += (vk - lo(k)) * (with_direction ? a(k) + step * da(k) : a(k));
      ++count;
    }
    if (has_hi[static_cast<std::size_t>(k)] != 0) {
      sum += (hi(k) - vk) * (with_direction ? b(k) + step * db(k) : b(k));
      ++count;
    }
  }
  return count == 0 ? 0.0 : sum / count;
}

// Largest step in (0, 1] along (dv, da, db) keeping slacks and multipliers nonnegative.
double SparseLdlIpSolver::Impl::max_step() const {
  const int big = pattern.n + pattern.m;
  double step = 1.0;
  for (int k = 0; k < big; ++k) {
    if (has_lo[static_cast<std::size_t>(k)] != 0) {
      if (dv(k) < 0.0)
        step = std::min(step, -(v(k) - lo(k)) / dv(k));
      if (da(k) < 0.0)
        step = std::min(step, -a(k) / da(k));
    }
    if (has_hi[static_cast<std::size_t>(k)] != 0) {
      if (dv(k) > 0.0)
        step = std::min(step, (hi(k) - v(k)) / dv(k));
      if (db(k) < 0.0)
        step = std::min(step, -b(k) / db(k));
    }
  }
  return step;
}

// A Farkas certificate of primal infeasibility in the last step's change of the multipliers
// (dy, db - da): on an infeasible problem the multipliers diverge along a direction (y, z) with
// C'y + z = 0 and sum(ubC y+ + lbC y- + ub z+ + lb z-) < 0, which proves that no point meets
// the constraints. Checked, normalized to |(y, z)|_inf = 1, with margins (see the settings),
// once the multipliers themselves exceed certificate_multiplier times the scale. No allocation.
bool SparseLdlIpSolver::Impl::certificate(const QpProblem& p) {
  const int n = pattern.n;
  const int m = pattern.m;
  double size = y.head(m).lpNorm<Eigen::Infinity>();
  double norm = dy.head(m).lpNorm<Eigen::Infinity>();
  for (int j = 0; j < n; ++j) {
    if (fixed[static_cast<std::size_t>(j)] == 0) {
      size = std::max(size, std::abs(b(j) - a(j)));
      norm = std::max(norm, std::abs(db(j) - da(j)));
    }
  }
  if (!(size > settings.certificate_multiplier * scale) || !std::isfinite(size) || !(norm > 0.0) ||
      !std::isfinite(norm))
    return false;
  const double zero = settings.certificate_zero;
  const auto side = [&](double mult, double low, double high) {
    if (mult > zero)
      return high == kInf ? kInf : mult * high;
    if (mult < -zero)
      return low == -kInf ? kInf : mult * low;
    return (std::isfinite(high) ? std::max(mult, 0.0) * high : 0.0) +
           (std::isfinite(low) ? std::min(mult, 0.0) * low : 0.0);
  };
  double support = 0.0;
  for (int i = 0; i < m; ++i) {
    if (row_kind[static_cast<std::size_t>(i)] == RowKind::free)
      continue;
    support += side(dy(i) / norm, p.lbC()(i), p.ubC()(i));
  }
  double stationarity = 0.0;
  for (int j = 0; j < n; ++j) {
    double cty_j = 0.0;
    for (int k = pattern.cp[static_cast<std::size_t>(j)];
         k < pattern.cp[static_cast<std::size_t>(j) + 1]; ++k) {
      cty_j += cv[static_cast<std::size_t>(k)] * dy(pattern.ci[static_cast<std::size_t>(k)]);
    }
    cty_j /= norm;
    if (fixed[static_cast<std::size_t>(j)] != 0) {
      support += side(-cty_j, p.lb()(j), p.ub()(j));  // z_j = -(C'y)_j
      continue;
    }
    const double zj = (db(j) - da(j)) / norm;
    stationarity = std::max(stationarity, std::abs(cty_j + zj));
    support += side(zj, p.lb()(j), p.ub()(j));
  }
  return stationarity <= settings.certificate_stationarity * scale &&
         support <= -settings.certificate_gap * scale;
}

// The iteration as named steps; each is below, in this order.
QpStatus SparseLdlIpSolver::Impl::run(const QpProblem& p, QpSolution& solution) {
  classify(p);
  if (!pattern_holds(p)) {  // analysed once per pattern
    extract_pattern(p);
    analyse();
  }
  fill_values(p);
  measure_scale(p);
  start();
  iteration = 0;
  const QpStatus status = iterate(p);
  solution.iterations = iteration;
  return answer(p, solution, status);
}

// Fixed variables, row kinds (equality, inequality, free) and the finite bounds of v = [x; s].
void SparseLdlIpSolver::Impl::classify(const QpProblem& p) {
  const int n = p.variables();
  const int m = p.rows();
  for (int j = 0; j < n; ++j) {
    const double l = p.lb()(j);
    const double u = p.ub()(j);
    const bool fix = l == u;
    fixed[static_cast<std::size_t>(j)] = fix ? 1 : 0;
    masked[static_cast<std::size_t>(j)] = fix ? 1 : 0;
    lo(j) = l;
    hi(j) = u;
    has_lo[static_cast<std::size_t>(j)] = !fix && std::isfinite(l) ? 1 : 0;
    has_hi[static_cast<std::size_t>(j)] = !fix && std::isfinite(u) ? 1 : 0;
  }
  for (int i = 0; i < m; ++i) {
    const double l = p.lbC()(i);
    const double u = p.ubC()(i);
    RowKind kind = RowKind::inequality;
    if (l == u) {
      kind = RowKind::equality;
    } else if (!std::isfinite(l) && !std::isfinite(u)) {
      kind = RowKind::free;
    }
    row_kind[static_cast<std::size_t>(i)] = kind;
    masked[static_cast<std::size_t>(n + i)] = kind == RowKind::free ? 1 : 0;
    lo(n + i) = l;
    hi(n + i) = u;
    const bool ineq = kind == RowKind::inequality;
    has_lo[static_cast<std::size_t>(n + i)] = ineq && std::isfinite(l) ? 1 : 0;
    has_hi[static_cast<std::size_t>(n + i)] = ineq && std::isfinite(u) ? 1 : 0;
  }
}

// The problem's scale, as in kkt_residuals (1 + its largest entry), and what is relative to it:
// the regularization, the cap on a row's weight, each row's norm for its primal target.
void SparseLdlIpSolver::Impl::measure_scale(const QpProblem& p) {
  const int n = pattern.n;
  const int m = pattern.m;
  double largest = 0.0;
  const auto finite_abs = [](double value) { return std::isfinite(value) ? std::abs(value) : 0.0; };
  for (double value : hv)
    largest = std::max(largest, std::abs(value));
  for (double value : cv)
    largest = std::max(largest, std::abs(value));
  for (int j = 0; j < n; ++j)
    largest = std::max({largest, std::abs(p.g()(j)), finite_abs(lo(j)), finite_abs(hi(j))});
  for (int i = 0; i < m; ++i)
    largest = std::max({largest, finite_abs(lo(n + i)), finite_abs(hi(n + i))});
  scale = 1.0 + largest;
  base_delta_p = settings.primal_regularization * scale;
  base_delta_d = settings.dual_regularization * scale;
  max_weight = settings.max_row_weight * scale;
  // Rows: each to its own norm (QpOptions: relative to max(1, |C_i|)), so that a row of large
  // entries does not loosen the target of the unit rows beside it (a frozen band is two
  // tolerances wide).
  row_scale.head(m).setOnes();
  for (std::size_t k = 0; k < pattern.ci.size(); ++k) {
    const int i = pattern.ci[k];
    row_scale(i) = std::max(row_scale(i), std::abs(cv[k]));
  }
}

// The starting point: every variable pushed inside its finite bounds, every multiplier centred.
void SparseLdlIpSolver::Impl::start() {
  const int n = pattern.n;
  const int m = pattern.m;
  const int big = n + m;
  const SparseLdlIpSettings& s = settings;
  const auto push_inside = [&](int k, double value) {
    const double l = lo(k);
    const double u = hi(k);
    const bool fl = has_lo[static_cast<std::size_t>(k)] != 0;
    const bool fu = has_hi[static_cast<std::size_t>(k)] != 0;
    if (fl && fu) {
      const double pl = std::min(s.bound_push * std::max(1.0, std::abs(l)), 0.5 * (u - l));
      const double pu = std::min(s.bound_push * std::max(1.0, std::abs(u)), 0.5 * (u - l));
      if (u - l <= pl + pu)
        return l + 0.5 * (u - l);
      return std::clamp(value, l + pl, u - pu);
    }
    if (fl)
      return std::max(value, l + s.bound_push * std::max(1.0, std::abs(l)));
    if (fu)
      return std::min(value, u - s.bound_push * std::max(1.0, std::abs(u)));
    return value;
  };
  for (int j = 0; j < n; ++j)
    v(j) = fixed[static_cast<std::size_t>(j)] != 0 ? lo(j) : push_inside(j, 0.0);
  cx.head(m).setZero();
  for (int j = 0; j < n; ++j) {
    for (int k = pattern.cp[static_cast<std::size_t>(j)];
         k < pattern.cp[static_cast<std::size_t>(j) + 1]; ++k) {
      cx(pattern.ci[static_cast<std::size_t>(k)]) += cv[static_cast<std::size_t>(k)] * v(j);
    }
  }
  for (int i = 0; i < m; ++i) {
    v(n + i) = row_kind[static_cast<std::size_t>(i)] == RowKind::inequality
                   ? push_inside(n + i, cx(i))
                   : 0.0;
  }
  // Centred: every complementarity product starts at initial_multiplier.
  for (int k = 0; k < big; ++k) {
    a(k) = has_lo[static_cast<std::size_t>(k)] != 0 ? s.initial_multiplier / (v(k) - lo(k)) : 0.0;
    b(k) = has_hi[static_cast<std::size_t>(k)] != 0 ? s.initial_multiplier / (hi(k) - v(k)) : 0.0;
  }
  y.head(m).setZero();
}

// One Newton system for the complementarity target `target` (with Mehrotra's second-order
// terms dv_aff * da_aff when corrected), on the current factor, solved into (dv, da, db, dy).
void SparseLdlIpSolver::Impl::newton(double target, bool corrected) {
  const int n = pattern.n;
  const int m = pattern.m;
  const int big = n + m;
  // rhs_v = -rd + [(target - cl)/p - a] - [(target - cu)/q - b]
  for (int k = 0; k < big; ++k) {
    double r = -rd(k);
    if (has_lo[static_cast<std::size_t>(k)] != 0) {
      const double cl = corrected ? dv_aff(k) * da_aff(k) : 0.0;
      r += (target - cl) / (v(k) - lo(k)) - a(k);
    }
    if (has_hi[static_cast<std::size_t>(k)] != 0) {
      const double cu = corrected ? -dv_aff(k) * db_aff(k) : 0.0;
      r -= (target - cu) / (hi(k) - v(k)) - b(k);
    }
    corr(k) = r;  // the rhs of the unreduced system
  }
  for (int j = 0; j < n; ++j)
    rhs(j) = fixed[static_cast<std::size_t>(j)] != 0 ? 0.0 : corr(j);
  for (int i = 0; i < m; ++i) {
    switch (row_kind[static_cast<std::size_t>(i)]) {
      case RowKind::equality:
        rhs(n + i) = -rp(i);
        break;
      case RowKind::inequality:
        rhs(n + i) = -rp(i) + std::min(1.0 / sigma(n + i), max_weight) * corr(n + i);
        break;
      case RowKind::free:
        rhs(n + i) = 0.0;
        break;
    }
  }
  solve_kkt();
  for (int j = 0; j < n; ++j)
    dv(j) = fixed[static_cast<std::size_t>(j)] != 0 ? 0.0 : sol(j);
  for (int i = 0; i < m; ++i) {
    const bool ineq = row_kind[static_cast<std::size_t>(i)] == RowKind::inequality;
    dy(i) = row_kind[static_cast<std::size_t>(i)] == RowKind::free ? 0.0 : sol(n + i);
    dv(n + i) = ineq ? std::min(1.0 / sigma(n + i), max_weight) * (corr(n + i) + dy(i)) : 0.0;
  }
  for (int k = 0; k < big; ++k) {
    da(k) = 0.0;
    db(k) = 0.0;
    if (has_lo[static_cast<std::size_t>(k)] != 0) {
      const double cl = corrected ? dv_aff(k) * da_aff(k) : 0.0;
      da(k) = (target - cl - a(k) * dv(k)) / (v(k) - lo(k)) - a(k);
    }
    if (has_hi[static_cast<std::size_t>(k)] != 0) {
      const double cu = corrected ? -dv_aff(k) * db_aff(k) : 0.0;
      db(k) = (target - cu + b(k) * dv(k)) / (hi(k) - v(k)) - b(k);
    }
  }
}

// Mehrotra's predictor-corrector until the targets are met or a stop applies; the status it
// ends with (judged again by answer()).
QpStatus SparseLdlIpSolver::Impl::iterate(const QpProblem& p) {
  const int n = pattern.n;
  const int m = pattern.m;
  const int big = n + m;
  const SparseLdlIpSettings& s = settings;
  const int cap = options.iteration_cap(p.dims(), s.minimum_iterations);
  const double primal_target = s.termination_margin * options.primal_tolerance;
  const double dual_target = s.termination_margin * options.dual_tolerance * scale;
  const double mu_target = s.complementarity_factor * options.dual_tolerance * scale;
  int stalled = 0;
  int primal_stalled = 0;
  double last_primal = kInf;
  for (;; ++iteration) {
    residuals(p);
    const double primal = rp.head(m).cwiseQuotient(row_scale.head(m)).lpNorm<Eigen::Infinity>();
    const double dual = rd.head(big).lpNorm<Eigen::Infinity>();
    const double mu = complementarity(0.0, false);
    if (!std::isfinite(primal) || !std::isfinite(dual) || !std::isfinite(mu)) {
      // A slack below the rounding of its bound (v - lo = 0) ends in a division by zero: back
      // to the last finite iterate, which is judged below.
      if (iteration > 0) {
        v.head(big) = v_last.head(big);
        a.head(big) = a_last.head(big);
        b.head(big) = b_last.head(big);
        y.head(m) = y_last.head(m);
      }
      return QpStatus::numerical_error;
    }
    if (primal <= primal_target && dual <= dual_target && mu <= mu_target) {
      return QpStatus::solved;
    }
    // Dual and complementarity at their targets while the rows no longer improve (rounding
    // of narrow bands): stop and let the residuals judge the point.
    primal_stalled = dual <= dual_target && mu <= mu_target && primal > 0.5 * last_primal
                         ? primal_stalled + 1
                         : 0;
    last_primal = std::min(last_primal, primal);
    if (primal_stalled >= s.stall_iterations) {
      return QpStatus::numerical_error;
    }
    if (iteration >= cap) {
      return QpStatus::iteration_limit;
    }
    if (v.head(big).lpNorm<Eigen::Infinity>() > s.divergence ||
        std::max({a.head(big).lpNorm<Eigen::Infinity>(), b.head(big).lpNorm<Eigen::Infinity>(),
                  y.head(m).lpNorm<Eigen::Infinity>()}) > s.divergence) {
      return QpStatus::numerical_error;
    }

    // --- KKT diagonal ----------------------------------------------------------------------
    for (int k = 0; k < big; ++k) {
      double sk = 0.0;
      if (has_lo[static_cast<std::size_t>(k)] != 0)
        sk += a(k) / (v(k) - lo(k));
      if (has_hi[static_cast<std::size_t>(k)] != 0)
        sk += b(k) / (hi(k) - v(k));
      sigma(k) = sk;
    }
    if (!factor_regularized(Diagonal::iteration))
      return QpStatus::numerical_error;

    // Predictor (affine scaling), then Mehrotra's centered corrector.
    newton(0.0, false);
    const double step_aff = max_step();
    double sigma_c = 0.0;
    if (mu > 0.0) {
      const double mu_aff = complementarity(step_aff, true);
      sigma_c =
          std::min(s.max_centering, std::pow(std::max(mu_aff, 0.0) / mu, s.centering_exponent));
    }
    dv_aff.head(big) = dv.head(big);
    da_aff.head(big) = da.head(big);
    db_aff.head(big) = db.head(big);
    newton(sigma_c * mu, true);
    const double step = std::min(1.0, s.step_to_boundary * max_step());
    if (!std::isfinite(step) || !(step > 0.0)) {
      return QpStatus::numerical_error;
    }
    v_last.head(big) = v.head(big);
    a_last.head(big) = a.head(big);
    b_last.head(big) = b.head(big);
    y_last.head(m) = y.head(m);
    v.head(big) += step * dv.head(big);
    a.head(big) += step * da.head(big);
    b.head(big) += step * db.head(big);
    y.head(m) += step * dy.head(m);
    if (certificate(p)) {
      statistics.certificate = true;
      ++iteration;
      return QpStatus::infeasible;
    }
    stalled = step < s.stall_step ? stalled + 1 : 0;
    if (stalled >= s.stall_iterations) {
      return QpStatus::numerical_error;
    }
  }
}

// The answer in QpSolution's convention, polished where that settles, judged on the problem as
// given.
QpStatus SparseLdlIpSolver::Impl::answer(const QpProblem& p, QpSolution& solution,
                                         QpStatus status) {
  const int n = pattern.n;
  const int m = pattern.m;
  auto x = solution.x();
  x = v.head(n);
  for (int i = 0; i < m; ++i)
    solution.row_multipliers()(i) =
        row_kind[static_cast<std::size_t>(i)] == RowKind::free ? 0.0 : y(i);
  residuals(p);  // hx, cty at the final point
  for (int j = 0; j < n; ++j) {
    solution.bound_multipliers()(j) =
        fixed[static_cast<std::size_t>(j)] != 0 ? -(hx(j) + p.g()(j) + cty(j)) : b(j) - a(j);
  }
  const bool finite = x.allFinite() && solution.row_multipliers().allFinite() &&
                      solution.bound_multipliers().allFinite();
  // Judged on the problem as given, like the library backends: within the tolerances (times
  // the scale) solved, within 1e3 times them solved_inaccurate. An iteration that stopped
  // early (stalled, a failed factorization, the cap) is judged the same way: its point may
  // already meet the tolerances; if not, its status stands. A polished point (the exact
  // solution on the active set) is judged first and kept unless the iteration's is better.
  if (finite && status != QpStatus::infeasible) {
    bool polished = settings.polish_passes > 0 && polish(p);
    if (polished)
      swap_answer(solution);
    double worst =
        detail::judged_worst(detail::finish_solution(p, options, solution, ccx), options);
    if (polished && worst > 1.0) {
      swap_answer(solution);  // the iteration's answer, judged
      const double iterate =
          detail::judged_worst(detail::finish_solution(p, options, solution, ccx), options);
      if (iterate < worst) {
        worst = iterate;
        polished = false;
      } else {
        swap_answer(solution);
        detail::finish_solution(p, options, solution, ccx);
      }
    }
    statistics.polished = polished;
    if (worst <= 1.0) {
      status = QpStatus::solved;
    } else if (worst <= 1e3 && status != QpStatus::iteration_limit) {
      status = QpStatus::solved_inaccurate;
    } else if (status == QpStatus::solved) {
      status = QpStatus::numerical_error;
    }
  } else if (!finite) {
    status = status == QpStatus::infeasible ? status : QpStatus::numerical_error;
  }
  if (!is_usable(status)) {
    detail::sanitize_failed_point(p, solution);
    detail::finish_solution(p, options, solution, ccx);
  }
  solution.status = status;
  return status;
}

// --- the public class ------------------------------------------------------------------------

SparseLdlIpSolver::SparseLdlIpSolver(const SparseLdlIpSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  settings.validate();
  impl_->settings = settings;
}

SparseLdlIpSolver::~SparseLdlIpSolver() = default;

void SparseLdlIpSolver::setup(QpDims capacity, const QpOptions& options) {
  options.validate();
  if (capacity.variables < 0 || capacity.rows < 0)
    throw InvalidArgument("sparse_ldl_ip backend: capacity must be non-negative");
  impl_->options = options;
  impl_->capacity = capacity;
  impl_->configured = false;
  impl_->allocate(capacity);
  impl_->statistics = SparseLdlIpStatistics{};
  impl_->configured = true;
}

QpStatus SparseLdlIpSolver::solve(const QpProblem& problem, QpSolution& solution,
                                  const ActiveSet*) noexcept {
  Impl& im = *impl_;
  try {
    if (!im.configured) {
      solution.status = QpStatus::numerical_error;  // setup() was not called
      return solution.status;
    }
    if (!detail::accept_problem(problem, im.capacity, im.options, solution, takes_sparse()))
      return solution.status;
    const int analyses = im.statistics.analyses;
    im.statistics = SparseLdlIpStatistics{};
    im.statistics.analyses = analyses;
    im.statistics.kkt_nonzeros = static_cast<int>(im.kx.size());
    im.statistics.factor_nonzeros = im.pattern.n >= 0 ? static_cast<int>(im.li.size()) : 0;
    if (detail::all_variables_fixed(problem))
      return detail::solve_all_fixed(problem, im.options, solution, im.ccx);
    return im.run(problem, solution);
  } catch (...) {
    // Only a re-analysis allocates (a new pattern); out of memory there ends here.
    im.pattern = SparsePattern{};
    return detail::fail_after_exception(problem, solution);
  }
}

QpDims SparseLdlIpSolver::capacity() const noexcept {
  return impl_->capacity;
}

std::unique_ptr<QpBackend> SparseLdlIpSolver::fresh_instance() const {
  return std::make_unique<SparseLdlIpSolver>(impl_->settings);
}

const SparseLdlIpSettings& SparseLdlIpSolver::settings() const noexcept {
  return impl_->settings;
}

const SparseLdlIpStatistics& SparseLdlIpSolver::statistics() const noexcept {
  return impl_->statistics;
}

bool SparseLdlIpSolver::available() noexcept {
  return true;
}

namespace detail {

const bool kSparseLdlIpAvailable = true;

std::unique_ptr<QpBackend> make_sparse_ldl_ip_backend() {
  return std::make_unique<SparseLdlIpSolver>();
}

}  // namespace detail
}  // namespace hitask
