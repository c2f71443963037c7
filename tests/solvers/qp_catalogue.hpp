// A catalogue of QP test problems with known optima, run against every compiled-in backend.
// Problems are built from a chosen optimum: pick x*, which constraints are active and their
// multipliers, then derive g and the bounds so that the KKT conditions hold at x*.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/qp_problem.hpp"

namespace hitask::test {

enum class Expect { optimal, infeasible };

struct CatalogueProblem {
  std::string name;
  QpProblem problem;
  Expect expect = Expect::optimal;
  /// The optimal objective (Expect::optimal).
  double objective = 0.0;
  /// A minimizer; the unique one if `unique` (H positive definite).
  Eigen::VectorXd x_star;
  bool unique = true;
  /// Condition number of H the problem was built with (1 where not chosen).
  double condition = 1.0;
};

/// How closely a backend must match. Edit here when adding a backend; unknown backends get
/// `loose_tolerance()`.
struct BackendTolerance {
  std::string_view backend;
  double kkt;        ///< kkt_residuals(...).scaled() must not exceed this
  double objective;  ///< |f - f*| <= objective * (1 + |f*|)
  double x;          ///< |x - x*|_inf <= x * (1 + |x*|_inf) when x* is unique
  /// Above this condition number of H the backend may give up, but honestly: a non-usable
  /// status with a finite x in the bounds. If it reports a usable status, the answer must meet
  /// the tolerances above like any other.
  double max_condition = std::numeric_limits<double>::infinity();
};
inline constexpr BackendTolerance kBackendTolerances[] = {
    {"active_set", 1e-8, 1e-8, 1e-6},
    {"ipopt", 1e-8, 1e-8, 1e-3},        // measured max: kkt 3e-10, f 1e-9, x 3e-4
    {"nlopt_slsqp", 1e-6, 1e-8, 5e-3},  // measured max: kkt 2e-7, f 2e-10, x 2e-3
    // AUGLAG stops with a generic failure at a row-violating point on 2 problems with
    // cond(H) = 1e6 (docs/backends.md); it reports that failure honestly.
    {"nlopt_auglag", 1e-6, 1e-7, 1e-3, 1e5},  // measured max: kkt 1e-7, f 5e-9, x 9e-5
    {"sparse_ldl_ip", 1e-8, 1e-8, 1e-3},
};
BackendTolerance loose_tolerance();
BackendTolerance tolerance_for(std::string_view backend);

/// Names of the backends compiled into this build.
std::vector<std::string> available_backends();

/// A random strictly convex QP with a known optimum.
struct RandomQpSpec {
  int variables = 5;
  int rows = 5;
  double condition = 1.0;  ///< condition number of H
  bool diagonal_H = false;
  double active_fraction = 0.5;  ///< share of n constraints active with nonzero multiplier
  bool equalities = true;        ///< some active rows are equalities, some variables fixed
  bool degenerate = true;        ///< some rows active with zero multiplier
  bool bounds = true;            ///< finite bounds on x, some of them active
  std::uint32_t seed = 1;
};
CatalogueProblem random_known_optimum(const RandomQpSpec& spec);

/// The paper's level shape: w = [qd; s], H = diag(rho I, I), rows [A -I; Abar 0], bounds on
/// qd only. rho = 0 makes H semi-definite. With zero_g (the paper's case, g = 0) every joint
/// bound is active; otherwise g has a qd part and few bounds are active.
CatalogueProblem paper_level(int joints, int soft_rows, int hard_rows, double rho, bool zero_g,
                             std::uint32_t seed);

/// A level of a joint-space equality task in the paper's shape, with general coefficients:
/// w = [qd; s], H = diag(rho I, h), rows [a_i e_joint(i)' c_i e_i'; Abar 0] with the soft rows
/// equalities and a linear term on the slacks. Every slack is one that the in-house solver
/// eliminates (ActiveSetSettings::eliminate_equality_slacks). rho = 0 makes H semi-definite.
CatalogueProblem joint_task_level(int joints, int soft_rows, int hard_rows, double rho,
                                  std::uint32_t seed);

/// Infeasible problems of a few kinds (0..3), see the source.
CatalogueProblem infeasible_problem(int variables, int kind, std::uint32_t seed);

/// Small problems solved by hand.
std::vector<CatalogueProblem> hand_problems();

/// A sequence of slowly drifting problems, like consecutive control cycles: every entry moves
/// sinusoidally by a small amplitude around a base problem with a known optimum.
class DriftingQp {
 public:
  /// `base` gives the shape; `amplitude` is the relative size of the drift, `period` its period
  /// in ticks.
  DriftingQp(CatalogueProblem base, double amplitude, double period, std::uint32_t seed);
  /// Writes tick t into `out` (sized like the base). With matrices_change false only g and the
  /// bounds drift.
  void write(int tick, bool matrices_change, QpProblem& out) const;
  const QpProblem& base() const { return base_.problem; }

 private:
  CatalogueProblem base_;
  double amplitude_;
  double omega_;
  Eigen::MatrixXd h_direction_, c_phase_, c_scale_;
  Eigen::VectorXd g_phase_, row_phase_, bound_phase_;
};

/// The benchmark's anchor shape: n = 15, 20 two-sided rows and 15 finite bounds, about 14
/// constraints active at the optimum; dense H with condition number 10.
CatalogueProblem anchor_problem(std::uint32_t seed);

/// The whole catalogue, deterministic.
std::vector<CatalogueProblem> qp_catalogue();

/// The capacity every catalogue problem fits into.
QpDims catalogue_capacity(const std::vector<CatalogueProblem>& catalogue);

/// The same problem in the sparse form: H's upper triangle and C without their exact zeros.
QpProblem sparse_form(const QpProblem& dense);

}  // namespace hitask::test
