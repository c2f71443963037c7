#include "qp_catalogue.hpp"

#include <Eigen/QR>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "hitask/solvers/registry.hpp"
#include "qp_random.hpp"

namespace hitask::test {

namespace {

using namespace detail;  // NOLINT: the generators below are written in its terms

Role strong_role(const RandomQpSpec& spec, Random& rnd) {
  if (spec.equalities && rnd.chance(0.2))
    return Role::equality;
  return rnd.chance(0.5) ? Role::upper : Role::lower;
}

void finish(CatalogueProblem& c) {
  c.objective = c.problem.objective(c.x_star);
}

}  // namespace

BackendTolerance loose_tolerance() {
  return {"", 1e-5, 1e-5, 1e-3};
}

BackendTolerance tolerance_for(std::string_view backend) {
  for (const BackendTolerance& t : kBackendTolerances) {
    if (t.backend == backend)
      return t;
  }
  return loose_tolerance();
}

std::vector<std::string> available_backends() {
  std::vector<std::string> names;
  for (const BackendInfo& info : backends()) {
    if (info.available)
      names.emplace_back(info.name);
  }
  return names;
}

CatalogueProblem random_known_optimum(const RandomQpSpec& spec) {
  Random rnd(spec.seed);
  const int n = spec.variables;
  const int m = spec.rows;
  CatalogueProblem c;
  c.name = "random n=" + std::to_string(n) + " m=" + std::to_string(m) +
           " cond=" + std::to_string(static_cast<long long>(spec.condition)) +
           (spec.diagonal_H ? " diagonal" : "") + " seed=" + std::to_string(spec.seed);
  c.problem.reserve({n, m});
  c.condition = spec.condition;
  QpProblem& p = c.problem;
  p.H() = random_spd(n, spec.condition, spec.diagonal_H, rnd);
  p.C() = rnd.normal_matrix(m, n);
  c.x_star.resize(n);
  for (int j = 0; j < n; ++j)
    c.x_star(j) = rnd.uniform(-1.0, 1.0);

  // Choose which constraints are active with a nonzero multiplier; they must stay linearly
  // independent, so at most n of them (random rows and unit vectors are independent a.s.).
  const int strong = std::min(n, static_cast<int>(std::round(spec.active_fraction * n)));
  std::vector<int> order(static_cast<std::size_t>(m + n));
  for (int k = 0; k < m + n; ++k)
    order[static_cast<std::size_t>(k)] = k;
  std::shuffle(order.begin(), order.end(), rnd.engine);
  std::vector<Role> roles(static_cast<std::size_t>(m + n), Role::inactive);
  int chosen = 0;
  for (int k : order) {
    if (chosen >= strong)
      break;
    if (k >= m && !spec.bounds)
      continue;
    roles[static_cast<std::size_t>(k)] = strong_role(spec, rnd);
    ++chosen;
  }
  if (spec.degenerate) {
    for (int k = 0; k < m; ++k) {
      if (roles[static_cast<std::size_t>(k)] == Role::inactive && rnd.chance(0.2)) {
        roles[static_cast<std::size_t>(k)] =
            rnd.chance(0.5) ? Role::degenerate_upper : Role::degenerate_lower;
      }
    }
  }
  Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd cx = p.C() * c.x_star;
  for (int i = 0; i < m; ++i) {
    const Role role = roles[static_cast<std::size_t>(i)];
    y(i) = multiplier_for(role, rnd);
    bounds_for(role, cx(i), rnd, p.lbC()(i), p.ubC()(i));
  }
  for (int j = 0; j < n; ++j) {
    const Role role = roles[static_cast<std::size_t>(m + j)];
    z(j) = multiplier_for(role, rnd);
    if (!spec.bounds) {
      p.lb()(j) = -kInf;
      p.ub()(j) = kInf;
      continue;
    }
    bounds_for(role, c.x_star(j), rnd, p.lb()(j), p.ub()(j));
  }
  p.g() = -(p.H() * c.x_star + p.C().transpose() * y + z);
  finish(c);
  return c;
}

CatalogueProblem paper_level(int joints, int soft_rows, int hard_rows, double rho, bool zero_g,
                             std::uint32_t seed) {
  Random rnd(seed);
  const int nj = joints;
  const int ms = soft_rows;
  const int n = nj + ms;
  const int m = ms + hard_rows;
  CatalogueProblem c;
  c.name = "paper level joints=" + std::to_string(nj) + " soft=" + std::to_string(ms) +
           " hard=" + std::to_string(hard_rows) + " rho=" + std::to_string(rho) +
           (zero_g ? " g=0" : "") + " seed=" + std::to_string(seed);
  c.unique = rho > 0.0;
  c.problem.reserve({n, m});
  QpProblem& p = c.problem;
  p.H().setZero();
  for (int j = 0; j < nj; ++j)
    p.H()(j, j) = rho;
  for (int j = nj; j < n; ++j)
    p.H()(j, j) = 1.0;
  const Eigen::MatrixXd A = rnd.normal_matrix(ms, nj);
  const Eigen::MatrixXd Abar = rnd.normal_matrix(hard_rows, nj);
  p.C().setZero();
  p.C().topLeftCorner(ms, nj) = A;
  p.C().topRightCorner(ms, ms) = -Eigen::MatrixXd::Identity(ms, ms);
  p.C().bottomLeftCorner(hard_rows, nj) = Abar;

  Eigen::VectorXd qd(nj);
  for (int j = 0; j < nj; ++j)
    qd(j) = rnd.uniform(-1.0, 1.0);
  Eigen::VectorXd s(ms);
  for (int i = 0; i < ms; ++i)
    s(i) = rnd.chance(0.3) ? 0.0 : rnd.uniform(-1.0, 1.0);
  // Stationarity in s: s - y_soft = 0, so the soft rows' multipliers are the slacks.
  const Eigen::VectorXd row_value = A * qd - s;
  for (int i = 0; i < ms; ++i) {
    const Role role = s(i) > 0.0 ? Role::upper : s(i) < 0.0 ? Role::lower : Role::inactive;
    bounds_for(role, row_value(i), rnd, p.lbC()(i), p.ubC()(i));
  }
  Eigen::VectorXd y_hard = Eigen::VectorXd::Zero(hard_rows);
  const Eigen::VectorXd hard_value = Abar * qd;
  for (int i = 0; i < hard_rows; ++i) {
    const Role role =
        rnd.chance(0.3) ? (rnd.chance(0.5) ? Role::upper : Role::lower) : Role::inactive;
    y_hard(i) = multiplier_for(role, rnd);
    bounds_for(role, hard_value(i), rnd, p.lbC()(ms + i), p.ubC()(ms + i));
  }
  // Stationarity in qd: rho qd + g_qd + A' s + Abar' y_hard + z = 0.
  const Eigen::VectorXd rest = rho * qd + A.transpose() * s + Abar.transpose() * y_hard;
  Eigen::VectorXd z(nj);
  p.g().setZero();
  if (zero_g) {
    z = -rest;
  } else {
    for (int j = 0; j < nj; ++j)
      z(j) =
          rnd.chance(0.3) ? multiplier_for(Role::upper, rnd) * (rnd.chance(0.5) ? 1.0 : -1.0) : 0.0;
    p.g().head(nj) = -(rest + z);
  }
  for (int j = 0; j < nj; ++j) {
    const double gap = rnd.uniform(0.1, 1.0);
    if (z(j) > 0.0) {
      p.ub()(j) = qd(j);
      p.lb()(j) = qd(j) - gap;
    } else if (z(j) < 0.0) {
      p.lb()(j) = qd(j);
      p.ub()(j) = qd(j) + gap;
    } else {
      p.lb()(j) = qd(j) - gap;
      p.ub()(j) = qd(j) + rnd.uniform(0.1, 1.0);
    }
  }
  p.lb().tail(ms).setConstant(-kInf);
  p.ub().tail(ms).setConstant(kInf);
  c.x_star.resize(n);
  c.x_star << qd, s;
  finish(c);
  return c;
}

CatalogueProblem joint_task_level(int joints, int soft_rows, int hard_rows, double rho,
                                  std::uint32_t seed) {
  Random rnd(seed);
  const int nj = joints;
  const int ms = soft_rows;
  const int n = nj + ms;
  const int m = ms + hard_rows;
  CatalogueProblem c;
  c.name = "joint task level joints=" + std::to_string(nj) + " soft=" + std::to_string(ms) +
           " hard=" + std::to_string(hard_rows) + " rho=" + std::to_string(rho) +
           " seed=" + std::to_string(seed);
  c.unique = rho > 0.0;
  c.problem.reserve({n, m});
  QpProblem& p = c.problem;
  p.H().setZero();
  p.C().setZero();
  p.g().setZero();
  Eigen::VectorXd qd(nj);
  for (int j = 0; j < nj; ++j) {
    p.H()(j, j) = rho;
    qd(j) = rnd.uniform(-1.0, 1.0);
  }
  // Soft row i: a_i qd_joint(i) + c_i s_i = b_i, an equality, with a slack weight h_i and a
  // linear term g_i on the slack; y_i follows from s_i's stationarity h_i s_i + g_i + c_i y_i = 0.
  Eigen::VectorXd s(ms);
  Eigen::VectorXd y_soft(ms);
  for (int i = 0; i < ms; ++i) {
    const int joint = i % nj;
    const int slack = nj + i;
    const double a = rnd.uniform(0.2, 3.0) * (rnd.chance(0.5) ? 1.0 : -1.0);
    const double coefficient = rnd.uniform(0.5, 2.0) * (rnd.chance(0.7) ? -1.0 : 1.0);
    p.C()(i, joint) = a;
    p.C()(i, slack) = coefficient;
    p.H()(slack, slack) = rnd.uniform(0.5, 2.0);
    s(i) = rnd.uniform(-1.0, 1.0);
    y_soft(i) = multiplier_for(Role::equality, rnd);
    p.g()(slack) = -p.H()(slack, slack) * s(i) - coefficient * y_soft(i);
    p.lbC()(i) = p.ubC()(i) = a * qd(joint) + coefficient * s(i);
  }
  const Eigen::MatrixXd Abar = rnd.normal_matrix(hard_rows, nj);
  p.C().bottomLeftCorner(hard_rows, nj) = Abar;
  Eigen::VectorXd y_hard = Eigen::VectorXd::Zero(hard_rows);
  const Eigen::VectorXd hard_value = Abar * qd;
  for (int i = 0; i < hard_rows; ++i) {
    const Role role =
        rnd.chance(0.4) ? (rnd.chance(0.5) ? Role::upper : Role::lower) : Role::inactive;
    y_hard(i) = multiplier_for(role, rnd);
    bounds_for(role, hard_value(i), rnd, p.lbC()(ms + i), p.ubC()(ms + i));
  }
  // Stationarity in qd: rho qd + g_qd + C_qd' y + z = 0.
  const Eigen::VectorXd rest =
      rho * qd + p.C().topLeftCorner(ms, nj).transpose() * y_soft + Abar.transpose() * y_hard;
  Eigen::VectorXd z(nj);
  for (int j = 0; j < nj; ++j) {
    const Role role =
        rnd.chance(0.3) ? (rnd.chance(0.5) ? Role::upper : Role::lower) : Role::inactive;
    z(j) = multiplier_for(role, rnd);
    bounds_for(role, qd(j), rnd, p.lb()(j), p.ub()(j));
  }
  p.g().head(nj) = -(rest + z);
  p.lb().tail(ms).setConstant(-kInf);
  p.ub().tail(ms).setConstant(kInf);
  c.x_star.resize(n);
  c.x_star << qd, s;
  finish(c);
  return c;
}

CatalogueProblem infeasible_problem(int n, int kind, std::uint32_t seed) {
  Random rnd(seed);
  CatalogueProblem c;
  c.expect = Expect::infeasible;
  c.name = "infeasible kind=" + std::to_string(kind) + " n=" + std::to_string(n) +
           " seed=" + std::to_string(seed);
  const int m = kind == 1 ? 1 : 3;
  c.problem.reserve({n, m});
  QpProblem& p = c.problem;
  p.H() = random_spd(n, 10.0, false, rnd);
  for (int j = 0; j < n; ++j)
    p.g()(j) = rnd.normal();
  switch (kind) {
    case 0: {  // r3 = r1 + r2 but lbC3 exceeds ubC1 + ubC2
      p.C().topRows(2) = rnd.normal_matrix(2, n);
      p.C().row(2) = p.C().row(0) + p.C().row(1);
      p.lbC() << -1.0, -1.0, 2.5;
      p.ubC() << 1.0, 1.0, 3.0;
      break;
    }
    case 1: {  // the box [0, 1]^n and sum x >= n + 0.5
      p.C().setOnes();
      p.lbC()(0) = n + 0.5;
      p.ubC()(0) = kInf;
      p.lb().setZero();
      p.ub().setOnes();
      break;
    }
    case 2: {  // a x = 1 and 2 a x = 3, plus an unrelated row
      p.C().row(0) = rnd.normal_matrix(1, n);
      p.C().row(1) = 2.0 * p.C().row(0);
      p.C().row(2) = rnd.normal_matrix(1, n);
      p.lbC() << 1.0, 3.0, -1.0;
      p.ubC() << 1.0, 3.0, 1.0;
      break;
    }
    default: {  // x_0 fixed at 2 by its bounds, row x_0 <= 1
      p.C().setZero();
      p.C()(0, 0) = 1.0;
      p.C().row(1) = rnd.normal_matrix(1, n);
      p.C().row(2) = rnd.normal_matrix(1, n);
      p.lbC() << -kInf, -1.0, -1.0;
      p.ubC() << 1.0, 1.0, 1.0;
      p.lb()(0) = 2.0;
      p.ub()(0) = 2.0;
      break;
    }
  }
  return c;
}

std::vector<CatalogueProblem> hand_problems() {
  std::vector<CatalogueProblem> out;
  const auto add = [&](std::string name, QpDims dims) -> CatalogueProblem& {
    CatalogueProblem& c = out.emplace_back();
    c.name = std::move(name);
    c.problem.reserve(dims);
    return c;
  };
  {  // min 1/2 x^2 - x: x = 1, f = -1/2
    CatalogueProblem& c = add("hand: unconstrained scalar", {1, 0});
    c.problem.H() << 1.0;
    c.problem.g() << -1.0;
    c.x_star = Eigen::VectorXd::Constant(1, 1.0);
    c.objective = -0.5;
  }
  {  // min 1/2 |x|^2 s.t. x1 + x2 >= 1: x = (1/2, 1/2), f = 1/4
    CatalogueProblem& c = add("hand: one lower row", {2, 1});
    c.problem.H().setIdentity();
    c.problem.C() << 1.0, 1.0;
    c.problem.lbC() << 1.0;
    c.x_star = Eigen::Vector2d(0.5, 0.5);
    c.objective = 0.25;
  }
  {  // min 1/2 (x - 3)^2 s.t. x <= 1: x = 1, f = 1/2 - 3 = -5/2
    CatalogueProblem& c = add("hand: active upper bound", {1, 0});
    c.problem.H() << 1.0;
    c.problem.g() << -3.0;
    c.problem.ub() << 1.0;
    c.x_star = Eigen::VectorXd::Constant(1, 1.0);
    c.objective = -2.5;
  }
  {  // fixed variable x0 = 2, min 1/2 |x|^2: x = (2, 0), f = 2
    CatalogueProblem& c = add("hand: fixed variable", {2, 0});
    c.problem.H().setIdentity();
    c.problem.lb() << 2.0, -1.0;
    c.problem.ub() << 2.0, 1.0;
    c.x_star = Eigen::Vector2d(2.0, 0.0);
    c.objective = 2.0;
  }
  {  // min 1/2 |x|^2 s.t. x1 - x2 = 1: x = (1/2, -1/2), f = 1/4
    CatalogueProblem& c = add("hand: equality row", {2, 1});
    c.problem.H().setIdentity();
    c.problem.C() << 1.0, -1.0;
    c.problem.lbC() << 1.0;
    c.problem.ubC() << 1.0;
    c.x_star = Eigen::Vector2d(0.5, -0.5);
    c.objective = 0.25;
  }
  {  // min 1/2 |x - (1,1)|^2 s.t. x1 <= 1, x2 <= 1, x1 + x2 <= 2: all active, multipliers 0
    CatalogueProblem& c = add("hand: degenerate vertex", {2, 3});
    c.problem.H().setIdentity();
    c.problem.g() << -1.0, -1.0;
    c.problem.C() << 1.0, 0.0, 0.0, 1.0, 1.0, 1.0;
    c.problem.ubC() << 1.0, 1.0, 2.0;
    c.x_star = Eigen::Vector2d(1.0, 1.0);
    c.objective = -1.0;
  }
  {  // min 1/2 |x - (2,2)|^2 s.t. x1 <= 1, x2 <= 1, x1 + x2 <= 2: three active, only two needed
    CatalogueProblem& c = add("hand: dependent active rows", {2, 3});
    c.problem.H().setIdentity();
    c.problem.g() << -2.0, -2.0;
    c.problem.C() << 1.0, 0.0, 0.0, 1.0, 1.0, 1.0;
    c.problem.ubC() << 1.0, 1.0, 2.0;
    c.x_star = Eigen::Vector2d(1.0, 1.0);
    c.objective = 1.0 - 4.0;
  }
  {  // the same equality three times (once scaled): x1 + x2 = 1, min 1/2 |x|^2 - x1
    CatalogueProblem& c = add("hand: repeated equalities", {2, 3});
    c.problem.H().setIdentity();
    c.problem.g() << -1.0, 0.0;
    c.problem.C() << 1.0, 1.0, 1.0, 1.0, 2.0, 2.0;
    c.problem.lbC() << 1.0, 1.0, 2.0;
    c.problem.ubC() << 1.0, 1.0, 2.0;
    c.x_star = Eigen::Vector2d(1.0, 0.0);
    c.objective = 0.5 - 1.0;
  }
  {  // two-sided row with the optimum at its lower side: min 1/2 (x - (-2))^2, -1 <= x <= 1
    CatalogueProblem& c = add("hand: two-sided row, lower side", {1, 1});
    c.problem.H() << 1.0;
    c.problem.g() << 2.0;
    c.problem.C() << 1.0;
    c.problem.lbC() << -1.0;
    c.problem.ubC() << 1.0;
    c.x_star = Eigen::VectorXd::Constant(1, -1.0);
    c.objective = 0.5 - 2.0;
  }
  {  // rho = 0: min 1/2 s^2 s.t. 1 <= qd - s <= 2, -0.5 <= qd <= 0.5: qd = 0.5, s = -0.5
    CatalogueProblem& c = add("hand: semi-definite H", {2, 1});
    c.unique = false;
    c.problem.H() << 0.0, 0.0, 0.0, 1.0;
    c.problem.C() << 1.0, -1.0;
    c.problem.lbC() << 1.0;
    c.problem.ubC() << 2.0;
    c.problem.lb() << -0.5, -kInf;
    c.problem.ub() << 0.5, kInf;
    c.x_star = Eigen::Vector2d(0.5, -0.5);
    c.objective = 0.125;
  }
  {  // no variables, one row 0 in [-1, 1]
    CatalogueProblem& c = add("hand: empty problem", {0, 1});
    c.problem.lbC() << -1.0;
    c.problem.ubC() << 1.0;
    c.x_star.resize(0);
    c.objective = 0.0;
  }
  return out;
}

std::vector<CatalogueProblem> qp_catalogue() {
  std::vector<CatalogueProblem> out = hand_problems();
  const double conditions[] = {1.0, 1e2, 1e4, 1e6};
  std::uint32_t seed = 1000;
  for (int n = 1; n <= 40; ++n) {
    const int variants = n <= 15 ? 3 : 1;
    for (int v = 0; v < variants; ++v) {
      RandomQpSpec spec;
      spec.variables = n;
      spec.rows = (n * (v + 1) * 2) / 3 + v;
      spec.condition = conditions[(n + v) % 4];
      spec.diagonal_H = (n + v) % 5 == 0;
      spec.active_fraction = 0.2 + 0.3 * ((n + v) % 3);
      spec.equalities = (n + v) % 2 == 0;
      spec.degenerate = (n + v) % 3 != 1;
      spec.bounds = (n + v) % 7 != 3;
      spec.seed = ++seed;
      out.push_back(random_known_optimum(spec));
    }
  }
  for (std::uint32_t s = 0; s < 6; ++s) {
    const int joints = 3 + static_cast<int>(s) * 2;
    out.push_back(paper_level(joints, 2 + static_cast<int>(s), 1 + static_cast<int>(s % 3), 0.01,
                              s % 2 == 0, 2000 + s));
    out.push_back(paper_level(joints, 2 + static_cast<int>(s), 1 + static_cast<int>(s % 3), 0.0,
                              s % 2 == 0, 3000 + s));
  }
  for (std::uint32_t s = 0; s < 6; ++s) {
    const int joints = 2 + static_cast<int>(s);
    const int soft = joints + static_cast<int>(s % 3) - 1;  // fewer, as many and more rows
    out.push_back(joint_task_level(joints, soft, static_cast<int>(s % 4), 0.01, 5000 + s));
    out.push_back(joint_task_level(joints, soft, 1 + static_cast<int>(s % 3), 0.0, 6000 + s));
  }
  for (int kind = 0; kind < 4; ++kind) {
    for (int n : {2, 7, 20})
      out.push_back(infeasible_problem(n, kind, 4000 + kind * 100 + n));
  }
  return out;
}

CatalogueProblem anchor_problem(std::uint32_t seed) {
  RandomQpSpec spec;
  spec.variables = 15;
  spec.rows = 20;
  spec.condition = 10.0;
  spec.active_fraction = 14.0 / 15.0;
  spec.equalities = false;
  spec.degenerate = false;
  spec.bounds = true;
  spec.seed = seed;
  CatalogueProblem c = random_known_optimum(spec);
  // Two-sided rows and finite bounds everywhere: replace infinite sides by finite ones.
  QpProblem& p = c.problem;
  // x* stays feasible (and optimal: the new sides are inactive there).
  const Eigen::VectorXd cx = p.C() * c.x_star;
  for (int i = 0; i < p.rows(); ++i) {
    if (!std::isfinite(p.lbC()(i)))
      p.lbC()(i) = cx(i) - 1.0;
    if (!std::isfinite(p.ubC()(i)))
      p.ubC()(i) = cx(i) + 1.0;
  }
  for (int j = 0; j < p.variables(); ++j) {
    if (!std::isfinite(p.lb()(j)))
      p.lb()(j) = c.x_star(j) - 1.0;
    if (!std::isfinite(p.ub()(j)))
      p.ub()(j) = c.x_star(j) + 1.0;
  }
  c.name = "anchor n=15 m=20 seed=" + std::to_string(seed);
  return c;
}

DriftingQp::DriftingQp(CatalogueProblem base, double amplitude, double period, std::uint32_t seed)
    : base_(std::move(base)), amplitude_(amplitude), omega_(2.0 * 3.14159265358979 / period) {
  Random rnd(seed);
  const int n = base_.problem.variables();
  const int m = base_.problem.rows();
  // Perturb H only where it is nonzero structurally (keeps the paper's diagonal shape), and
  // symmetrically.
  const auto& H = base_.problem.H();
  h_direction_ = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i <= j; ++i) {
      if (H(i, j) == 0.0)
        continue;
      h_direction_(i, j) = h_direction_(j, i) = rnd.uniform(-1.0, 1.0) * std::abs(H(i, j));
    }
  }
  c_phase_.resize(m, n);
  c_scale_.resize(m, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      c_phase_(i, j) = rnd.uniform(0.0, 6.283);
      // Structural zeros and the paper's -I slack block stay as they are.
      const double cij = base_.problem.C()(i, j);
      c_scale_(i, j) = (cij == 0.0 || cij == -1.0) ? 0.0 : 1.0;
    }
  }
  g_phase_.resize(n);
  bound_phase_.resize(n);
  for (int j = 0; j < n; ++j) {
    g_phase_(j) = rnd.uniform(0.0, 6.283);
    bound_phase_(j) = rnd.uniform(0.0, 6.283);
  }
  row_phase_.resize(m);
  for (int i = 0; i < m; ++i)
    row_phase_(i) = rnd.uniform(0.0, 6.283);
}

