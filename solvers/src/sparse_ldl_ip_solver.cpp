// The sparse interior-point backend: Mehrotra's predictor-corrector on the reduced
// (quasi-definite) KKT system
//
//   [ H + Sigma_x + dp I        C'          ] [dx]   [r1]
//   [ C                  -(D_c + dd I)      ] [dy] = [r2]
//
// factored by SuiteSparse LDL with an AMD ordering, which is computed once per sparsity pattern.
// Equality rows have D_c = 0, an inequality row lbC <= C_i x <= ubC has a slack s_i = C_i x with
// the row's bounds and D_c = 1 / Sigma_s (its barrier weight, eliminated), a row without finite
// bounds and a fixed variable (lb = ub) are replaced by an identity row of the same pattern.
// Static regularization dp, dd makes every pivot nonzero; iterative refinement against the
// unregularized matrix takes its error out of each step.
#include "hitask/solvers/sparse_ldl_ip_solver.hpp"

// The C headers of SuiteSparse; only this file sees them. ldl.h has no extern "C" of its own.
#include <suitesparse/amd.h>
extern "C" {
#include <suitesparse/ldl.h>
}

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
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
        &rd, &sigma, &rhs, &sol, &res, &corr, &backup, &v_last, &a_last, &b_last}) {
    vec->setZero(big);
  }
  for (Eigen::VectorXd* vec : {&y, &dy, &rp, &cx, &ccx, &row_scale, &y_last, &polished_y})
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

// True if every nonzero of the problem's H (upper triangle) and C lies in the stored pattern,
// which then serves (explicit zeros are harmless to the factorization). No allocation.
bool SparseLdlIpSolver::Impl::pattern_holds(const QpProblem& p) const {
  const int n = p.variables();
  if (n != pattern.n || p.rows() != pattern.m)
    return false;
  const auto H = p.H();
  const auto C = p.C();
  for (int j = 0; j < n; ++j) {
    int k = pattern.hp[static_cast<std::size_t>(j)];
    const int end = pattern.hp[static_cast<std::size_t>(j) + 1];
    for (int i = 0; i < j; ++i) {
      if (H(i, j) == 0.0)
        continue;
      while (k < end && pattern.hi[static_cast<std::size_t>(k)] < i)
        ++k;
      if (k == end || pattern.hi[static_cast<std::size_t>(k)] != i)
        return false;
    }
    k = pattern.cp[static_cast<std::size_t>(j)];
    const int cend = pattern.cp[static_cast<std::size_t>(j) + 1];
    for (int i = 0; i < p.rows(); ++i) {
      if (C(i, j) == 0.0)
        continue;
      while (k < cend && pattern.ci[static_cast<std::size_t>(k)] < i)
        ++k;
      if (k == cend || pattern.ci[static_cast<std::size_t>(k)] != i)
        return false;
    }
  }
  return true;
}

