// The polish of the sparse interior-point backend's answer. The active set is read off the last
// iterate (a bound or row whose multiplier exceeds its slack); the equality-constrained QP on
// that set is solved exactly, with the KKT pattern and factorization code of the iteration;
// then, like a primal-dual active-set method, a held constraint whose multiplier has the wrong
// sign is released and a violated one is held, and the QP solved again, a few passes at most.
// An interior point stops at a distance ~ mu from its active constraints; the polished point
// lies on them, so it matches an active-set method's answer to rounding. A polish that does
// not settle, or ends worse than the iteration's answer (judged by the residuals), is dropped.
#include <Eigen/Core>
#include <cmath>

#include "ipopt_nlopt_common.hpp"
#include "sparse_ldl_ip_impl.hpp"

namespace hitask {

using detail::RowKind;

namespace {

constexpr std::int8_t kFree = 0;
constexpr std::int8_t kLower = -1;
constexpr std::int8_t kUpper = 1;
constexpr std::int8_t kEqual = 2;  // a fixed variable or an equality row

// The side whose multiplier exceeds its slack (the larger multiplier when both do, in a narrow
// band), or kFree.
std::int8_t guessed_side(bool has_lo, bool has_hi, double v, double lo, double hi, double a,
                         double b) {
  const bool at_lo = has_lo && a > v - lo;
  const bool at_hi = has_hi && b > hi - v;
  if (at_lo && at_hi)
    return a >= b ? kLower : kUpper;
  return at_lo ? kLower : (at_hi ? kUpper : kFree);
}

// The next side of a bound or row with value `value` and multiplier `mult` (> 0 at the upper
// side): a held side whose multiplier has the wrong sign by more than `dual_tol` is released, a
// free one beyond a bound by more than `primal_tol` is held there (the margins of the KKT
// judgement, so that rounding does not flip a degenerate constraint back and forth). Returns
// whether it changed.
bool correct_side(std::int8_t& side, double value, double lo, double hi, double mult,
                  double primal_tol, double dual_tol) {
  if (side == kEqual)
    return false;
  const std::int8_t before = side;
  if (side == kLower && mult > dual_tol) {
    side = kFree;
  } else if (side == kUpper && mult < -dual_tol) {
    side = kFree;
  } else if (side == kFree && value < lo - primal_tol) {
    side = kLower;
  } else if (side == kFree && value > hi + primal_tol) {
    side = kUpper;
  }
  return side != before;
}

}  // namespace

void SparseLdlIpSolver::Impl::guess_active_set() {
  const int n = pattern.n;
  const auto at = [](int k) { return static_cast<std::size_t>(k); };
  for (int j = 0; j < n; ++j) {
    held[at(j)] = fixed[at(j)] != 0 ? kEqual
                                    : guessed_side(has_lo[at(j)] != 0, has_hi[at(j)] != 0, v(j),
                                                   lo(j), hi(j), a(j), b(j));
  }
  for (int i = 0; i < pattern.m; ++i) {
    const int k = n + i;
    switch (row_kind[at(i)]) {
      case RowKind::equality:
        held[at(k)] = kEqual;
        break;
      case RowKind::free:
        held[at(k)] = kFree;
        break;
      case RowKind::inequality:
        held[at(k)] =
            guessed_side(has_lo[at(k)] != 0, has_hi[at(k)] != 0, v(k), lo(k), hi(k), a(k), b(k));
        break;
    }
  }
}

// Solves the QP with the held bounds and rows as equalities into the solution's x and
// multipliers:
//   [H_ff C_af'; C_af 0] [x_f; y_a] = [-g_f - H_fh x_h; t_a - C_ah x_h]
// (f: free variables, h: held ones at their bound t_h, a: held rows at their bound t_a), by
// masking the other entries out of the KKT matrix, into polished_x, _y, _z; cx holds C x. False
// if the factorization fails or the answer is not finite.
bool SparseLdlIpSolver::Impl::solve_on_active_set(const QpProblem& p) {
  const int n = pattern.n;
  const int m = pattern.m;
  const int big = n + m;
  const auto at = [](int k) { return static_cast<std::size_t>(k); };
  const auto held_value = [&](int k) { return held[at(k)] == kUpper ? hi(k) : lo(k); };
  for (int j = 0; j < n; ++j)
    masked[at(j)] = held[at(j)] != kFree ? 1 : 0;
  for (int i = 0; i < m; ++i)
    masked[at(n + i)] = held[at(n + i)] == kFree ? 1 : 0;

  fill_values(p);
  if (!factor_regularized(Diagonal::polish))
    return false;

  for (int j = 0; j < n; ++j)
    rhs(j) = masked[at(j)] != 0 ? 0.0 : -p.g()(j);
  for (int i = 0; i < m; ++i)
    rhs(n + i) = masked[at(n + i)] != 0 ? 0.0 : held_value(n + i);
  for (int j = 0; j < n; ++j) {
    if (masked[at(j)] == 0 || held_value(j) == 0.0)
      continue;
    const double xj = held_value(j);
    for (int k = pattern.hp[at(j)]; k < pattern.hp[at(j) + 1]; ++k) {
      const int r = pattern.hi[at(k)];
      if (masked[at(r)] == 0)
        rhs(r) -= hv[at(k)] * xj;
    }
    for (int k = pattern.cp[at(j)]; k < pattern.cp[at(j) + 1]; ++k) {
      const int r = n + pattern.ci[at(k)];
      if (masked[at(r)] == 0)
        rhs(r) -= cv[at(k)] * xj;
    }
  }
  solve_kkt();
  if (!sol.head(big).allFinite())
    return false;

  auto x = polished_x.head(n);
  auto y = polished_y.head(m);
  for (int j = 0; j < n; ++j)
    x(j) = masked[at(j)] != 0 ? held_value(j) : sol(j);
  for (int i = 0; i < m; ++i)
    y(i) = masked[at(n + i)] != 0 ? 0.0 : sol(n + i);
  // Rows' values, and the bound multipliers z = -(Hx + g + C'y) of the held variables.
  cx.head(m).setZero();
  for (int j = 0; j < n; ++j) {
    double gradient = p.g()(j);
    for (int k = pattern.hp[at(j)]; k < pattern.hp[at(j) + 1]; ++k)
      gradient += hv[at(k)] * x(pattern.hi[at(k)]);
    for (int k = pattern.cp[at(j)]; k < pattern.cp[at(j) + 1]; ++k) {
      gradient += cv[at(k)] * y(pattern.ci[at(k)]);
      cx(pattern.ci[at(k)]) += cv[at(k)] * x(j);
    }
    polished_z(j) = masked[at(j)] != 0 ? -gradient : 0.0;
  }
  return true;
}

// True if the corrections settled within polish_passes: the polished answer is then a KKT
// point of the QP up to the rounding of its linear solve (each held constraint met, each
// released one satisfied, every multiplier of the right sign). No allocation.
bool SparseLdlIpSolver::Impl::polish(const QpProblem& p) {
  const int n = pattern.n;
  const int m = pattern.m;
  guess_active_set();
  const double primal_tol = options.primal_tolerance * scale;
  const double dual_tol = options.dual_tolerance * scale;
  for (int pass = 0; pass < settings.polish_passes; ++pass) {
    if (!solve_on_active_set(p))
      return false;
    bool changed = false;
    for (int j = 0; j < n; ++j) {
      changed |= correct_side(held[static_cast<std::size_t>(j)], polished_x(j), lo(j), hi(j),
                              polished_z(j), primal_tol, dual_tol);
    }
    for (int i = 0; i < m; ++i) {
      if (row_kind[static_cast<std::size_t>(i)] == RowKind::inequality) {
        changed |= correct_side(held[static_cast<std::size_t>(n + i)], cx(i), lo(n + i), hi(n + i),
                                polished_y(i), primal_tol, dual_tol);
      }
    }
    if (!changed)
      return true;
  }
  return false;
}

void SparseLdlIpSolver::Impl::swap_answer(QpSolution& solution) {
  solution.x().swap(polished_x.head(pattern.n));
  solution.row_multipliers().swap(polished_y.head(pattern.m));
  solution.bound_multipliers().swap(polished_z.head(pattern.n));
}

}  // namespace hitask
