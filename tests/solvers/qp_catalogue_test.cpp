// Every compiled-in backend solves the whole catalogue; solutions are judged by their KKT
// residuals and the known optimum, with tolerances from kBackendTolerances.
#include "qp_catalogue.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"

namespace hitask::test {
namespace {

class Catalogue : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    catalogue_ = qp_catalogue();
    capacity_ = catalogue_capacity(catalogue_);
    backend_ = make_backend(GetParam());
    backend_->setup(capacity_, QpOptions{});
    tolerance_ = tolerance_for(GetParam());
  }

  // Checks a solution of an Expect::optimal problem.
  void expect_optimal(const CatalogueProblem& c, const QpSolution& s) const {
    if (!is_usable(s.status) && c.condition > tolerance_.max_condition) {
      // Beyond what this backend promises: it may give up, but must say so and stay safe.
      EXPECT_TRUE(s.x().allFinite());
      EXPECT_TRUE((s.x().array() >= c.problem.lb().array()).all());
      EXPECT_TRUE((s.x().array() <= c.problem.ub().array()).all());
      return;
    }
    ASSERT_TRUE(is_usable(s.status)) << to_string(s.status);
    const KktResiduals r =
        kkt_residuals(c.problem, s.x(), s.row_multipliers(), s.bound_multipliers());
    EXPECT_LE(r.scaled(), tolerance_.kkt)
        << "stationarity " << r.stationarity << " primal " << r.primal << " dual " << r.dual
        << " complementarity " << r.complementarity;
    const double f = c.problem.objective(s.x());
    EXPECT_NEAR(f, c.objective, tolerance_.objective * (1.0 + std::abs(c.objective)));
    EXPECT_NEAR(s.objective, f, 1e-12 * (1.0 + std::abs(f)));
    if (c.unique && c.x_star.size() > 0) {
      const double err = (s.x() - c.x_star).lpNorm<Eigen::Infinity>();
      EXPECT_LE(err, tolerance_.x * (1.0 + c.x_star.lpNorm<Eigen::Infinity>()));
    }
  }

  std::vector<CatalogueProblem> catalogue_;
  QpDims capacity_;
  std::unique_ptr<QpBackend> backend_;
  BackendTolerance tolerance_;
};

TEST_P(Catalogue, SolvesEveryProblemColdToKktTolerance) {
  QpSolution s(capacity_);
  for (const CatalogueProblem& c : catalogue_) {
    SCOPED_TRACE(c.name);
    backend_->solve(c.problem, s);
    if (c.expect == Expect::infeasible) {
      EXPECT_EQ(s.status, QpStatus::infeasible);
      EXPECT_TRUE(s.x().allFinite());
      EXPECT_TRUE((s.x().array() >= c.problem.lb().array()).all());
      EXPECT_TRUE((s.x().array() <= c.problem.ub().array()).all());
      continue;
    }
    expect_optimal(c, s);
  }
}

// The multiplier convention of QpSolution, shared by every backend: a row's multiplier is
// positive at its upper side, negative at its lower side.
TEST_P(Catalogue, MultipliersFollowOurSignConvention) {
  // min 1/2|x|^2 - x1 - 2 x2 - 3 x3, -1 <= x1+x2+x3 <= 1 (upper active), 0.5 <= x1-x2 <= 2
  // (lower active), x2 >= -10: y0 > 0 at the upper side, y1 < 0 at the lower side.
  QpProblem p(QpDims{3, 2});
  p.H().setIdentity();
  p.g() << -1, -2, -3;
  p.C() << 1, 1, 1, 1, -1, 0;
  p.lbC() << -1, 0.5;
  p.ubC() << 1, 2;
  p.lb().setConstant(-10);
  p.ub().setConstant(10);
  QpSolution s(capacity_);
  ASSERT_EQ(backend_->solve(p, s), QpStatus::solved);
  EXPECT_NEAR(s.x()(0), 1.0 / 12.0, 1e-7);
  EXPECT_NEAR(s.x()(1), -5.0 / 12.0, 1e-7);
  EXPECT_NEAR(s.x()(2), 4.0 / 3.0, 1e-7);
  EXPECT_NEAR(s.row_multipliers()(0), 5.0 / 3.0, 1e-6);
  EXPECT_NEAR(s.row_multipliers()(1), -0.75, 1e-6);
  EXPECT_EQ(s.active.row(0), ActiveSide::upper);
  EXPECT_EQ(s.active.row(1), ActiveSide::lower);
  EXPECT_EQ(s.active.bound(1), ActiveSide::inactive);
  const KktResiduals r = kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers());
  EXPECT_LE(r.scaled(), tolerance_.kkt);
  EXPECT_DOUBLE_EQ(s.primal_residual, r.primal);
  EXPECT_DOUBLE_EQ(s.dual_residual, r.stationarity);
  EXPECT_NEAR(s.objective, p.objective(s.x()), 1e-12);
}