// The pattern of the dense storage: H's nonzeros off the diagonal (taken from its upper
// triangle, mirrored), the whole diagonal, and C's nonzeros. Allocates.
void SparseLdlIpSolver::Impl::extract_pattern(const QpProblem& p) {
  const int n = p.variables();
  const int m = p.rows();
  const auto H = p.H();
  const auto C = p.C();
  pattern.n = n;
  pattern.m = m;
  // Upper-triangle nonzeros per column, then mirrored: column j holds rows i < j with
  // H(i, j) != 0, j itself, and rows i > j with H(j, i) != 0.
  std::vector<int> count(static_cast<std::size_t>(n), 1);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      if (H(i, j) != 0.0) {
        ++count[static_cast<std::size_t>(i)];
        ++count[static_cast<std::size_t>(j)];
      }
    }
  }
  pattern.hp.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int j = 0; j < n; ++j)
    pattern.hp[static_cast<std::size_t>(j) + 1] =
        pattern.hp[static_cast<std::size_t>(j)] + count[static_cast<std::size_t>(j)];
  pattern.hi.assign(static_cast<std::size_t>(pattern.hp.back()), 0);
  std::vector<int> next(pattern.hp.begin(), pattern.hp.end() - 1);
  // Columns in order: for column j, rows i < j arrive from the upper triangle of column j and
  // rows i > j from the upper triangle of later columns, so each column comes out sorted when
  // entries are placed column by column with j's diagonal between them.
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      if (H(i, j) != 0.0)
        pattern.hi[static_cast<std::size_t>(next[static_cast<std::size_t>(j)]++)] = i;
    }
    pattern.hi[static_cast<std::size_t>(next[static_cast<std::size_t>(j)]++)] = j;
    for (int i = 0; i < j; ++i) {
      if (H(i, j) != 0.0)
        pattern.hi[static_cast<std::size_t>(next[static_cast<std::size_t>(i)]++)] = j;
    }
  }
  pattern.cp.assign(static_cast<std::size_t>(n) + 1, 0);
  pattern.ci.clear();
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      if (C(i, j) != 0.0)
        pattern.ci.push_back(i);
    }
    pattern.cp[static_cast<std::size_t>(j) + 1] = static_cast<int>(pattern.ci.size());
  }
  hv.assign(pattern.hi.size(), 0.0);
  cv.assign(pattern.ci.size(), 0.0);
}

// The KKT pattern from the problem's pattern, its AMD ordering and the symbolic factorization.
// Allocates; runs once per pattern.
void SparseLdlIpSolver::Impl::analyse() {
  const int n = pattern.n;
  const int m = pattern.m;
  const int big = n + m;
  // Column j < n: H's column, then C's column (rows n + i). Column n + i: C's row i (rows j),
  // then the diagonal. Both come out sorted.
  std::vector<int> row_count(static_cast<std::size_t>(m), 0);
  for (int k : pattern.ci)
    ++row_count[static_cast<std::size_t>(k)];
  kp.assign(static_cast<std::size_t>(big) + 1, 0);
  for (int j = 0; j < n; ++j) {
    kp[static_cast<std::size_t>(j) + 1] =
        kp[static_cast<std::size_t>(j)] +
        (pattern.hp[static_cast<std::size_t>(j) + 1] - pattern.hp[static_cast<std::size_t>(j)]) +
        (pattern.cp[static_cast<std::size_t>(j) + 1] - pattern.cp[static_cast<std::size_t>(j)]);
  }
  for (int i = 0; i < m; ++i) {
    kp[static_cast<std::size_t>(n + i) + 1] =
        kp[static_cast<std::size_t>(n + i)] + row_count[static_cast<std::size_t>(i)] + 1;
  }
  const auto nnz = static_cast<std::size_t>(kp.back());
  ki.assign(nnz, 0);
  ksrc.assign(nnz, -1);
  kx.assign(nnz, 0.0);
  std::vector<int> next(kp.begin() + n, kp.end() - 1);  // fill positions of the row columns
  for (int j = 0; j < n; ++j) {
    int at = kp[static_cast<std::size_t>(j)];
    for (int k = pattern.hp[static_cast<std::size_t>(j)];
         k < pattern.hp[static_cast<std::size_t>(j) + 1]; ++k) {
      ki[static_cast<std::size_t>(at)] = pattern.hi[static_cast<std::size_t>(k)];
      ksrc[static_cast<std::size_t>(at)] = k;
      if (pattern.hi[static_cast<std::size_t>(k)] == j)
        kdiag[static_cast<std::size_t>(j)] = at;
      ++at;
    }
    for (int k = pattern.cp[static_cast<std::size_t>(j)];
         k < pattern.cp[static_cast<std::size_t>(j) + 1]; ++k) {
      const int i = pattern.ci[static_cast<std::size_t>(k)];
      ki[static_cast<std::size_t>(at)] = n + i;
      ksrc[static_cast<std::size_t>(at)] = -(k + 2);
      ++at;
      const int slot = next[static_cast<std::size_t>(i)]++;
      ki[static_cast<std::size_t>(slot)] = j;
      ksrc[static_cast<std::size_t>(slot)] = -(k + 2);
    }
  }
  for (int i = 0; i < m; ++i) {
    const int slot = next[static_cast<std::size_t>(i)];
    ki[static_cast<std::size_t>(slot)] = n + i;
    ksrc[static_cast<std::size_t>(slot)] = -1;
    kdiag[static_cast<std::size_t>(n + i)] = slot;
  }

  double control[AMD_CONTROL];
  double info[AMD_INFO];
  amd_defaults(control);
  const int amd = amd_order(big, kp.data(), ki.data(), perm.data(), control, info);
  if (amd != AMD_OK && amd != AMD_OK_BUT_JUMBLED) {
    // Out of memory or an invalid matrix (a bug): the identity order still factors correctly.
    std::iota(perm.begin(), perm.begin() + big, 0);
  }
  ldl_symbolic(big, kp.data(), ki.data(), lp.data(), parent.data(), lnz.data(), flag.data(),
               perm.data(), pinv.data());
  li.assign(static_cast<std::size_t>(std::max(lp[static_cast<std::size_t>(big)], 1)), 0);
  lx.assign(li.size(), 0.0);
  ++statistics.analyses;
  statistics.kkt_nonzeros = static_cast<int>(nnz);
  statistics.factor_nonzeros = lp[static_cast<std::size_t>(big)];
}

