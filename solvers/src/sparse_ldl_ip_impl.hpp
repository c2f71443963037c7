// The state of the sparse interior-point backend (private to hitask::solvers): its pattern,
// KKT matrix, LDL factor and iteration vectors, shared by the iteration
// (sparse_ldl_ip_solver.cpp), the problem's pattern and values (sparse_ldl_ip_pattern.cpp), the
// KKT matrix and its factorization (sparse_ldl_ip_kkt.cpp) and the polish of its answer
// (sparse_ldl_ip_polish.cpp).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "hitask/core/qp_check.hpp"
#include "hitask/core/qp_options.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"
#include "hitask/solvers/sparse_ldl_ip_solver.hpp"

namespace hitask {

namespace detail {

enum class RowKind : std::uint8_t { inequality, equality, free };

/// The largest residual of an answer in units of the tolerances it is judged by (primal
/// residuals against primal_tolerance, the rest against dual_tolerance, both times the scale):
/// at most 1 is solved.
inline double judged_worst(const KktResiduals& r, const QpOptions& options) {
  const double primal = r.primal / (options.primal_tolerance * r.scale);
  const double dual =
      std::max({r.stationarity, r.dual, r.complementarity}) / (options.dual_tolerance * r.scale);
  return std::max(primal, dual);
}

/// The sparsity pattern of one problem: H (both triangles and the whole diagonal) and C in
/// compressed columns (sparse_ldl_ip_pattern.cpp), read off a dense problem's nonzeros or taken
/// from a sparse problem's pattern.
struct SparsePattern {
  int n = -1;
  int m = -1;
  std::vector<int> hp, hi;  // H: column pointers (n + 1), row indices (sorted, diagonal included)
  std::vector<int> cp, ci;  // C: column pointers (n + 1), row indices (sorted)
  // Taken from a sparse problem: its H pattern as given (upper triangle), to compare a later
  // problem's with, and for each entry of hi the index of its value there (-1: a diagonal entry
  // the problem does not store).
  bool from_sparse = false;
  std::vector<int> given_hp, given_hi, hsrc;
};

}  // namespace detail

struct SparseLdlIpSolver::Impl {
  SparseLdlIpSettings settings;
  SparseLdlIpStatistics statistics;
  QpOptions options;
  QpDims capacity;
  bool configured = false;  // setup() was called

  // --- pattern and values -----------------------------------------------------------------
  detail::SparsePattern pattern;
  std::vector<double> hv, cv;  // values of H and C on the pattern
  // KKT matrix, both triangles, N = n + m columns; each entry's source: >= 0 an index into hv,
  // <= -2 the index -(k + 2) into cv, -1 a diagonal of the (2,2) block (or a diagonal of H
  // when kdiag says so).
  std::vector<int> kp, ki, ksrc;
  std::vector<int> kdiag;  // position of each diagonal entry in ki/kx
  std::vector<double> kx;
  // LDL factor and workspaces.
  std::vector<int> lp, parent, lnz, flag, pat, li, perm, pinv;
  std::vector<double> lx, d, ywork;

  // --- iteration state (capacity sized, from setup) -----------------------------------------
  // v = [x; s] has N entries, s only used for inequality rows.
  Eigen::VectorXd v, a, b, lo, hi, dv, da, db, dv_aff, da_aff, db_aff;
  Eigen::VectorXd y, dy, rd, rp, cx, hx, cty, sigma, rhs, sol, res, corr, backup, row_scale;
  Eigen::VectorXd v_last, a_last, b_last, y_last;  // the last iterate with finite residuals
  std::vector<detail::RowKind> row_kind;
  std::vector<std::uint8_t> fixed, has_lo, has_hi, masked;
  std::vector<std::int8_t> held;  // polish: the side each bound and row is held at
  Eigen::VectorXd ccx;            // workspace of finish_solution (n + m)
  // The polished answer (x, row and bound multipliers), exchanged with the solution's.
  Eigen::VectorXd polished_x, polished_y, polished_z;

  double scale = 1.0;
  double base_delta_p = 0.0;  // the static regularization (times the scale)
  double base_delta_d = 0.0;
  double delta_p = 0.0;  // the regularization of the current factor
  double delta_d = 0.0;
  double max_weight = 0.0;  // cap on an inequality row's 1 / Sigma_s (times the scale)
  int iteration = 0;

  void allocate(QpDims cap);
  bool pattern_holds(const QpProblem& p) const;
  void extract_pattern(const QpProblem& p);
  void load_values(const QpProblem& p);
  void analyse();
  void fill_values(const QpProblem& p);
  enum class Diagonal : std::uint8_t { iteration, polish };
  void set_diagonal(Diagonal form);
  bool factor();
  bool factor_regularized(Diagonal form);
  void kkt_times(const Eigen::VectorXd& in, Eigen::VectorXd& out, bool regularized) const;
  void solve_kkt();
  void residuals(const QpProblem& p);
  double complementarity(double step, bool with_direction) const;
  double max_step() const;
  bool certificate(const QpProblem& p);
  QpStatus run(const QpProblem& p, QpSolution& solution);
  void classify(const QpProblem& p);
  void measure_scale(const QpProblem& p);
  void start();
  void newton(double target, bool corrected);
  QpStatus iterate(const QpProblem& p);
  QpStatus answer(const QpProblem& p, QpSolution& solution, QpStatus status);
  void guess_active_set();
  bool solve_on_active_set(const QpProblem& p);
  bool polish(const QpProblem& p);
  void swap_answer(QpSolution& solution);
};

}  // namespace hitask
