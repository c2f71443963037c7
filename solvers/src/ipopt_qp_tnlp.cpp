#include "ipopt_qp_tnlp.hpp"

#include <algorithm>
#include <cmath>

namespace hitask::detail {

namespace {

using Ipopt::Index;
using Ipopt::Number;

double to_ipopt_lower(double v) {
  return std::isfinite(v) ? std::max(v, -kIpoptInfinity) : -kIpoptInfinity;
}
double to_ipopt_upper(double v) {
  return std::isfinite(v) ? std::min(v, kIpoptInfinity) : kIpoptInfinity;
}

// The sparsity patterns are read off the problem at each solve (Ipopt asks once per
// OptimizeTNLP call): exact zeros of C and of the lower triangle of H are left out.
Index count_jacobian(const QpProblem& p) {
  Index count = 0;
  const auto C = p.C();
  for (int j = 0; j < p.variables(); ++j) {
    for (int i = 0; i < p.rows(); ++i)
      count += C(i, j) != 0.0 ? 1 : 0;
  }
  return count;
}

Index count_hessian(const QpProblem& p) {
  Index count = 0;
  const auto H = p.H();
  for (int j = 0; j < p.variables(); ++j) {
    for (int i = j; i < p.variables(); ++i)
      count += H(i, j) != 0.0 ? 1 : 0;
  }
  return count;
}

}  // namespace

QpTnlp::QpTnlp(QpDims capacity) {
  const Eigen::Index n = capacity.variables;
  const Eigen::Index m = capacity.rows;
  start_x_.setZero(n);
  start_lambda_.setZero(m);
  start_z_lower_.setZero(n);
  start_z_upper_.setZero(n);
  x_.setZero(n);
  y_.setZero(m);
  z_.setZero(n);
  z_lower_.setZero(n);
  z_upper_.setZero(n);
  work_.setZero(n);
}

bool QpTnlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                          IndexStyleEnum& index_style) {
  n = problem_->variables();
  m = problem_->rows();
  nnz_jac_g = count_jacobian(*problem_);
  nnz_h_lag = count_hessian(*problem_);
  index_style = C_STYLE;
  return true;
}

bool QpTnlp::get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) {
  for (Index j = 0; j < n; ++j) {
    x_l[j] = to_ipopt_lower(problem_->lb()(j));
    x_u[j] = to_ipopt_upper(problem_->ub()(j));
  }
  for (Index i = 0; i < m; ++i) {
    g_l[i] = to_ipopt_lower(problem_->lbC()(i));
    g_u[i] = to_ipopt_upper(problem_->ubC()(i));
    if (equality_relaxation_ > 0.0 && g_l[i] == g_u[i]) {
      g_l[i] -= equality_relaxation_;
      g_u[i] += equality_relaxation_;
    }
  }
  return true;
}

bool QpTnlp::get_constraints_linearity(Index m, LinearityType* const_types) {
  std::fill(const_types, const_types + m, LINEAR);
  return true;
}

bool QpTnlp::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L,
                                Number* z_U, Index m, bool init_lambda, Number* lambda) {
  if (init_x)
    std::copy_n(start_x_.data(), n, x);
  if (init_z) {
    std::copy_n(start_z_lower_.data(), n, z_L);
    std::copy_n(start_z_upper_.data(), n, z_U);
  }
  if (init_lambda)
    std::copy_n(start_lambda_.data(), m, lambda);
  return true;
}

bool QpTnlp::eval_f(Index n, const Number* x, bool, Number& obj_value) {
  const Eigen::Map<const Eigen::VectorXd> xv(x, n);
  work_.head(n).noalias() = problem_->H() * xv;
  obj_value = 0.5 * xv.dot(work_.head(n)) + problem_->g().dot(xv);
  return std::isfinite(obj_value);
}

bool QpTnlp::eval_grad_f(Index n, const Number* x, bool, Number* grad_f) {
  const Eigen::Map<const Eigen::VectorXd> xv(x, n);
  Eigen::Map<Eigen::VectorXd> grad(grad_f, n);
  grad.noalias() = problem_->H() * xv;
  grad += problem_->g();
  return true;
}

bool QpTnlp::eval_g(Index n, const Number* x, bool, Index m, Number* g) {
  const Eigen::Map<const Eigen::VectorXd> xv(x, n);
  Eigen::Map<Eigen::VectorXd> gv(g, m);
  gv.noalias() = problem_->C() * xv;
  return true;
}

bool QpTnlp::eval_jac_g(Index n, const Number*, bool, Index m, Index, Index* iRow, Index* jCol,
                        Number* values) {
  const auto C = problem_->C();
  Index k = 0;
  for (Index j = 0; j < n; ++j) {
    for (Index i = 0; i < m; ++i) {
      if (C(i, j) == 0.0)
        continue;
      if (values == nullptr) {
        iRow[k] = i;
        jCol[k] = j;
      } else {
        values[k] = C(i, j);
      }
      ++k;
    }
  }
  return true;
}

bool QpTnlp::eval_h(Index n, const Number*, bool, Number obj_factor, Index, const Number*, bool,
                    Index, Index* iRow, Index* jCol, Number* values) {
  // Linear constraints contribute nothing: the Hessian of the Lagrangian is obj_factor * H.
  const auto H = problem_->H();
  Index k = 0;
  for (Index j = 0; j < n; ++j) {
    for (Index i = j; i < n; ++i) {
      if (H(i, j) == 0.0)
        continue;
      if (values == nullptr) {
        iRow[k] = i;
        jCol[k] = j;
      } else {
        values[k] = obj_factor * H(i, j);
      }
      ++k;
    }
  }
  return true;
}

void QpTnlp::finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                               const Number* z_U, Index m, const Number*, const Number* lambda,
                               Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  // Ipopt may call this with null arrays when it stops before its first iterate.
  if (x == nullptr)
    return;
  std::copy_n(x, n, x_.data());
  for (Index j = 0; j < n; ++j) {
    z_lower_(j) = z_L != nullptr ? z_L[j] : 0.0;
    z_upper_(j) = z_U != nullptr ? z_U[j] : 0.0;
    z_(j) = z_upper_(j) - z_lower_(j);
  }
  for (Index i = 0; i < m; ++i)
    y_(i) = lambda != nullptr ? lambda[i] : 0.0;
  finalized_ = true;
}

}  // namespace hitask::detail
