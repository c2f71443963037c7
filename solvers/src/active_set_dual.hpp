// The dual active-set iteration on a problem in least-distance form (the method of DAQP):
// the working set W holds linearly independent constraints at one of their bounds; its
// multipliers y stay dual feasible (right sign) throughout, and every step either adds the most
// violated constraint or removes one whose multiplier would change sign. The primal point is
// u = -M_W' y. The Gram matrix M_W M_W' is kept as an LDL' factor with rank-one updates.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "active_set_least_distance.hpp"
#include "hitask/core/active_set.hpp"
#include "hitask/solvers/active_set_settings.hpp"
#include "ldl_working_set.hpp"

namespace hitask::detail {

/// Which bound a working-set entry holds; also the sign its multiplier must have.
enum class Side : std::int8_t { lower = -1, equality = 0, upper = 1 };

enum class DualOutcome { optimal, infeasible, iteration_limit };

/// Per-solve settings of the iteration (its tolerances are the solver's, configure()).
struct DualSettings {
  int max_iterations;
  double primal_tolerance;
};

/// Constraint bounds lo_k <= c_k x <= hi_k (rows first, then the bounds on x), whether
/// constraint k is an equality, and the unconstrained minimum x_unc. In the u-space of
/// LeastDistanceForm constraint k reads lo_k - c_k x_unc <= m_k u <= hi_k - c_k x_unc; the
/// shifts are only formed for working-set members.
struct DualBounds {
  const double* lo;
  const double* hi;
  const std::uint8_t* equality;
  const double* x_unc;
  const QpProblem* given;  // the QP in its own units, for the proof of a verdict (may be null)
};

class DualActiveSet {
 public:
  void reserve(QpDims capacity);
  /// Takes the tolerances and the anti-cycling switch of the iteration.
  void configure(const ActiveSetSettings& settings);

  /// Empties the working set (a cold start).
  void clear();
  /// True if the working set is exactly `warm` and each side is still valid for `bounds`:
  /// the factor can be kept as it is.
  bool matches(const ActiveSet& warm, int rows, const DualBounds& bounds) const;
  /// Rebuilds the working set from a guess: entries with an invalid side and entries that are
  /// linearly dependent on earlier ones are skipped.
  void load(const ActiveSet& warm, const LeastDistanceForm& form, const DualBounds& bounds);

  /// Iterates from multipliers zero on the current working set. `iterations` is incremented for
  /// every change of the working set and checked against the cap.
  DualOutcome run(const LeastDistanceForm& form, const DualBounds& bounds,
                  const DualSettings& settings, int& iterations);

  /// Recomputes u = -M_W' y, x and the constraint values c_k x from the current multipliers.
  void update_primal(const LeastDistanceForm& form, const DualBounds& bounds);

  int size() const { return ldl_.size(); }
  int constraint(int p) const { return index_[p]; }
  Side side(int p) const { return side_[p]; }
  double multiplier(int p) const { return y_[p]; }
  /// c_k x for every constraint (the bounds' entries are x itself), as of the last
  /// update_primal() or, after run() returned optimal, at its final point: the bound members
  /// exactly at their bounds, refined.
  const double* values() const { return values_.data(); }

  /// Writes the working set into `out` (already sized for the problem).
  void export_to(ActiveSet& out, int rows) const;

 private:
  /// The constraint to add: its index (-1 if none is violated) and the bound it violates.
  struct Candidate {
    int k;
    Side bound;
  };
  /// The member that blocks a step (-1 if none) and the step length at which it does.
  struct Block {
    int p;
    double step;
  };
  enum class Addition { entered, left_out, infeasible, iteration_limit };

