// The in-house solver's own settings: its knobs and every tolerance of its iteration, with their
// defaults, in one place (docs/solvers.md explains each). What every backend shares (the
// iteration cap, the primal and dual tolerances, validation) is in QpOptions.
#pragma once

namespace hitask {

struct ActiveSetSettings {
  // --- Knobs -------------------------------------------------------------------------------
  /// Proximal weight eps added to a positive semi-definite H: the problem is solved as a
  /// sequence of strongly convex ones, min f(x) + eps/2 |x - x_k|^2. > 0.
  double proximal_weight = 1e-5;
  /// Cap on the proximal outer iterations. >= 1.
  int max_proximal_iterations = 200;
  /// Bland's smallest-index rule after a degenerate step. For tests only; leave true.
  bool anti_cycling = true;
  /// Solve without the equality slacks: a free variable that appears in one equality row only
  /// (holding at most one other variable) and in a diagonal H only on its diagonal, like the
  /// slacks of the paper's joint tasks, is a function of the other variables. It and its row
  /// leave the QP, which is solved smaller and expanded back; the answer is that of the whole
  /// QP, which is solved as given if the smaller one is not solved.
  bool eliminate_equality_slacks = true;
  /// A QP not solved as given is solved again equilibrated: rows and columns scaled by powers
  /// of two (exactly the same QP in other units) in this many passes of Ruiz's iteration, the
  /// objective scaled to about one. 0 turns the retry off. >= 0.
  int equilibration_passes = 20;
  /// With a diagonal H and at least this many variables, products of rows run over their
  /// nonzeros only (a cell of many arms, whose rows each touch one or two arms); smaller QPs
  /// keep the dense products, whose vector loops are faster there. >= 1.
  int sparse_rows_from = 48;

  // --- Tolerances of the dual iteration ---------------------------------------------------
  /// A candidate whose LDL' pivot is below this fraction of |m_k|^2 is linearly dependent on
  /// the working set (the sine of its angle to their span is below its square root). (0, 1).
  double dependence_tolerance = 1e-12;
  /// A violated candidate without a blocking multiplier still enters if its pivot is above this
  /// (rounding-level) fraction, before it is taken as proof of infeasibility. (0, 1).
  double last_resort_tolerance = 1e-15;
  /// Multipliers within this fraction of the largest one count as zero when judging their sign,
  /// so that rounding noise on degenerate constraints triggers no removal. [0, 1).
  double sign_tolerance = 1e-13;
  /// A dual step shorter than this is degenerate (the working set changes, the dual objective
  /// does not): from then on the anti-cycling rule picks by smallest index. >= 0.
  double degenerate_step = 1e-12;
  /// At the optimum the multipliers get a refinement step while the working-set members are
  /// off their bounds by more than this fraction of the primal tolerance. >= 0.
  double refine_fraction = 0.01;
  /// Refinement steps per run of the iteration. >= 0.
  int max_refinements = 3;
  /// A violated candidate that depends on the working set with no blocking multiplier proves
  /// infeasibility only if its certified violation exceeds this many primal tolerances (below
  /// that it is left out of the run and the residuals judge). >= 1.
  double unresolvable_factor = 1e3;
  /// The certificate must also exceed this many roundings (unit roundoff) of the terms it sums.
  /// >= 1.
  double certificate_rounding = 1e3;
  /// Entries of one constraint into the working set per run; the next one leaves it out of the
  /// run (rounding can make two nearly dependent constraints displace each other forever).
  /// 1..254.
  int max_entries = 4;

  // --- Tolerances of the solve around it ----------------------------------------------------
  /// Cholesky pivots below this fraction of (1 + max |H_jj|) make H semi-definite (then the
  /// proximal iterations run). (0, 1).
  double semidefinite_pivot = 1e-10;
  /// Residuals above the tolerances but within this factor of them give solved_inaccurate. >= 1.
  double inaccurate_factor = 1e3;
  /// A band lbC..ubC narrower than this many primal tolerances (in the row's scaled units) is
  /// solved as an equality at its midpoint first. >= 0.
  double narrow_band = 10.0;
  /// A row missed by less than this many roundings of C(i, :) x (per term) is met as far as
  /// floating point can tell: it refutes an infeasible verdict. >= 0.
  double row_rounding = 16.0;
  /// The floor of the automatic iteration cap (QpOptions::iteration_cap): a tiny problem at a
  /// degenerate vertex still gets room to leave it. >= 1.
  int minimum_iteration_cap = 100;
  /// The equilibrated retry's answer, mapped back, keeps `solved` only if its KKT residual on
  /// the given QP relative to that QP's largest entry (kkt_residuals(...).scaled()) is below
  /// this, and `solved_inaccurate` within inaccurate_factor of it; otherwise the first answer
  /// stands. (0, 1).
  double equilibrated_residual = 1e-7;

  /// Throws InvalidArgument naming the first field that is out of range.
  void validate() const;
};

}  // namespace hitask