TEST_P(Catalogue, WarmStartFromItsOwnSolutionSolvesAgain) {
  QpSolution s(capacity_);
  for (const CatalogueProblem& c : catalogue_) {
    if (c.expect != Expect::optimal)
      continue;
    SCOPED_TRACE(c.name);
    backend_->solve(c.problem, s);
    backend_->solve(c.problem, s, &s.active);
    expect_optimal(c, s);
  }
}

TEST_P(Catalogue, WarmStartFromAnotherProblemDoesNotMatter) {
  // The previous problem's active set is a wrong guess for the next one.
  QpSolution s(capacity_);
  QpSolution previous(capacity_);
  for (std::size_t i = 1; i < catalogue_.size(); ++i) {
    const CatalogueProblem& c = catalogue_[i];
    if (c.expect != Expect::optimal)
      continue;
    SCOPED_TRACE(c.name);
    ActiveSet guess(capacity_);
    guess.resize(c.problem.dims());
    const CatalogueProblem& other = catalogue_[i - 1];
    for (int r = 0; r < std::min(c.problem.rows(), other.problem.rows()); ++r) {
      guess.set_row(r, (r % 3 == 0) ? ActiveSide::upper : ActiveSide::lower);
    }
    for (int j = 0; j < c.problem.variables(); ++j) {
      guess.set_bound(j, (j % 2 == 0) ? ActiveSide::lower : ActiveSide::equality);
    }
    backend_->solve(c.problem, s, &guess);
    expect_optimal(c, s);
  }
}

// A backend that takes the sparse form solves each catalogue problem in it as in the dense form;
// one that does not refuses it (invalid_problem, form_not_taken, x = 0).
TEST_P(Catalogue, SparseFormIsSolvedLikeTheDenseFormOrRefused) {
  QpSolution dense(capacity_);
  QpSolution sparse(capacity_);
  for (const CatalogueProblem& c : catalogue_) {
    SCOPED_TRACE(c.name);
    const QpProblem p = sparse_form(c.problem);
    ASSERT_EQ(p.to_dense().H(), c.problem.H());
    const QpStatus status = backend_->solve(p, sparse);
    if (!backend_->takes_sparse()) {
      EXPECT_EQ(status, QpStatus::invalid_problem);
      EXPECT_EQ(sparse.defect.kind, DefectKind::form_not_taken);
      EXPECT_EQ(sparse.dims(), p.dims());
      EXPECT_TRUE(sparse.x().allFinite());
      EXPECT_TRUE(sparse.x().isZero(0.0));
      continue;
    }
    EXPECT_EQ(status, backend_->solve(c.problem, dense));
    if (c.expect == Expect::infeasible) {
      EXPECT_EQ(status, QpStatus::infeasible);
      continue;
    }
    expect_optimal(c, sparse);
    if (!is_usable(status))
      continue;
    const KktResiduals r =
        kkt_residuals(p, sparse.x(), sparse.row_multipliers(), sparse.bound_multipliers());
    EXPECT_LE(r.scaled(), tolerance_.kkt);
    EXPECT_LE((sparse.x() - dense.x()).lpNorm<Eigen::Infinity>(),
              tolerance_.x * (1.0 + dense.x().lpNorm<Eigen::Infinity>()));
    EXPECT_NEAR(sparse.objective, dense.objective, 1e-12 * (1.0 + std::abs(dense.objective)));
  }
}

std::string backend_test_name(const ::testing::TestParamInfo<std::string>& info) {
  return info.param;
}

INSTANTIATE_TEST_SUITE_P(Backends, Catalogue, ::testing::ValuesIn(available_backends()),
                         backend_test_name);

}  // namespace
}  // namespace hitask::test
