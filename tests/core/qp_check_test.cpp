#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hitask/core/error.hpp"
#include "hitask/core/qp_check.hpp"

namespace hitask {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

QpProblem small_problem() {
  QpProblem p({2, 1});
  p.H().setIdentity();
  p.C() << 1, 1;
  p.lbC() << 0;
  p.ubC() << 1;
  p.lb() << -1, -1;
  p.ub() << 1, 1;
  return p;
}

std::string message_of(const QpProblem& p) {
  try {
    check_problem(p);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(FindDefect, AcceptsAValidProblem) {
  EXPECT_FALSE(find_defect(small_problem()));
  EXPECT_NO_THROW(check_problem(small_problem()));
}

TEST(FindDefect, NamesEachKindOfBadEntry) {
  {
    QpProblem p = small_problem();
    p.H()(1, 0) = kNaN;
    const auto d = find_defect(p);
    EXPECT_EQ(d.kind, DefectKind::nonfinite_H);
    EXPECT_EQ(d.row, 1);
    EXPECT_EQ(d.col, 0);
    EXPECT_NE(message_of(p).find("H(1,0)"), std::string::npos);
  }
  {
    QpProblem p = small_problem();
    p.H()(0, 1) = 0.5;
    EXPECT_EQ(find_defect(p).kind, DefectKind::asymmetric_H);
  }
  {
    QpProblem p = small_problem();
    p.g()(1) = kInf;
    EXPECT_EQ(find_defect(p).kind, DefectKind::nonfinite_g);
    EXPECT_NE(message_of(p).find("g(1)"), std::string::npos);
  }
  {
    QpProblem p = small_problem();
    p.C()(0, 1) = -kInf;
    EXPECT_EQ(find_defect(p).kind, DefectKind::nonfinite_C);
  }
  {
    QpProblem p = small_problem();
    p.lbC()(0) = 2;
    EXPECT_EQ(find_defect(p).kind, DefectKind::crossed_row_bounds);
    EXPECT_NE(message_of(p).find("lbC(0) = 2 is greater than ubC(0) = 1"), std::string::npos)
        << message_of(p);
  }
  {
    QpProblem p = small_problem();
    p.ub()(1) = -2;
    EXPECT_EQ(find_defect(p).kind, DefectKind::crossed_bounds);
    EXPECT_EQ(find_defect(p).row, 1);
  }
  {
    QpProblem p = small_problem();
    p.lb()(0) = kInf;
    EXPECT_EQ(find_defect(p).kind, DefectKind::invalid_bound);
  }
  {
    QpProblem p = small_problem();
    p.ubC()(0) = kNaN;
    EXPECT_EQ(find_defect(p).kind, DefectKind::invalid_row_bound);
  }
}

TEST(FindDefect, ReportsProblemsLargerThanTheCapacity) {
  EXPECT_EQ(find_defect(small_problem(), QpDims{1, 1}).kind, DefectKind::dims_exceed_capacity);
}

TEST(KktResiduals, ZeroAtAKnownOptimum) {
  // min 1/2|x|^2 - (2,2)'x with x1 + x2 <= 1: optimum (0.5, 0.5), y = 1.5 on the upper side.
  QpProblem p({2, 1});
  p.H().setIdentity();
  p.g() << -2, -2;
  p.C() << 1, 1;
  p.ubC() << 1;
  Eigen::Vector2d x(0.5, 0.5);
  Eigen::VectorXd y(1);
  y << 1.5;
  Eigen::Vector2d z = Eigen::Vector2d::Zero();
  const KktResiduals r = kkt_residuals(p, x, y, z);
  EXPECT_LT(r.worst(), 1e-15);
  // A wrong-signed multiplier is a dual violation.
  y << -1.5;
  EXPECT_GT(kkt_residuals(p, x, y, z).dual, 1.0);
  // An infeasible point is a primal violation.
  x << 1, 1;
  y << 0;
  EXPECT_NEAR(kkt_residuals(p, x, y, z).primal, 1.0, 1e-15);
}

TEST(ProjectOntoBounds, ReplacesNonFiniteEntriesAndClips) {
  QpProblem p = small_problem();
  Eigen::Vector2d x(kNaN, 5.0);
  project_onto_bounds(p, x);
  EXPECT_EQ(x(0), 0.0);
  EXPECT_EQ(x(1), 1.0);
}

}  // namespace
}  // namespace hitask