// Values of H and C on the stored pattern (H symmetric: each entry read from the upper
// triangle) and the KKT matrix's off-diagonal part, masked for fixed variables and free rows.
// No allocation.
void SparseLdlIpSolver::Impl::fill_values(const QpProblem& p) {
  const int n = pattern.n;
  const auto H = p.H();
  const auto C = p.C();
  for (int j = 0; j < n; ++j) {
    for (int k = pattern.hp[static_cast<std::size_t>(j)];
         k < pattern.hp[static_cast<std::size_t>(j) + 1]; ++k) {
      const int i = pattern.hi[static_cast<std::size_t>(k)];
      hv[static_cast<std::size_t>(k)] = i <= j ? H(i, j) : H(j, i);
    }
    for (int k = pattern.cp[static_cast<std::size_t>(j)];
         k < pattern.cp[static_cast<std::size_t>(j) + 1]; ++k) {
      cv[static_cast<std::size_t>(k)] = C(pattern.ci[static_cast<std::size_t>(k)], j);
    }
  }
  const int big = n + pattern.m;
  for (int col = 0; col < big; ++col) {
    for (int k = kp[static_cast<std::size_t>(col)]; k < kp[static_cast<std::size_t>(col) + 1];
         ++k) {
      const int row = ki[static_cast<std::size_t>(k)];
      const int src = ksrc[static_cast<std::size_t>(k)];
      double value = 0.0;
      if (src >= 0) {
        value = hv[static_cast<std::size_t>(src)];
      } else if (src <= -2) {
        value = cv[static_cast<std::size_t>(-(src + 2))];
      }
      if (row != col && (masked[static_cast<std::size_t>(row)] != 0 ||
                         masked[static_cast<std::size_t>(col)] != 0))
        value = 0.0;
      kx[static_cast<std::size_t>(k)] = value;
    }
  }
}

// The diagonal of the KKT matrix from sigma (the barrier weights) and the regularization.
void SparseLdlIpSolver::Impl::set_diagonal(double max_weight) {
  const int n = pattern.n;
  for (int j = 0; j < n; ++j) {
    const auto at = static_cast<std::size_t>(kdiag[static_cast<std::size_t>(j)]);
    kx[at] = fixed[static_cast<std::size_t>(j)] != 0
                 ? 1.0
                 : hv[static_cast<std::size_t>(ksrc[at])] + sigma(j) + delta_p;
  }
  for (int i = 0; i < pattern.m; ++i) {
    const auto at = static_cast<std::size_t>(kdiag[static_cast<std::size_t>(n + i)]);
    switch (row_kind[static_cast<std::size_t>(i)]) {
      case RowKind::equality:
        kx[at] = -delta_d;
        break;
      case RowKind::inequality:
        kx[at] = -(std::min(1.0 / sigma(n + i), max_weight) + delta_d);
        break;
      case RowKind::free:
        kx[at] = -1.0;
        break;
    }
  }
}