void DriftingQp::write(int tick, bool matrices_change, QpProblem& out) const {
  const QpProblem& b = base_.problem;
  const int n = b.variables();
  const int m = b.rows();
  out.resize(b.dims());
  const double t = omega_ * tick;
  const double a = amplitude_;
  if (matrices_change) {
    out.H() = b.H() + (a * std::sin(t)) * h_direction_;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < m; ++i) {
        out.C()(i, j) = b.C()(i, j) + c_scale_(i, j) * a * std::sin(t + c_phase_(i, j));
      }
    }
  } else {
    out.H() = b.H();
    out.C() = b.C();
  }
  for (int j = 0; j < n; ++j) {
    out.g()(j) = b.g()(j) + a * std::sin(t + g_phase_(j));
    const double shift = a * std::sin(t + bound_phase_(j));
    out.lb()(j) = b.lb()(j) + shift;
    out.ub()(j) = b.ub()(j) + (b.lb()(j) == b.ub()(j) ? shift : -shift);
  }
  for (int i = 0; i < m; ++i) {
    const double shift = a * std::sin(t + row_phase_(i));
    out.lbC()(i) = b.lbC()(i) + shift;
    out.ubC()(i) = b.ubC()(i) + (b.lbC()(i) == b.ubC()(i) ? shift : -shift);
  }
}

QpDims catalogue_capacity(const std::vector<CatalogueProblem>& catalogue) {
  QpDims cap;
  for (const CatalogueProblem& c : catalogue) {
    cap.variables = std::max(cap.variables, c.problem.variables());
    cap.rows = std::max(cap.rows, c.problem.rows());
  }
  return cap;
}

QpProblem sparse_form(const QpProblem& dense) {
  using Sparse = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  // sparseView() drops exact zeros only.
  const Sparse H = Sparse(dense.H().sparseView()).triangularView<Eigen::Upper>();
  const Sparse C = dense.C().sparseView();
  QpProblem p(dense.dims(),
              SparseCapacity{static_cast<int>(H.nonZeros()), static_cast<int>(C.nonZeros())});
  p.set_sparse(H, C);
  p.g() = dense.g();
  p.lbC() = dense.lbC();
  p.ubC() = dense.ubC();
  p.lb() = dense.lb();
  p.ub() = dense.ub();
  return p;
}

}  // namespace hitask::test
