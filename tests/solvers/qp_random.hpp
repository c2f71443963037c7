// Random building blocks of the QP catalogue's generators: a seeded generator, spectra and
// symmetric positive definite matrices, and bounds and multipliers for a constraint's role at a
// chosen optimum.
#pragma once

#include <Eigen/Core>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace hitask::test::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Random {
  explicit Random(std::uint32_t seed) : engine(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(engine); }
  double normal() { return std::normal_distribution<>(0.0, 1.0)(engine); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<>(lo, hi)(engine); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  Eigen::MatrixXd normal_matrix(int r, int c) {
    Eigen::MatrixXd a(r, c);
    for (int j = 0; j < c; ++j) {
      for (int i = 0; i < r; ++i)
        a(i, j) = normal();
    }
    return a;
  }
  std::mt19937 engine;
};

// Eigenvalues log-spaced over [1/sqrt(cond), sqrt(cond)], in random order.
inline Eigen::VectorXd spectrum(int n, double cond, Random& rnd) {
  Eigen::VectorXd eig(n);
  const double half = 0.5 * std::log10(cond);
  for (int j = 0; j < n; ++j) {
    const double t = n == 1 ? 0.0 : static_cast<double>(j) / (n - 1);
    eig(j) = std::pow(10.0, -half + 2.0 * half * t);
  }
  std::shuffle(eig.data(), eig.data() + n, rnd.engine);
  return eig;
}

inline Eigen::MatrixXd random_spd(int n, double cond, bool diagonal, Random& rnd) {
  const Eigen::VectorXd eig = spectrum(n, cond, rnd);
  if (diagonal)
    return eig.asDiagonal();
  const Eigen::MatrixXd q =
      Eigen::HouseholderQR<Eigen::MatrixXd>(rnd.normal_matrix(n, n)).householderQ();
  Eigen::MatrixXd h = q * eig.asDiagonal() * q.transpose();
  return 0.5 * (h + h.transpose());
}

// Roles of a constraint at the chosen optimum.
enum class Role { inactive, upper, lower, equality, degenerate_upper, degenerate_lower };

// Bounds for a two-sided constraint whose value at x* is v.
inline void bounds_for(Role role, double v, Random& rnd, double& lo, double& hi) {
  const auto gap = [&] { return rnd.uniform(0.1, 1.0); };
  const auto maybe_inf = [&](double value, double inf) { return rnd.chance(0.25) ? inf : value; };
  switch (role) {
    case Role::inactive:
      lo = maybe_inf(v - gap(), -kInf);
      hi = maybe_inf(v + gap(), kInf);
      break;
    case Role::upper:
    case Role::degenerate_upper:
      hi = v;
      lo = maybe_inf(v - gap(), -kInf);
      break;
    case Role::lower:
    case Role::degenerate_lower:
      lo = v;
      hi = maybe_inf(v + gap(), kInf);
      break;
    case Role::equality:
      lo = v;
      hi = v;
      break;
  }
}

inline double multiplier_for(Role role, Random& rnd) {
  switch (role) {
    case Role::upper:
      return rnd.uniform(0.1, 2.0);
    case Role::lower:
      return -rnd.uniform(0.1, 2.0);
    case Role::equality:
      return rnd.chance(0.5) ? rnd.uniform(0.1, 2.0) : -rnd.uniform(0.1, 2.0);
    default:
      return 0.0;
  }
}

}  // namespace hitask::test::detail