// Numeric factorization of the current kx (its diagonal set by the caller). False if a pivot
// is zero or not finite. No allocation.
bool SparseLdlIpSolver::Impl::factor() {
  const int big = pattern.n + pattern.m;
  ++statistics.factorizations;
  const int done = ldl_numeric(big, kp.data(), ki.data(), kx.data(), lp.data(), parent.data(),
                               lnz.data(), li.data(), lx.data(), d.data(), ywork.data(), pat.data(),
                               flag.data(), perm.data(), pinv.data());
  if (done != big)
    return false;
  for (int k = 0; k < big; ++k) {
    if (!std::isfinite(d[static_cast<std::size_t>(k)]))
      return false;
  }
  return true;
}

// out = K in, with K the factored matrix (regularized) or the matrix it stands for
// (regularization taken out of the diagonal). No allocation.
void SparseLdlIpSolver::Impl::kkt_times(const Eigen::VectorXd& in, Eigen::VectorXd& out,
                                        bool regularized) const {
  const int n = pattern.n;
  const int big = n + pattern.m;
  out.head(big).setZero();
  for (int col = 0; col < big; ++col) {
    const double xc = in(col);
    for (int k = kp[static_cast<std::size_t>(col)]; k < kp[static_cast<std::size_t>(col) + 1];
         ++k) {
      out(ki[static_cast<std::size_t>(k)]) += kx[static_cast<std::size_t>(k)] * xc;
    }
  }
  if (regularized)
    return;
  for (int col = 0; col < big; ++col) {
    if (masked[static_cast<std::size_t>(col)] != 0)
      continue;
    out(col) += (col < n ? -delta_p : delta_d) * in(col);
  }
}

