// A hitask QP seen through Ipopt's TNLP interface (private to hitask::solvers).
//
// Ipopt solves  min f(x)  s.t.  g_l <= g(x) <= g_u,  x_l <= x <= x_u  with the Lagrangian
// f + g'lambda - z_L'(x - x_l) + z_U'(x - x_u), z_L, z_U >= 0. For our QP g(x) = C x, so the
// stationarity condition reads H x + g + C'lambda - z_L + z_U = 0: lambda is already our row
// multiplier y (positive at an upper bound) and z = z_U - z_L is our bound multiplier.
#pragma once

#include <Eigen/Core>
#include <IpTNLP.hpp>

#include "hitask/core/qp_problem.hpp"

namespace hitask::detail {

/// Ipopt's value for "no bound" (the defaults of nlp_lower_bound_inf / nlp_upper_bound_inf,
/// which the backend also sets explicitly). Our infinite bounds are passed as +-kIpoptInfinity;
/// finite bounds beyond it are clamped to it, i.e. treated as absent.
inline constexpr double kIpoptInfinity = 1e19;

class QpTnlp final : public Ipopt::TNLP {
 public:
  /// Allocates the start and result buffers for problems up to `capacity`.
  explicit QpTnlp(QpDims capacity);

  /// The problem the next OptimizeTNLP call solves; must outlive that call.
  void set_problem(const QpProblem& problem) { problem_ = &problem; }
  /// Ipopt refuses problems with more equality constraints than free variables ("too few
  /// degrees of freedom") even when they are consistent (repeated rows). For those the backend
  /// passes equality rows as the band b -+ `half_width` (0 = native equalities).
  void set_equality_relaxation(double half_width) { equality_relaxation_ = half_width; }

  /// Starting point (first problem().variables() entries are used).
  Eigen::VectorXd& start_x() { return start_x_; }
  /// Starting multipliers in Ipopt's convention, used only if Ipopt asks for them
  /// (warm_start_init_point = yes).
  Eigen::VectorXd& start_lambda() { return start_lambda_; }
  Eigen::VectorXd& start_z_lower() { return start_z_lower_; }
  Eigen::VectorXd& start_z_upper() { return start_z_upper_; }

  /// Results of the last finalize_solution call, converted to our multiplier convention.
  bool finalized() const { return finalized_; }
  void clear_result() { finalized_ = false; }
  const Eigen::VectorXd& x() const { return x_; }
  const Eigen::VectorXd& y() const { return y_; }
  const Eigen::VectorXd& z() const { return z_; }
  /// Ipopt's raw bound multipliers (>= 0), kept for a multiplier warm start.
  const Eigen::VectorXd& z_lower() const { return z_lower_; }
  const Eigen::VectorXd& z_upper() const { return z_upper_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_constraints_linearity(Ipopt::Index m, LinearityType* const_types) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
              Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                   Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
              Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
                  Ipopt::Index nele_jac, Ipopt::Index* iRow, Ipopt::Index* jCol,
                  Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess,
              Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  const QpProblem* problem_ = nullptr;
  double equality_relaxation_ = 0.0;
  Eigen::VectorXd start_x_, start_lambda_, start_z_lower_, start_z_upper_;
  Eigen::VectorXd x_, y_, z_, z_lower_, z_upper_;
  Eigen::VectorXd work_;  // H x for eval_f
  bool finalized_ = false;
};

}  // namespace hitask::detail
