#include "active_set_equilibration.hpp"

#include <algorithm>
#include <cmath>

#include "hitask/core/qp_check.hpp"

namespace hitask::detail {

namespace {

// The power of two nearest to 1 / sqrt(norm) (1 for a zero or non-finite norm): scaling by it
// is exact. The exponent is kept within +-400 so that products of factors stay normal numbers.
double inverse_sqrt_power_of_two(double norm) {
  if (!(norm > 0.0) || !std::isfinite(norm))
    return 1.0;
  const long exponent = std::lround(-0.5 * std::log2(norm));
  return std::ldexp(1.0, static_cast<int>(std::clamp(exponent, -400L, 400L)));
}

double inverse_power_of_two(double norm) {
  if (!(norm > 0.0) || !std::isfinite(norm))
    return 1.0;
  const long exponent = std::lround(-std::log2(norm));
  return std::ldexp(1.0, static_cast<int>(std::clamp(exponent, -400L, 400L)));
}

// True if scaling the finite `value` gave a finite result: an overflow would change the problem.
bool kept(double value, double scaled) {
  return !std::isfinite(value) || std::isfinite(scaled);
}

}  // namespace

void Equilibration::reserve(QpDims capacity) {
  scaled_.reserve(capacity);
  column_.setOnes(capacity.variables);
  row_.setOnes(capacity.rows);
  norm_.setZero(capacity.variables + capacity.rows);
}

bool Equilibration::scale(const QpProblem& p, int iterations) {
  const int n = p.variables();
  const int m = p.rows();
  scaled_.resize(p.dims());
  auto H = scaled_.H();
  auto C = scaled_.C();
  H = p.H();
  C = p.C();
  column_.head(n).setOnes();
  row_.head(m).setOnes();
  for (int pass = 0; pass < iterations; ++pass) {
    // Infinity norms of the columns of [H; C] and of the rows of C.
    for (int j = 0; j < n; ++j) {
      const double h = n > 0 ? H.col(j).cwiseAbs().maxCoeff() : 0.0;
      const double c = m > 0 ? C.col(j).cwiseAbs().maxCoeff() : 0.0;
      norm_[j] = inverse_sqrt_power_of_two(std::max(h, c));
    }
    for (int i = 0; i < m; ++i)
      norm_[n + i] = inverse_sqrt_power_of_two(C.row(i).cwiseAbs().maxCoeff());
    bool changed = false;
    for (int k = 0; k < n + m; ++k)
      changed = changed || norm_[k] != 1.0;
    if (!changed)
      break;
    const auto d = norm_.head(n);
    const auto e = norm_.segment(n, m);
    // In place, entry by entry: a product expression would assume aliasing and allocate.
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i)
        H(i, j) *= d[i] * d[j];
      for (int i = 0; i < m; ++i)
        C(i, j) *= e[i] * d[j];
    }
    column_.head(n).array() *= d.array();
    row_.head(m).array() *= e.array();
  }
  const auto d = column_.head(n);
  const auto e = row_.head(m);
  scaled_.g() = d.cwiseProduct(p.g());
  // The objective to about one: the mean column norm of H, or |g| if larger.
  double h_norm = 0.0;
  for (int j = 0; j < n; ++j)
    h_norm += H.col(j).cwiseAbs().maxCoeff();
  h_norm = n > 0 ? h_norm / n : 0.0;
  const double g_norm = n > 0 ? scaled_.g().cwiseAbs().maxCoeff() : 0.0;
  cost_ = inverse_power_of_two(std::max(h_norm, g_norm));
  H *= cost_;
  scaled_.g() *= cost_;
  scaled_.lbC() = e.cwiseProduct(p.lbC());
  scaled_.ubC() = e.cwiseProduct(p.ubC());
  scaled_.lb() = p.lb().cwiseQuotient(d);
  scaled_.ub() = p.ub().cwiseQuotient(d);

  bool identity = cost_ == 1.0;
  for (int j = 0; j < n; ++j) {
    identity = identity && d[j] == 1.0;
    if (!kept(p.lb()[j], scaled_.lb()[j]) || !kept(p.ub()[j], scaled_.ub()[j]) ||
        !std::isfinite(scaled_.g()[j]))
      return false;
  }
  for (int i = 0; i < m; ++i) {
    identity = identity && e[i] == 1.0;
    if (!kept(p.lbC()[i], scaled_.lbC()[i]) || !kept(p.ubC()[i], scaled_.ubC()[i]))
      return false;
  }
  return !identity && H.allFinite() && C.allFinite();
}

bool Equilibration::scale_box(const QpProblem& p) {
  const int n = p.variables();
  const int m = p.rows();
  scaled_.resize(p.dims());
  auto d = column_.head(n);
  auto e = row_.head(m);
  for (int j = 0; j < n; ++j) {
    double size = 1.0;
    for (const double bound : {p.lb()[j], p.ub()[j]}) {
      if (std::isfinite(bound))
        size = std::max(size, std::abs(bound));
    }
    d[j] = 1.0 / inverse_power_of_two(size);
  }
  for (int i = 0; i < m; ++i) {
    double largest = 0.0;
    for (int j = 0; j < n; ++j)
      largest = std::max(largest, std::abs(p.C()(i, j)) * d[j]);
    e[i] = inverse_power_of_two(largest);
  }
  cost_ = 1.0;
  scaled_.H().setIdentity();
  scaled_.g().setZero();
  auto C = scaled_.C();
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i)
      C(i, j) = p.C()(i, j) * (e[i] * d[j]);
  }
  scaled_.lbC() = e.cwiseProduct(p.lbC());
  scaled_.ubC() = e.cwiseProduct(p.ubC());
  scaled_.lb() = p.lb().cwiseQuotient(d);
  scaled_.ub() = p.ub().cwiseQuotient(d);
  for (int i = 0; i < m; ++i) {
    if (!kept(p.lbC()[i], scaled_.lbC()[i]) || !kept(p.ubC()[i], scaled_.ubC()[i]))
      return false;
  }
  return C.allFinite();
}

void Equilibration::unscale_point(const Eigen::Ref<const Eigen::VectorXd>& y,
                                  Eigen::Ref<Eigen::VectorXd> x) const {
  x = column_.head(x.size()).cwiseProduct(y);
}

void Equilibration::unscale(const QpProblem& p, const QpSolution& scaled, QpSolution& out) const {
  const int n = p.variables();
  const int m = p.rows();
  const auto d = column_.head(n);
  const auto e = row_.head(m);
  out.resize(p.dims());
  out.x() = d.cwiseProduct(scaled.x());
  out.row_multipliers() = e.cwiseProduct(scaled.row_multipliers()) / cost_;
  out.bound_multipliers() = scaled.bound_multipliers().cwiseQuotient(d) / cost_;
  out.active = scaled.active;
  out.status = scaled.status;
  out.iterations = scaled.iterations;
  out.objective = p.objective(out.x());
  const KktResiduals r = kkt_residuals(p, out.x(), out.row_multipliers(), out.bound_multipliers());
  out.primal_residual = r.primal;
  out.dual_residual = r.stationarity;
}

}  // namespace hitask::detail