// sol = K0^-1 rhs by the factor of K (regularized) and iterative refinement against K0.
void SparseLdlIpSolver::Impl::solve_kkt() {
  const int big = pattern.n + pattern.m;
  const auto apply_inverse = [&](Eigen::VectorXd& vec) {
    // vec <- P' L^-T D^-1 L^-1 P vec, through ywork.
    ldl_perm(big, ywork.data(), vec.data(), perm.data());
    ldl_lsolve(big, ywork.data(), lp.data(), li.data(), lx.data());
    ldl_dsolve(big, ywork.data(), d.data());
    ldl_ltsolve(big, ywork.data(), lp.data(), li.data(), lx.data());
    ldl_permt(big, vec.data(), ywork.data(), perm.data());
  };
  sol.head(big) = rhs.head(big);
  apply_inverse(sol);
  const double rhs_norm = std::max(rhs.head(big).lpNorm<Eigen::Infinity>(), 1e-300);
  double previous = kInf;
  for (int step = 0; step <= settings.refinement_steps; ++step) {
    kkt_times(sol, res, false);
    res.head(big) = rhs.head(big) - res.head(big);
    const double norm = res.head(big).lpNorm<Eigen::Infinity>();
    if (!(norm < previous)) {
      // The last correction made it worse (a singular unregularized matrix): take it back.
      sol.head(big) = backup.head(big);
      break;
    }
    if (norm <= settings.refinement_tolerance * rhs_norm || step == settings.refinement_steps)
      break;
    previous = norm;
    backup.head(big) = sol.head(big);
    apply_inverse(res);
    sol.head(big) += res.head(big);
    ++statistics.refinement_steps;
  }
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

QpStatus SparseLdlIpSolver::Impl::run(const QpProblem& p, QpSolution& solution) {
  const int n = p.variables();
  const int m = p.rows();
  const int big = n + m;
  const SparseLdlIpSettings& s = settings;

  // --- classification and bounds -------------------------------------------------------------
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

  // --- pattern: analysed once per pattern -------------------------------------------------
  if (!pattern_holds(p)) {
    extract_pattern(p);
    analyse();
  }
  fill_values(p);

  // The problem's scale, as in kkt_residuals: 1 + its largest entry.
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
  const double base_delta_p = s.primal_regularization * scale;
  const double base_delta_d = s.dual_regularization * scale;
  const double max_weight = s.max_row_weight * scale;

  // --- starting point ------------------------------------------------------------------------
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

  const int cap = options.iteration_cap(p.dims(), s.minimum_iterations);
  // Rows: each to its own norm (QpOptions: relative to max(1, |C_i|)), so that a row of large
  // entries does not loosen the target of the unit rows beside it (a frozen band is two
  // tolerances wide).
  const double primal_target = s.termination_margin * options.primal_tolerance;
  row_scale.head(m).setOnes();
  for (std::size_t k = 0; k < pattern.ci.size(); ++k) {
    const int i = pattern.ci[k];
    row_scale(i) = std::max(row_scale(i), std::abs(cv[k]));
  }
  const double dual_target = s.termination_margin * options.dual_tolerance * scale;
  const double mu_target = s.complementarity_factor * options.dual_tolerance * scale;
  QpStatus status = QpStatus::iteration_limit;
  int iteration = 0;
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
      status = QpStatus::numerical_error;
      break;
    }
    if (primal <= primal_target && dual <= dual_target && mu <= mu_target) {
      status = QpStatus::solved;
      break;
    }
    // Dual and complementarity at their targets while the rows no longer improve (rounding
    // of narrow bands): stop and let the residuals judge the point.
    primal_stalled = dual <= dual_target && mu <= mu_target && primal > 0.5 * last_primal
                         ? primal_stalled + 1
                         : 0;
    last_primal = std::min(last_primal, primal);
    if (primal_stalled >= s.stall_iterations) {
      status = QpStatus::numerical_error;
      break;
    }
    if (iteration >= cap) {
      status = QpStatus::iteration_limit;
      break;
    }
    if (v.head(big).lpNorm<Eigen::Infinity>() > s.divergence ||
        std::max({a.head(big).lpNorm<Eigen::Infinity>(), b.head(big).lpNorm<Eigen::Infinity>(),
                  y.head(m).lpNorm<Eigen::Infinity>()}) > s.divergence) {
      status = QpStatus::numerical_error;
      break;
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
    // Factor; a zero or non-finite pivot (cancellation between weights of very different
    // size near the end) is retried with a hundredfold regularization, which refinement
    // against the unregularized matrix takes out again.
    delta_p = base_delta_p;
    delta_d = base_delta_d;
    bool factored = false;
    for (int attempt = 0; attempt <= s.regularization_retries && !factored; ++attempt) {
      if (attempt > 0) {
        delta_p *= 100.0;
        delta_d *= 100.0;
      }
      set_diagonal(max_weight);
      factored = factor();
    }
    if (!factored) {
      status = QpStatus::numerical_error;
      break;
    }

    // One Newton system for the complementarity target `target` (with Mehrotra's
    // second-order terms dv_aff * da_aff when corrected), solved into (dv, da, db, dy).
    const auto newton = [&](double target, bool corrected) {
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
    };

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
      status = QpStatus::numerical_error;
      break;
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
      status = QpStatus::infeasible;
      ++iteration;
      break;
    }
    stalled = step < s.stall_step ? stalled + 1 : 0;
    if (stalled >= s.stall_iterations) {
      status = QpStatus::numerical_error;
      break;
    }
  }
  solution.iterations = iteration;

  // --- the answer in QpSolution's convention ---------------------------------------------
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
    bool polished = s.polish_passes > 0 && polish(p);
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
    if (!detail::accept_problem(problem, im.capacity, im.options, solution))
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
