// The hard classes (qp_hard_problems.hpp) on the in-house solver and Ipopt: each is judged by
// its KKT residuals and against its known optimum; the badly scaled copies also by mapping the
// answer back to the well-scaled problem they were made from.
#include "qp_hard_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"

namespace hitask::test {
namespace {

struct Tolerance {
  double kkt, objective, x;
};

Tolerance hard_tolerance(const std::string& backend) {
  if (backend == "active_set")
    return {1e-8, 1e-8, 1e-6};
  return {1e-7, 1e-6, 1e-3};  // Ipopt: an interior point stops short of the vertex
}

void expect_optimum(const CatalogueProblem& c, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                    const Eigen::VectorXd& z, const Tolerance& t) {
  const KktResiduals r = kkt_residuals(c.problem, x, y, z);
  EXPECT_LE(r.scaled(), t.kkt) << "stationarity " << r.stationarity << " primal " << r.primal
                               << " dual " << r.dual << " complementarity " << r.complementarity;
  const double f = c.problem.objective(x);
  EXPECT_NEAR(f, c.objective, t.objective * (1.0 + std::abs(c.objective)));
  if (c.unique) {
    const double err = (x - c.x_star).lpNorm<Eigen::Infinity>();
    EXPECT_LE(err, t.x * (1.0 + c.x_star.lpNorm<Eigen::Infinity>()));
  }
}

// Non-fatal, so that one report lists every problem that fails.
bool solved(const QpSolution& s) {
  EXPECT_EQ(s.status, QpStatus::solved) << to_string(s.status) << " after " << s.iterations;
  return s.status == QpStatus::solved;
}

class HardClasses : public ::testing::TestWithParam<std::string> {};

TEST_P(HardClasses, SolvesEveryProblemColdAndWarm) {
  const std::vector<CatalogueProblem> problems = hard_catalogue();
  const QpDims cap = catalogue_capacity(problems);
  std::unique_ptr<QpBackend> backend = make_backend(GetParam());
  backend->setup(cap, QpOptions{});
  const Tolerance t = hard_tolerance(GetParam());
  QpSolution s(cap);
  // Ipopt's dense solves of the largest ones take seconds each: it gets those up to 120
  // variables, cold (an interior point takes no working set).
  const bool in_house = GetParam() == "active_set";
  for (const CatalogueProblem& c : problems) {
    if (!in_house && c.problem.variables() > 120)
      continue;
    SCOPED_TRACE(c.name);
    backend->solve(c.problem, s);
    if (!solved(s))
      continue;
    expect_optimum(c, s.x(), s.row_multipliers(), s.bound_multipliers(), t);
    if (!in_house)
      continue;
    backend->solve(c.problem, s, &s.active);
    if (!solved(s))
      continue;
    expect_optimum(c, s.x(), s.row_multipliers(), s.bound_multipliers(), t);
  }
}

std::vector<std::string> hard_backends() {
  std::vector<std::string> out;
  for (const std::string& name : available_backends()) {
    if (name == "active_set" || name == "ipopt" || name == "sparse_ldl_ip")
      out.push_back(name);
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Backends, HardClasses, ::testing::ValuesIn(hard_backends()),
                         [](const auto& info) { return info.param; });

TEST(BadlyScaled, ActiveSetSolvesTheCopyAsTheWellScaledProblem) {
  const std::vector<ScaledProblem> problems = scaled_catalogue();
  std::vector<CatalogueProblem> all;
  for (const ScaledProblem& sp : problems)
    all.push_back(sp.scaled);
  const QpDims cap = catalogue_capacity(all);
  std::unique_ptr<QpBackend> backend = make_backend("active_set");
  backend->setup(cap, QpOptions{});
  QpSolution s(cap);
  double largest = 0.0;
  double smallest = 1.0;
  const auto span = [&](const auto& values) {
    for (Eigen::Index k = 0; k < values.size(); ++k) {
      const double a = std::abs(values(k));
      if (a != 0.0 && std::isfinite(a)) {
        largest = std::max(largest, a);
        smallest = std::min(smallest, a);
      }
    }
  };
  for (const ScaledProblem& sp : problems) {
    const QpProblem& p = sp.scaled.problem;
    span(p.H().reshaped());
    span(p.C().reshaped());
    span(p.g());
    span(p.lbC());
    span(p.ubC());
    span(p.lb());
    span(p.ub());
  }
  // The copies reach far into both ends of the supported range [1e-100, 1e100].
  EXPECT_GT(largest, 1e85);
  EXPECT_LT(smallest, 1e-85);
  for (const ScaledProblem& sp : problems) {
    SCOPED_TRACE(sp.scaled.name);
    ASSERT_FALSE(find_range_defect(sp.scaled.problem));  // inside the supported range
    backend->solve(sp.scaled.problem, s);
    if (!solved(s))
      continue;
    // Back to the well-scaled problem: x = D x~, y = E y~ / c, z = z~ / (c D).
    const Eigen::VectorXd x = sp.column_scale.cwiseProduct(s.x());
    const Eigen::VectorXd y = sp.row_scale.cwiseProduct(s.row_multipliers()) / sp.cost_scale;
    const Eigen::VectorXd z = s.bound_multipliers().cwiseQuotient(sp.column_scale) / sp.cost_scale;
    // The solver's tolerances hold in the units it was given; mapped back, a residual can grow
    // by the scale factors it passes through (up to 1e3 for the mildest copies, which are
    // solved without the equilibrated retry).
    CatalogueProblem scaled = sp.scaled;
    scaled.unique = false;  // x~ is judged in the base units below
    expect_optimum(scaled, s.x(), s.row_multipliers(), s.bound_multipliers(), {1e-8, 1e-8, 0.0});
    expect_optimum(sp.base, x, y, z, {1e-6, 1e-8, 1e-6});
  }
}

}  // namespace
}  // namespace hitask::test
