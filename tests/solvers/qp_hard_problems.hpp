// The hard classes of the QP catalogue, 50 to 500 variables, each built from a chosen KKT point
// like the rest of it: LP-like problems (H of low rank or zero), far more rows than variables,
// degenerate vertices (more constraints active than variables), rank-deficient equality rows,
// and badly scaled copies of well-scaled problems.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "qp_catalogue.hpp"

namespace hitask::test {

/// An LP-like problem: H = B'B with B of `hessian_rank` rows (0: a linear program), an optimum
/// at a vertex where n independent constraints hold with nonzero multipliers.
CatalogueProblem lp_like_problem(int variables, int rows, int hessian_rank, std::uint32_t seed);

/// A vertex of an LP-like problem (H of rank `hessian_rank`) at which `extra_active` rows more
/// than the n needed are active with zero multipliers.
CatalogueProblem degenerate_vertex_problem(int variables, int rows, int extra_active,
                                           int hessian_rank, std::uint32_t seed);

/// A strictly convex problem whose `independent` equality rows come with `dependent` more: exact
/// copies and sums of two or three of them, consistent at the optimum.
CatalogueProblem rank_deficient_problem(int variables, int independent, int dependent,
                                        int inequality_rows, std::uint32_t seed);

/// A well-scaled problem and a badly scaled copy: x = D x~, rows scaled by E, the objective by
/// c, every factor a power of two so the copy is the same problem exactly (no rounding).
struct ScaledProblem {
  CatalogueProblem scaled;
  CatalogueProblem base;
  Eigen::VectorXd column_scale;  ///< D
  Eigen::VectorXd row_scale;     ///< E
  double cost_scale = 1.0;       ///< c
};

/// The copy of `base` with D and E spread over +-`decades` decades and c over a tenth of that.
ScaledProblem badly_scaled(const CatalogueProblem& base, double decades, std::uint32_t seed);

/// The LP-like, many-row, degenerate and rank-deficient problems of 50 to 500 variables.
std::vector<CatalogueProblem> hard_catalogue();

/// Badly scaled copies of catalogue problems, over up to +-45 decades: their entries reach
/// beyond 1e85 and below 1e-85, inside the supported range (qp_check.hpp).
std::vector<ScaledProblem> scaled_catalogue();

}  // namespace hitask::test
