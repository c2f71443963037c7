// The settings of the sparse interior-point backend ("sparse_ldl_ip"): every tolerance and
// tuning constant of its iteration, with their defaults, in one place (docs/solvers.md explains
// the method). What every backend shares (the iteration cap, the primal and dual tolerances,
// validation) is in QpOptions.
#pragma once

namespace hitask {

struct SparseLdlIpSettings {
  // --- Iteration ---------------------------------------------------------------------------
  /// The automatic iteration cap is never below this (QpOptions::iteration_cap). >= 1.
  int minimum_iterations = 200;
  /// Fraction of the way to the boundary a step may go (Mehrotra's steps are cut to this share
  /// of the largest step that keeps every slack and multiplier positive). (0, 1).
  double step_to_boundary = 0.995;
  /// Mehrotra's centering exponent: sigma = (mu_affine / mu)^exponent. >= 1.
  double centering_exponent = 3.0;
  /// Largest centering parameter sigma. (0, 1].
  double max_centering = 1.0;
  /// Starting distance of an iterate from each of its finite bounds, relative to
  /// max(1, |bound|) (and never more than half the interval). A start well inside keeps the
  /// first steps long on problems with many more rows than variables. > 0.
  double bound_push = 0.5;
  /// Starting complementarity: each bound's multiplier starts at this divided by the iterate's
  /// distance to the bound (a centred start). > 0.
  double initial_multiplier = 1.0;

  // --- Linear algebra ------------------------------------------------------------------------
  /// Static regularization added to the (1,1) block of the KKT matrix, relative to the problem's
  /// scale (1 + its largest entry). > 0. Small: where the barrier pins joints to their bounds,
  /// the Schur complement of rows over those joints is tiny, and a regularization above it
  /// leaves iterative refinement without convergence (the cascade's frozen rows stalled at 1e-9).
  double primal_regularization = 1e-13;
  /// Static regularization subtracted from the (2,2) block, relative to the scale. > 0.
  double dual_regularization = 1e-13;
  /// A factorization that meets a zero or non-finite pivot is tried again with the
  /// regularization a hundred times larger, at most this many times per iteration. >= 0.
  int regularization_retries = 3;
  /// Iterative refinement steps against the unregularized KKT matrix, at most, per solve of
  /// the linear system. >= 0.
  int refinement_steps = 6;
  /// Refinement stops when the residual of the linear system is below this fraction of its
  /// right-hand side (infinity norms). (0, 1).
  double refinement_tolerance = 1e-14;
  /// Largest entry of the (2,2) block's diagonal 1 / Sigma of an inequality row (its inverse
  /// barrier weight; an inactive row's grows without bound), relative to the scale. > 1.
  double max_row_weight = 1e20;

  // --- Termination ---------------------------------------------------------------------------
  /// The iteration stops when the primal and dual residuals are below termination_margin times
  /// QpOptions' tolerances (times the problem's scale: 1 + its largest entry) and the average
  /// complementarity mu is below complementarity_factor * dual_tolerance * scale; the answer is
  /// then judged on the full tolerances. The last iterations are cheap (superlinear) and buy the
  /// accuracy of x on ill-conditioned H. (0, 1].
  double termination_margin = 0.1;
  /// See termination_margin. (0, 1].
  double complementarity_factor = 1e-4;
  /// A step shorter than this, for stall_iterations in a row, ends the iteration (it is judged
  /// by its residuals: solved_inaccurate, or numerical_error). (0, 1).
  double stall_step = 1e-8;
  /// See stall_step. Also: this many iterations in a row with the dual residual and mu at
  /// their targets and the rows' residual not halved end the iteration (judged likewise). >= 1.
  int stall_iterations = 5;
  /// An iterate with |x| or a multiplier beyond this (absolute) has diverged: numerical_error
  /// unless it proves infeasibility. > 1.
  double divergence = 1e30;

  // --- Polish --------------------------------------------------------------------------------
  /// After the iteration, solve the equality-constrained QP on the active set it identified
  /// (each bound or row whose multiplier exceeds its slack), correct the set (release a
  /// constraint whose multiplier has the wrong sign, hold a violated one) and solve again, at
  /// most polish_passes times; keep that point if its judged residuals are smaller than the
  /// iteration's. The answer then lies on its active constraints, as an active-set method's
  /// does. One factorization per pass. 0 turns the polish off. >= 0.
  int polish_passes = 4;

  // --- Infeasibility -------------------------------------------------------------------------
  /// A primal infeasibility certificate is looked for, in the direction of the last step of
  /// the multipliers, once they exceed this multiple of the problem's scale (an infeasible
  /// problem drives them to infinity along a certificate). > 1.
  double certificate_multiplier = 1e6;
  /// Certificate (y, z) normalized to |(y, z)|_inf = 1: |C'y + z|_inf must be at most this
  /// (times the scale) ... (0, 1).
  double certificate_stationarity = 1e-10;
  /// ... and its support value sum(ubC y+ + lbC y- + ub z+ + lb z-) at most -this (times the
  /// scale): then no point satisfies the constraints, within a margin that dwarfs rounding.
  /// (0, 1).
  double certificate_gap = 1e-6;
  /// Normalized multipliers below this count as zero in the certificate (so that an infinite
  /// bound on the side of a tiny one does not spoil it). [0, 1).
  double certificate_zero = 1e-9;

  /// Throws InvalidArgument naming the first field that is out of range.
  void validate() const;
};

/// What the last solve of a SparseLdlIp backend did (for tests and diagnostics).
struct SparseLdlIpStatistics {
  /// Symbolic analyses (AMD ordering + ldl_symbolic) since setup: one per sparsity pattern.
  int analyses = 0;
  /// Numeric factorizations in the last solve.
  int factorizations = 0;
  /// Refinement steps in the last solve.
  int refinement_steps = 0;
  /// Nonzeros of the KKT matrix (both triangles) and of its factor L.
  int kkt_nonzeros = 0;
  int factor_nonzeros = 0;
  /// The last solve was ended by an infeasibility certificate.
  bool certificate = false;
  /// The last solve's answer is the polished one (SparseLdlIpSettings::polish).
  bool polished = false;
};

}  // namespace hitask
