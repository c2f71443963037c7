#include "hitask/core/qp_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hitask/core/error.hpp"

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

// The first defect in the documented order (H entries column by column, then H's symmetry,
// g, C column by column, row bounds, bounds), by plain loops: the oracle for the vectorized
// fast checks.
ProblemDefect first_defect(const QpProblem& p, DefectScope scope) {
  const int n = p.variables();
  const int m = p.rows();
  if (scope == DefectScope::all) {
    double h_max = 0.0;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        if (!std::isfinite(p.H()(i, j)))
          return {DefectKind::nonfinite_H, i, j};
        h_max = std::max(h_max, std::abs(p.H()(i, j)));
      }
    }
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        if (std::abs(p.H()(i, j)) > 1e100)
          return {DefectKind::out_of_range_H, i, j};
      }
    }
    for (int j = 0; j < n; ++j) {
      for (int i = j + 1; i < n; ++i) {
        if (std::abs(p.H()(i, j) - p.H()(j, i)) > 1e-10 * (1.0 + h_max))
          return {DefectKind::asymmetric_H, i, j};
      }
    }
  }
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(p.g()(j)))
      return {DefectKind::nonfinite_g, j, -1};
  }
  for (int j = 0; j < n; ++j) {
    if (std::abs(p.g()(j)) > 1e100)
      return {DefectKind::out_of_range_g, j, -1};
  }
  if (scope != DefectScope::vectors) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < m; ++i) {
        if (!std::isfinite(p.C()(i, j)))
          return {DefectKind::nonfinite_C, i, j};
      }
    }
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < m; ++i) {
        if (std::abs(p.C()(i, j)) > 1e100)
          return {DefectKind::out_of_range_C, i, j};
      }
    }
  }
  // Row bands, then variable bands: the first band that is NaN, starts at +inf, ends at -inf
  // or is crossed.
  for (const bool rows : {true, false}) {
    for (int i = 0; i < (rows ? m : n); ++i) {
      const double lo = rows ? p.lbC()(i) : p.lb()(i);
      const double hi = rows ? p.ubC()(i) : p.ub()(i);
      if (std::isnan(lo) || std::isnan(hi) || lo == kInf || hi == -kInf)
        return {rows ? DefectKind::invalid_row_bound : DefectKind::invalid_bound, i, -1};
      if (lo > hi)
        return {rows ? DefectKind::crossed_row_bounds : DefectKind::crossed_bounds, i, -1};
    }
  }
  return {};
}

TEST(FindDefect, FastChecksFindTheSameFirstDefectAsEntryByEntryLoops) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double bad_values[] = {kNaN, kInf, -kInf, 1e308, 6e99};
  int defects_seen = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 16);
    const int m = static_cast<int>(rng() % 21);
    // Storage of exactly the problem's size (H and C one block each: one reduction) or larger
    // (column by column).
    QpProblem p(trial % 2 == 0 ? QpDims{n, m} : QpDims{n + 3, m + 2});
    p.resize({n, m});
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i <= j; ++i)
        p.H()(i, j) = p.H()(j, i) = unit(rng);
    }
    for (int j = 0; j < n; ++j) {
      p.g()(j) = unit(rng);
      p.lb()(j) = -1.0 - std::abs(unit(rng));
      p.ub()(j) = 1.0 + std::abs(unit(rng));
    }
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j)
        p.C()(i, j) = unit(rng);
      p.lbC()(i) = rng() % 4 == 0 ? -kInf : -1.0;
      p.ubC()(i) = rng() % 4 == 0 ? kInf : 1.0;
    }
    // Up to three defects: NaN, infinities, 1e308 (outside the supported range in H, g and C,
    // a valid bound) or 6e99 (valid, but sums of a few exceed the range).
    const int count = static_cast<int>(rng() % 4);
    for (int d = 0; d < count; ++d) {
      const double bad = bad_values[rng() % 5];
      const int j = static_cast<int>(rng() % static_cast<unsigned>(n));
      const int i = m > 0 ? static_cast<int>(rng() % static_cast<unsigned>(m)) : 0;
      switch (rng() % 7) {
        case 0:
          p.H()(static_cast<int>(rng() % static_cast<unsigned>(n)), j) = bad;
          break;
        case 1:
          p.g()(j) = bad;
          break;
        case 2:
          if (m > 0)
            p.C()(i, j) = bad;
          break;
        case 3:
          if (m > 0)
            p.lbC()(i) = rng() % 2 == 0 ? bad : 2.0;
          break;
        case 4:
          if (m > 0)
            p.ubC()(i) = rng() % 2 == 0 ? -bad : -2.0;
          break;
        case 5:
          p.lb()(j) = rng() % 2 == 0 ? bad : 3.0;
          break;
        default:
          p.ub()(j) = rng() % 2 == 0 ? -bad : -3.0;
          break;
      }
    }
    for (const DefectScope scope :
         {DefectScope::all, DefectScope::without_hessian, DefectScope::vectors}) {
      const ProblemDefect expected = first_defect(p, scope);
      const ProblemDefect found = find_defect(p, scope);
      ASSERT_EQ(found.kind, expected.kind) << "trial " << trial;
      ASSERT_EQ(found.row, expected.row) << "trial " << trial;
      ASSERT_EQ(found.col, expected.col) << "trial " << trial;
      defects_seen += expected ? 1 : 0;
    }
    const ProblemDefect full = find_defect(p);
    ASSERT_EQ(full.kind, first_defect(p, DefectScope::all).kind);
  }
  EXPECT_GT(defects_seen, 3000);  // most trials carry a defect in some scope
}

