#include "qp_hard_problems.hpp"

#include <cmath>
#include <string>

#include "qp_random.hpp"

namespace hitask::test {

using namespace detail;  // NOLINT: the generators are written in its terms

namespace {

// Bounds and g from the roles of the m rows and n bounds at x*: the rows' and bounds' values at
// x* sit on the bounds their role names, multipliers come from the roles, and g closes the
// stationarity H x* + g + C'y + z = 0.
void close_kkt(CatalogueProblem& c, const std::vector<Role>& roles, Random& rnd) {
  QpProblem& p = c.problem;
  const int n = p.variables();
  const int m = p.rows();
  Eigen::VectorXd y(m);
  Eigen::VectorXd z(n);
  const Eigen::VectorXd cx = p.C() * c.x_star;
  for (int i = 0; i < m; ++i) {
    const Role role = roles[static_cast<std::size_t>(i)];
    y(i) = multiplier_for(role, rnd);
    bounds_for(role, cx(i), rnd, p.lbC()(i), p.ubC()(i));
  }
  for (int j = 0; j < n; ++j) {
    const Role role = roles[static_cast<std::size_t>(m + j)];
    z(j) = multiplier_for(role, rnd);
    bounds_for(role, c.x_star(j), rnd, p.lb()(j), p.ub()(j));
  }
  p.g() = -(p.H() * c.x_star + p.C().transpose() * y + z);
  c.objective = p.objective(c.x_star);
}

Role strong(Random& rnd, double equality_share) {
  if (rnd.chance(equality_share))
    return Role::equality;
  return rnd.chance(0.5) ? Role::upper : Role::lower;
}

// `count` distinct random indices in [0, total) marked with `role_of()`, skipping marked ones.
template <class RoleOf>
void mark(std::vector<Role>& roles, int begin, int end, int count, Random& rnd, RoleOf role_of) {
  std::vector<int> order;
  for (int k = begin; k < end; ++k) {
    if (roles[static_cast<std::size_t>(k)] == Role::inactive)
      order.push_back(k);
  }
  std::shuffle(order.begin(), order.end(), rnd.engine);
  for (int q = 0; q < count && q < static_cast<int>(order.size()); ++q)
    roles[static_cast<std::size_t>(order[static_cast<std::size_t>(q)])] = role_of();
}

CatalogueProblem start(const std::string& name, int n, int m, Random& rnd) {
  CatalogueProblem c;
  c.name = name;
  c.problem.reserve({n, m});
  c.problem.C() = rnd.normal_matrix(m, n);
  c.x_star.resize(n);
  for (int j = 0; j < n; ++j)
    c.x_star(j) = rnd.uniform(-1.0, 1.0);
  return c;
}

Eigen::MatrixXd low_rank_psd(int n, int rank, Random& rnd) {
  if (rank == 0)
    return Eigen::MatrixXd::Zero(n, n);
  const Eigen::MatrixXd b = rnd.normal_matrix(rank, n) / std::sqrt(static_cast<double>(rank));
  Eigen::MatrixXd h = b.transpose() * b;
  return 0.5 * (h + h.transpose());
}

// The nearest power of two: scaling by it is exact.
double power_of_two(double decades, Random& rnd) {
  const double exponent = rnd.uniform(-decades, decades) * std::log2(10.0);
  return std::ldexp(1.0, static_cast<int>(std::lround(exponent)));
}

std::string size_name(int n, int m) {
  return " n=" + std::to_string(n) + " m=" + std::to_string(m);
}

}  // namespace

CatalogueProblem lp_like_problem(int n, int m, int hessian_rank, std::uint32_t seed) {
  Random rnd(seed);
  CatalogueProblem c = start("lp-like rank(H)=" + std::to_string(hessian_rank) + size_name(n, m) +
                                 " seed=" + std::to_string(seed),
                             n, m, rnd);
  c.problem.H() = low_rank_psd(n, hessian_rank, rnd);
  c.condition = hessian_rank < n ? std::numeric_limits<double>::infinity() : 1.0;
  std::vector<Role> roles(static_cast<std::size_t>(m + n), Role::inactive);
  // A vertex: n independent constraints (random rows and unit vectors are independent a.s.)
  // with nonzero multipliers make the optimum unique even where H is zero.
  mark(roles, 0, m + n, n, rnd, [&] { return strong(rnd, 0.1); });
  close_kkt(c, roles, rnd);
  return c;
}

CatalogueProblem degenerate_vertex_problem(int n, int m, int extra_active, int hessian_rank,
                                           std::uint32_t seed) {
  Random rnd(seed);
  CatalogueProblem c = start("degenerate vertex +" + std::to_string(extra_active) +
                                 " rank(H)=" + std::to_string(hessian_rank) + size_name(n, m) +
                                 " seed=" + std::to_string(seed),
                             n, m, rnd);
  c.problem.H() = low_rank_psd(n, hessian_rank, rnd);
  c.condition = hessian_rank < n ? std::numeric_limits<double>::infinity() : 1.0;
  std::vector<Role> roles(static_cast<std::size_t>(m + n), Role::inactive);
  mark(roles, 0, m + n, n, rnd, [&] { return strong(rnd, 0.0); });
  // More rows through the vertex, each holding with a zero multiplier.
  mark(roles, 0, m, extra_active, rnd,
       [&] { return rnd.chance(0.5) ? Role::degenerate_upper : Role::degenerate_lower; });
  close_kkt(c, roles, rnd);
  return c;
}

CatalogueProblem rank_deficient_problem(int n, int independent, int dependent, int inequality_rows,
                                        std::uint32_t seed) {
  Random rnd(seed);
  const int m = independent + dependent + inequality_rows;
  CatalogueProblem c =
      start("rank-deficient equalities " + std::to_string(independent) + "+" +
                std::to_string(dependent) + size_name(n, m) + " seed=" + std::to_string(seed),
            n, m, rnd);
  QpProblem& p = c.problem;
  p.H() = random_spd(n, 1e3, false, rnd);
  c.condition = 1e3;
  // Rows independent..independent+dependent are copies or sums of the first `independent`.
  for (int k = 0; k < dependent; ++k) {
    const int row = independent + k;
    const int kind = k % 3;
    p.C().row(row) = p.C().row(rnd.integer(0, independent - 1));
    for (int extra = 0; extra < kind; ++extra)
      p.C().row(row) += rnd.uniform(-2.0, 2.0) * p.C().row(rnd.integer(0, independent - 1));
  }
  std::vector<Role> roles(static_cast<std::size_t>(m + n), Role::inactive);
  for (int i = 0; i < independent + dependent; ++i)
    roles[static_cast<std::size_t>(i)] = Role::equality;
  // Some inequality rows and bounds active too, keeping the active count below n.
  const int room = std::max(0, n - independent);
  mark(roles, independent + dependent, m + n, room / 2, rnd, [&] { return strong(rnd, 0.0); });
  close_kkt(c, roles, rnd);
  return c;
}

ScaledProblem badly_scaled(const CatalogueProblem& base, double decades, std::uint32_t seed) {
  Random rnd(seed);
  const QpProblem& b = base.problem;
  const int n = b.variables();
  const int m = b.rows();
  ScaledProblem out;
  out.base = base;
  out.column_scale.resize(n);
  out.row_scale.resize(m);
  for (int j = 0; j < n; ++j)
    out.column_scale(j) = power_of_two(decades, rnd);
  for (int i = 0; i < m; ++i)
    out.row_scale(i) = power_of_two(decades, rnd);
  out.cost_scale = power_of_two(0.1 * decades, rnd);
  const Eigen::VectorXd& d = out.column_scale;
  const Eigen::VectorXd& e = out.row_scale;
  const double cost = out.cost_scale;
  CatalogueProblem& c = out.scaled;
  c.name = base.name + " scaled over 1e+-" + std::to_string(static_cast<int>(decades));
  c.problem.reserve(b.dims());
  QpProblem& p = c.problem;
  p.H() = cost * d.asDiagonal() * b.H() * d.asDiagonal();
  p.g() = cost * d.cwiseProduct(b.g());
  p.C() = e.asDiagonal() * b.C() * d.asDiagonal();
  p.lbC() = e.cwiseProduct(b.lbC());
  p.ubC() = e.cwiseProduct(b.ubC());
  p.lb() = b.lb().cwiseQuotient(d);
  p.ub() = b.ub().cwiseQuotient(d);
  c.x_star = base.x_star.cwiseQuotient(d);
  c.unique = base.unique;
  c.condition = base.condition;
  c.objective = cost * base.objective;
  return out;
}

std::vector<CatalogueProblem> hard_catalogue() {
  std::vector<CatalogueProblem> out;
  std::uint32_t seed = 7000;
  for (int n : {50, 120, 250}) {
    out.push_back(lp_like_problem(n, 2 * n, 0, ++seed));
    out.push_back(lp_like_problem(n, 3 * n, n / 10, ++seed));
    out.push_back(degenerate_vertex_problem(n, 2 * n, n / 5, 0, ++seed));
    out.push_back(degenerate_vertex_problem(n, 3 * n, n / 2, n / 20, ++seed));
    out.push_back(rank_deficient_problem(n, n / 4, n / 4, n, ++seed));
    RandomQpSpec spec;
    spec.variables = n;
    spec.rows = 5 * n;
    spec.condition = 1e3;
    spec.active_fraction = 0.7;
    spec.seed = ++seed;
    out.push_back(random_known_optimum(spec));
  }
  // One of each at the top of the range.
  out.push_back(lp_like_problem(500, 600, 10, ++seed));
  out.push_back(rank_deficient_problem(500, 60, 40, 200, ++seed));
  return out;
}

std::vector<ScaledProblem> scaled_catalogue() {
  std::vector<ScaledProblem> out;
  std::uint32_t seed = 8000;
  for (double decades : {3.0, 10.0, 25.0, 45.0}) {
    RandomQpSpec spec;
    spec.variables = 60;
    spec.rows = 90;
    spec.condition = 1e2;
    spec.seed = ++seed;
    const CatalogueProblem random = random_known_optimum(spec);
    out.push_back(badly_scaled(random, decades, ++seed));
    const CatalogueProblem lp_like = lp_like_problem(50, 100, 5, ++seed);
    out.push_back(badly_scaled(lp_like, decades, ++seed));
    const CatalogueProblem rank_deficient = rank_deficient_problem(50, 10, 5, 40, ++seed);
    out.push_back(badly_scaled(rank_deficient, decades, ++seed));
  }
  return out;
}

}  // namespace hitask::test
