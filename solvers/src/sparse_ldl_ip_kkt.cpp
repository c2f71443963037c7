// The KKT matrix of the sparse interior-point backend: the KKT pattern (built from the
// problem's, sparse_ldl_ip_pattern.cpp) and its symbolic analysis (AMD ordering, ldl_symbolic;
// once per pattern), the values and diagonal of each iteration, the numeric factorization and
// the solves with iterative refinement (docs/solvers.md, "The sparse interior-point backend").
// The C headers of SuiteSparse; only this file sees them. ldl.h has no extern "C" of its own.
#include <suitesparse/amd.h>
extern "C" {
#include <suitesparse/ldl.h>
}

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "sparse_ldl_ip_impl.hpp"

namespace hitask {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
using detail::RowKind;
}  // namespace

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

// Values of H and C on the stored pattern (load_values) and the KKT matrix's off-diagonal part,
// masked for fixed variables and free rows. No allocation.
void SparseLdlIpSolver::Impl::fill_values(const QpProblem& p) {
  load_values(p);
  const int n = pattern.n;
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

// The diagonal of the KKT matrix: the iteration's from sigma (the barrier weights) and the
// regularization; the polish's with the held variables and the free rows masked (1 and -1,
// their off-diagonal entries zeroed by fill_values) and the held rows as equalities.
void SparseLdlIpSolver::Impl::set_diagonal(Diagonal form) {
  const int n = pattern.n;
  const auto at = [](int k) { return static_cast<std::size_t>(k); };
  if (form == Diagonal::polish) {
    for (int j = 0; j < n; ++j) {
      const std::size_t diag = at(kdiag[at(j)]);
      kx[diag] = masked[at(j)] != 0 ? 1.0 : hv[at(ksrc[diag])] + delta_p;
    }
    for (int i = 0; i < pattern.m; ++i)
      kx[at(kdiag[at(n + i)])] = masked[at(n + i)] != 0 ? -1.0 : -delta_d;
    return;
  }
  for (int j = 0; j < n; ++j) {
    const std::size_t diag = at(kdiag[at(j)]);
    kx[diag] = fixed[at(j)] != 0 ? 1.0 : hv[at(ksrc[diag])] + sigma(j) + delta_p;
  }
  for (int i = 0; i < pattern.m; ++i) {
    const std::size_t diag = at(kdiag[at(n + i)]);
    switch (row_kind[at(i)]) {
      case RowKind::equality:
        kx[diag] = -delta_d;
        break;
      case RowKind::inequality:
        kx[diag] = -(std::min(1.0 / sigma(n + i), max_weight) + delta_d);
        break;
      case RowKind::free:
        kx[diag] = -1.0;
        break;
    }
  }
}

// Factors the KKT matrix with the diagonal of `form`, retrying with a hundredfold
// regularization (at most regularization_retries times) after a zero or non-finite pivot:
// cancellation between weights of very different size near the end. Refinement against the
// unregularized matrix takes the regularization out again. No allocation.
bool SparseLdlIpSolver::Impl::factor_regularized(Diagonal form) {
  delta_p = base_delta_p;
  delta_d = base_delta_d;
  for (int attempt = 0; attempt <= settings.regularization_retries; ++attempt) {
    if (attempt > 0) {
      delta_p *= 100.0;
      delta_d *= 100.0;
    }
    set_diagonal(form);
    if (factor())
      return true;
  }
  return false;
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

}  // namespace hitask
