// The ipopt backend: agreement with the known optimum and with active_set, multipliers by KKT
// residuals (their signs: qp_catalogue_test.cpp), infeasible and semi-definite problems, invalid
// input. Skipped when the build has no Ipopt (HITASK_WITH_IPOPT=OFF).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"
#include "qp_catalogue.hpp"

namespace hitask::test {
namespace {

bool available(std::string_view name) {
  for (const BackendInfo& info : backends()) {
    if (info.name == name)
      return info.available;
  }
  return false;
}

class IpoptBackend : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!available("ipopt"))
      GTEST_SKIP() << "built with HITASK_WITH_IPOPT=OFF";
    backend_ = make_backend("ipopt");
    backend_->setup(capacity_, QpOptions{});
  }
  QpDims capacity_{40, 40};
  std::unique_ptr<QpBackend> backend_;
};

TEST_F(IpoptBackend, AgreesWithKnownOptimumOnAnchorAndPaperShapes) {
  for (const CatalogueProblem& c : {anchor_problem(7), paper_level(7, 6, 3, 0.01, false, 11),
                                    paper_level(7, 3, 6, 0.01, true, 12)}) {
    SCOPED_TRACE(c.name);
    QpSolution s(capacity_);
    ASSERT_TRUE(is_usable(backend_->solve(c.problem, s))) << to_string(s.status);
    EXPECT_NEAR(s.objective, c.objective, 1e-7 * (1.0 + std::abs(c.objective)));
    const KktResiduals r =
        kkt_residuals(c.problem, s.x(), s.row_multipliers(), s.bound_multipliers());
    EXPECT_LE(r.scaled(), 1e-8);
    if (c.unique) {
      EXPECT_LE((s.x() - c.x_star).lpNorm<Eigen::Infinity>(), 1e-4);
    }
  }
}

TEST_F(IpoptBackend, SemiDefiniteLevelRhoZeroGivesAMinimizer) {
  const CatalogueProblem c = paper_level(7, 4, 3, 0.0, true, 21);
  QpSolution s(capacity_);
  ASSERT_TRUE(is_usable(backend_->solve(c.problem, s))) << to_string(s.status);
  EXPECT_TRUE(s.x().allFinite());
  EXPECT_NEAR(s.objective, c.objective, 1e-7 * (1.0 + std::abs(c.objective)));
}

TEST_F(IpoptBackend, InfeasibleProblemsAreNotSolvedAndStayInTheBox) {
  for (int kind = 0; kind < 4; ++kind) {
    const CatalogueProblem c = infeasible_problem(5, kind, 31 + kind);
    SCOPED_TRACE(c.name);
    QpSolution s(capacity_);
    const QpStatus status = backend_->solve(c.problem, s);
    EXPECT_FALSE(is_usable(status)) << to_string(status);
    EXPECT_TRUE(s.x().allFinite());
    EXPECT_TRUE((s.x().array() >= c.problem.lb().array()).all());
    EXPECT_TRUE((s.x().array() <= c.problem.ub().array()).all());
  }
}

TEST_F(IpoptBackend, DriftingSequenceWarmStartedStaysOptimal) {
  const DriftingQp drift(anchor_problem(3), 0.02, 50.0, 5);
  QpProblem p(drift.base().dims());
  QpSolution s(capacity_);
  for (int tick = 0; tick < 10; ++tick) {
    drift.write(tick, true, p);
    ASSERT_TRUE(is_usable(backend_->solve(p, s, &s.active))) << tick;
    EXPECT_LE(kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers()).scaled(), 1e-8);
  }
}

TEST_F(IpoptBackend, InvalidInputIsReportedNotThrown) {
  QpProblem p(QpDims{2, 1});
  p.H().setIdentity();
  p.g()(0) = std::numeric_limits<double>::quiet_NaN();
  QpSolution s(capacity_);
  EXPECT_EQ(backend_->solve(p, s), QpStatus::invalid_problem);
  EXPECT_EQ(s.defect.kind, DefectKind::nonfinite_g);
  EXPECT_TRUE(s.x().allFinite());
  QpProblem big(QpDims{41, 0});
  EXPECT_EQ(backend_->solve(big, s), QpStatus::invalid_problem);
}

TEST_F(IpoptBackend, AllVariablesFixedAndEmptyProblems) {
  QpProblem p(QpDims{2, 1});
  p.H().setIdentity();
  p.g() << 1, 2;
  p.lb() << 0.5, -0.5;
  p.ub() << 0.5, -0.5;
  p.C() << 1, 1;
  p.lbC() << -1;
  p.ubC() << 1;
  QpSolution s(capacity_);
  ASSERT_EQ(backend_->solve(p, s), QpStatus::solved);
  EXPECT_LE(kkt_residuals(p, s.x(), s.row_multipliers(), s.bound_multipliers()).scaled(), 1e-12);
  QpProblem empty(QpDims{0, 0});
  EXPECT_EQ(backend_->solve(empty, s), QpStatus::solved);
}

}  // namespace
}  // namespace hitask::test