  // The steps of run().
  /// Resets the entry counts of the previous run and Bland's rule, sets y = 0 and the shifts.
  void begin_run(const LeastDistanceForm& form, const DualBounds& b);
  /// Removes the warm start's members whose multipliers have the wrong sign and sets y to the
  /// working set's optimum. False at the iteration cap.
  bool drop_wrong_sign_members(const DualBounds& b, const DualSettings& settings, int& iterations);
  /// The non-member violated by the most beyond the tolerance (under Bland's rule the first).
  Candidate most_violated(const LeastDistanceForm& form, const DualBounds& b,
                          const DualSettings& settings) const;
  /// Counts an entry of k; past max_entries k is left out of the run and this returns true.
  bool entered_too_often(int k);
  /// Appends the candidate; if it depends on the working set, first moves y along the dual
  /// ray and removes the blocking members. With no block it enters with a small pivot, proves
  /// infeasibility or is left out.
  Addition add_constraint(const LeastDistanceForm& form, const DualBounds& b,
                          const DualSettings& settings, Candidate add, int& iterations);
  /// For a dependent candidate: solves m_add = M_W' alpha (alpha left in cross_) and finds the
  /// member whose multiplier reaches zero first along y - t sigma alpha.
  Block block_on_dual_ray(const LeastDistanceForm& form, int add, double sigma);
  /// True if the unblocked dependent candidate is violated beyond rounding at the exact vertex
  /// and, where the ray's variables are all bounded, the ray proves it in the given units.
  bool certifies_infeasibility(const LeastDistanceForm& form, const DualBounds& b,
                               const DualSettings& settings, Candidate add);
  /// Moves y to the working set's optimum, removing each member whose multiplier would change
  /// sign on the way. False at the iteration cap.
  bool step_to_working_set_optimum(const DualBounds& b, const DualSettings& settings,
                                   int& iterations);
  /// The first member whose multiplier changes sign on the way from y to y_target_.
  Block first_sign_change() const;
  /// Largest |y_target_| of the members (the scale of the sign tolerance).
  double largest_target() const;
  /// Removes the blocking member and counts the iteration; a degenerate step turns on Bland's
  /// rule.
  void remove_blocking(Block block, int& iterations);

  /// `orthogonal`: the first members known to be orthogonal to k (no product formed).
  bool append(const LeastDistanceForm& form, int k, Side side, double y, const DualBounds& b,
              double tolerance, int orthogonal = 0);
  /// load() for a form that keeps its rows' supports: the members ordered by their first
  /// column.
  void load_in_column_order(const ActiveSet& warm, const LeastDistanceForm& form,
                            const DualBounds& b);
  double bound_of(int p, const DualBounds& b) const;
  /// Sets the bound members' values to their bounds and the row values to that point.
  void snap_bound_members(const LeastDistanceForm& form, const DualBounds& b);
  /// Largest |bound - value| of the members; cross_ gets value - bound.
  double member_residuals(const DualBounds& b);
  /// Largest violation over all constraints: members off their bounds, others outside them.
  double infeasibility(int total, const DualBounds& b) const;
  /// At the optimum: snaps, then takes one refinement step (counted in refinements_) if the
  /// members are off their bounds and it lowers the infeasibility. True if it did (y and the
  /// values moved), false when done.
  bool refine(const LeastDistanceForm& form, const DualBounds& b, const DualSettings& settings);
  void remove(int position);
  /// G x = rhs with the working set's factor, within its profile when it has one.
  void solve_gram(double* rhs) const {
    if (ldl_.profiled())
      ldl_.solve_in_profile(rhs);
    else
      ldl_.solve(rhs);
  }
  void solve_multipliers(const DualBounds& bounds);
  double target(int p, const DualBounds& bounds) const;

  LdlWorkingSet ldl_;
  std::vector<int> index_;      // constraint of each working-set position
  std::vector<Side> side_;      // its side
  std::vector<int> position_;   // working-set position of each constraint, -1 if not in W
  Eigen::VectorXd y_;           // current multipliers (dual feasible)
  Eigen::VectorXd y_target_;    // multipliers optimal for the working set
  Eigen::VectorXd offset_;      // c_k x_unc of each working-set member
  bool offsets_fresh_ = false;  // load() just took offset_ from the x_unc run() is given
  Eigen::VectorXd cross_;       // Gram entries of a candidate with W
  Eigen::VectorXd ray_;         // a certificate's weights of the general rows, given units
  Eigen::VectorXd u_;
  Eigen::VectorXd du_;  // a refinement step in u-space
  Eigen::VectorXd values_;
  Eigen::VectorXd saved_values_;  // values_ before a refinement step (to undo it)
  Eigen::VectorXd step_values_;   // the step's change of values_
  // Candidates left out of the current run: dependent on the working set, unblocked, and
  // violated by less than the resolvable limit (add_constraint()); or entering once too often
  // (entered_too_often()).
  std::vector<std::uint8_t> skipped_;
  std::vector<std::uint8_t> entries_;  // how often each constraint entered in the current run
  // The constraints whose entries_ (and skipped_) the last run set: the next run resets those
  // alone (a warm-started control QP usually adds none).
  std::vector<int> entered_;
  int entered_count_ = 0;
  // Per run: smallest-index choices once a degenerate step was seen, and the refinement steps
  // taken at the optimum (at most max_refinements).
  bool bland_ = false;
  int refinements_ = 0;
  // load(): the warm start's inequalities and their sides, appended after its equalities.
  std::vector<int> pending_;
  std::vector<Side> pending_side_;
  // load_in_column_order(): the warm start's members as sort keys.
  std::vector<std::uint64_t> load_order_;
  std::vector<int> reach_;  // per working-set position while loading (see there)
  ActiveSetSettings tuning_;
};

}  // namespace hitask::detail
