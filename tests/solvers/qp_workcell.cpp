#include "qp_workcell.hpp"

#include <string>
#include <vector>

#include "qp_random.hpp"

namespace hitask::test {

using detail::bounds_for;
using detail::kInf;
using detail::multiplier_for;
using detail::Random;
using detail::Role;

namespace {

Role random_role(Random& rnd, bool allow_equality) {
  const int pick = rnd.integer(0, allow_equality ? 9 : 8);
  if (pick <= 3)
    return Role::inactive;
  if (pick <= 5)
    return pick == 4 ? Role::upper : Role::lower;
  if (pick == 6)
    return Role::degenerate_upper;
  if (pick <= 8)
    return pick == 7 ? Role::degenerate_lower : Role::inactive;
  return Role::equality;
}

}  // namespace

CatalogueProblem workcell_level(const WorkcellSpec& spec) {
  Random rnd(spec.seed);
  const int per_arm = spec.joints + spec.task_rows;
  const int n = spec.arms * per_arm;
  const int coupling_rows = spec.coupling ? spec.arms - 1 : 0;
  const int base_rows = spec.arms * (spec.task_rows + spec.hard_rows) + coupling_rows;
  const int m = base_rows + spec.duplicates;
  CatalogueProblem c;
  c.name = "workcell arms=" + std::to_string(spec.arms) + " n=" + std::to_string(n) +
           " m=" + std::to_string(m) + " rho=" + std::to_string(spec.rho) +
           (spec.singular_arms ? " singular" : "") + " seed=" + std::to_string(spec.seed);
  c.problem.reserve({n, m});
  QpProblem& p = c.problem;
  const auto joint = [&](int arm, int k) { return arm * per_arm + k; };
  const auto slack = [&](int arm, int t) { return arm * per_arm + spec.joints + t; };

  bool singular = false;
  for (int arm = 0; arm < spec.arms; ++arm) {
    const double rho = spec.singular_arms && arm % 2 == 1 ? 0.0 : spec.rho;
    singular = singular || rho == 0.0;
    for (int k = 0; k < spec.joints; ++k)
      p.H()(joint(arm, k), joint(arm, k)) = rho;
    for (int t = 0; t < spec.task_rows; ++t)
      p.H()(slack(arm, t), slack(arm, t)) = 1.0;
  }
  int row = 0;
  std::vector<Role> row_role(static_cast<std::size_t>(m), Role::inactive);
  for (int arm = 0; arm < spec.arms; ++arm) {
    for (int t = 0; t < spec.task_rows; ++t, ++row) {  // J qd - s = b
      for (int k = 0; k < spec.joints; ++k)
        p.C()(row, joint(arm, k)) = rnd.normal();
      p.C()(row, slack(arm, t)) = -1.0;
      row_role[static_cast<std::size_t>(row)] = Role::equality;
    }
    for (int h = 0; h < spec.hard_rows; ++h, ++row) {  // a few joints of the arm
      for (int k = 0; k < spec.joints; ++k) {
        if (rnd.chance(0.5))
          p.C()(row, joint(arm, k)) = rnd.normal();
      }
      p.C()(row, joint(arm, rnd.integer(0, spec.joints - 1))) = 1.0 + rnd.uniform(0.0, 1.0);
      row_role[static_cast<std::size_t>(row)] = random_role(rnd, true);
    }
  }
  for (int arm = 0; arm + 1 < spec.arms && spec.coupling; ++arm, ++row) {
    p.C()(row, joint(arm, spec.joints - 1)) = 1.0;
    p.C()(row, joint(arm + 1, 0)) = -1.0;
    p.C()(row, joint(arm + 1, 1)) = rnd.normal();
    row_role[static_cast<std::size_t>(row)] = random_role(rnd, false);
  }
  for (int d = 0; d < spec.duplicates; ++d, ++row) {
    const int from = rnd.integer(0, base_rows - 1);
    p.C().row(row) = p.C().row(from);
    row_role[static_cast<std::size_t>(row)] = row_role[static_cast<std::size_t>(from)];
  }

  // The chosen KKT point: x*, roles' multipliers, bounds through x*, g from stationarity.
  Eigen::VectorXd x(n), y = Eigen::VectorXd::Zero(m), z = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j)
    x(j) = rnd.uniform(-1.0, 1.0);
  const Eigen::VectorXd cx = p.C() * x;
  std::vector<double> bound_lo(static_cast<std::size_t>(m)), bound_hi(static_cast<std::size_t>(m));
  for (int i = 0; i < base_rows; ++i) {
    const Role role = row_role[static_cast<std::size_t>(i)];
    bounds_for(role, cx(i), rnd, p.lbC()(i), p.ubC()(i));
    y(i) = multiplier_for(role, rnd);
  }
  // A duplicate repeats its row's bounds; its multiplier has the row's sign.
  for (int i = base_rows; i < m; ++i) {
    for (int from = 0; from < base_rows; ++from) {
      if (p.C().row(from) == p.C().row(i)) {
        p.lbC()(i) = p.lbC()(from);
        p.ubC()(i) = p.ubC()(from);
        const Role role = row_role[static_cast<std::size_t>(from)];
        y(i) = role == Role::equality ? rnd.uniform(-1.0, 1.0) : multiplier_for(role, rnd);
        break;
      }
    }
  }
  for (int arm = 0; arm < spec.arms; ++arm) {
    for (int k = 0; k < spec.joints; ++k) {
      const int j = joint(arm, k);
      const Role role = rnd.chance(0.3)
                            ? (rnd.chance(0.5) ? Role::upper : Role::lower)
                            : (rnd.chance(0.1) ? Role::degenerate_lower : Role::inactive);
      bounds_for(role, x(j), rnd, p.lb()(j), p.ub()(j));
      z(j) = multiplier_for(role, rnd);
    }
    for (int t = 0; t < spec.task_rows; ++t) {
      p.lb()(slack(arm, t)) = -kInf;
      p.ub()(slack(arm, t)) = kInf;
    }
  }
  p.g() = -(p.H() * x + p.C().transpose() * y + z);
  c.x_star = x;
  c.objective = p.objective(x);
  c.unique = !singular;
  return c;
}

}  // namespace hitask::test