TEST(FindRangeDefect, NamesTheFirstEntryOutsideTheSupportedRange) {
  QpProblem p = small_problem();
  EXPECT_FALSE(find_range_defect(p));
  EXPECT_FALSE(find_defect(p));
  p.lb()(0) = -kInf;  // infinite bounds and zeros are inside
  p.H()(0, 1) = p.H()(1, 0) = 0.0;
  EXPECT_FALSE(find_range_defect(p));
  p.ub()(1) = 2e101;
  EXPECT_EQ(find_range_defect(p).kind, DefectKind::out_of_range_bound);
  EXPECT_EQ(find_range_defect(p).row, 1);
  EXPECT_FALSE(find_defect(p));  // bounds are not checked before a solve
  EXPECT_NE(find_range_defect(p).describe(p).find("ub(1) = 2e+101"), std::string::npos)
      << find_range_defect(p).describe(p);
  p.lbC()(0) = -1e-300;
  EXPECT_EQ(find_range_defect(p).kind, DefectKind::out_of_range_row_bound);
  p.C()(0, 1) = 1e-101;
  EXPECT_EQ(find_range_defect(p).kind, DefectKind::out_of_range_C);
  EXPECT_EQ(find_range_defect(p).col, 1);
  EXPECT_FALSE(find_defect(p));  // nor tiny entries
  p.g()(1) = -2e100;
  EXPECT_EQ(find_range_defect(p).kind, DefectKind::out_of_range_g);
  EXPECT_EQ(find_defect(p).kind, DefectKind::out_of_range_g);  // too large: refused up front
  p.H()(1, 1) = 4.9e-324;
  const ProblemDefect h = find_range_defect(p);
  EXPECT_EQ(h.kind, DefectKind::out_of_range_H);
  EXPECT_NE(h.describe(p).find("H(1,1) = 4.94"), std::string::npos) << h.describe(p);
  EXPECT_NE(h.describe(p).find("[1e-100, 1e100]"), std::string::npos) << h.describe(p);
}

TEST(FindDefect, NarrowerScopesSkipTheMatricesOnly) {
  QpProblem p = small_problem();
  p.H()(0, 1) = 0.5;  // asymmetric
  p.C()(0, 0) = kNaN;
  EXPECT_EQ(find_defect(p).kind, DefectKind::asymmetric_H);
  EXPECT_EQ(find_defect(p, DefectScope::without_hessian).kind, DefectKind::nonfinite_C);
  EXPECT_FALSE(find_defect(p, DefectScope::vectors));
  p.lb()(1) = 5.0;
  EXPECT_EQ(find_defect(p, DefectScope::vectors).kind, DefectKind::crossed_bounds);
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
