// Validation of problems and KKT residuals of candidate solutions. Both are allocation-free so a
// backend can run them on every solve; `check_problem` and `ProblemDefect::describe` build
// strings and are for use outside the real-time path.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "hitask/core/qp_problem.hpp"

namespace hitask {

enum class DefectKind : std::uint8_t {
  none,
  dims_exceed_capacity,  ///< the problem is larger than the backend was set up for
  nonfinite_H,           ///< H(row, col) is NaN or infinite
  asymmetric_H,          ///< H(row, col) != H(col, row)
  nonfinite_g,           ///< g(row) is NaN or infinite
  nonfinite_C,           ///< C(row, col) is NaN or infinite
  invalid_row_bound,     ///< lbC(row) or ubC(row) is NaN, lbC = +inf or ubC = -inf
  crossed_row_bounds,    ///< lbC(row) > ubC(row)
  invalid_bound,         ///< lb(row) or ub(row) is NaN, lb = +inf or ub = -inf
  crossed_bounds,        ///< lb(row) > ub(row)
  // Outside the supported range (kMinSupportedMagnitude..kMaxSupportedMagnitude).
  out_of_range_H,          ///< H(row, col) is finite but outside the supported range
  out_of_range_g,          ///< g(row) ...
  out_of_range_C,          ///< C(row, col) ...
  out_of_range_row_bound,  ///< lbC(row) or ubC(row) is finite but outside it
  out_of_range_bound,      ///< lb(row) or ub(row) ...
  form_not_taken,          ///< the problem's form is one the backend does not take
};

/// The supported range of magnitudes: every entry of H, g and C and every finite bound is 0 or
/// has a magnitude in [kMinSupportedMagnitude, kMaxSupportedMagnitude]. find_defect refuses
/// entries of H, g and C above the range (that check rides on the NaN check and costs nothing);
/// find_range_defect finds every entry outside it, for a backend to run when a solve fails.
inline constexpr double kMinSupportedMagnitude = 1e-100;
inline constexpr double kMaxSupportedMagnitude = 1e100;

/// What is wrong with a problem and where (row/col are -1 where not applicable).
struct ProblemDefect {
  DefectKind kind = DefectKind::none;
  int row = -1;
  int col = -1;

  explicit operator bool() const { return kind != DefectKind::none; }
  /// E.g. "lbC(3) = 2 is greater than ubC(3) = 1". Needs the problem for the values.
  std::string describe(const QpProblem& problem) const;
};

/// First defect found, or kind none, checking H, g, C, the row bounds and the bounds in that
/// order (in H and C column by column; in H the first non-finite entry, then the first above
/// kMaxSupportedMagnitude, then asymmetry). No allocation.
ProblemDefect find_defect(const QpProblem& problem, QpDims capacity);
ProblemDefect find_defect(const QpProblem& problem);

/// Which parts find_defect checks: a backend that kept an H (and C) it validated before checks
/// only the rest, with the same order and result as a full check of a problem whose H (and C)
/// are valid.
enum class DefectScope : std::uint8_t {
  all,
  without_hessian,  ///< g, C, row bounds, bounds
  vectors,          ///< g, row bounds, bounds
};
ProblemDefect find_defect(const QpProblem& problem, DefectScope scope);

/// The first entry outside the supported range, in the order of find_defect (H, g, C, row
/// bounds, bounds), or kind none. For a problem without find_defect's defects. No allocation.
ProblemDefect find_range_defect(const QpProblem& problem);

/// Throws InvalidArgument with the defect's description if the problem is invalid.
void check_problem(const QpProblem& problem);

/// KKT residuals of (x, y, z) for `problem` in the multiplier convention of QpSolution.
struct KktResiduals {
  double stationarity = 0.0;     ///< max |Hx + g + C'y + z|
  double primal = 0.0;           ///< max violation of lbC <= Cx <= ubC and lb <= x <= ub
  double dual = 0.0;             ///< max wrong-sign multiplier (e.g. y(i) > 0 at a non-upper row)
  double complementarity = 0.0;  ///< max |multiplier * distance to its bound|
  /// Scale used by `scaled`: 1 + max(|H|, |g|, |C|, finite |bounds|) entry.
  double scale = 1.0;

  double worst() const;
  /// worst() / scale.
  double scaled() const { return worst() / scale; }
};

/// No allocation for a dense problem; a sparse one allocates its products (use the overload
/// below in a loop).
KktResiduals kkt_residuals(const QpProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& y,
                           const Eigen::Ref<const Eigen::VectorXd>& z);
/// The same with `work` for the products of a sparse problem (variables() + rows() entries; a
/// dense problem does not use it). No allocation.
KktResiduals kkt_residuals(const QpProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& y,
                           const Eigen::Ref<const Eigen::VectorXd>& z,
                           Eigen::Ref<Eigen::VectorXd> work);

/// The defect of handing `problem` to a backend that takes only the dense form: kind
/// form_not_taken for a sparse problem, none for a dense one. No allocation.
inline ProblemDefect dense_form_defect(const QpProblem& problem) {
  return problem.is_sparse() ? ProblemDefect{DefectKind::form_not_taken, -1, -1} : ProblemDefect{};
}

/// Projects x onto [lb, ub] of the problem and replaces non-finite entries by the nearest
/// finite point of the box (0 if inside). Used for the safe x of a failed solve. No allocation.
void project_onto_bounds(const QpProblem& problem, Eigen::Ref<Eigen::VectorXd> x);

}  // namespace hitask
