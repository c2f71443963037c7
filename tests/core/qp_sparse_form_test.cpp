// The sparse form of QpProblem: set_sparse / set_pattern and what they refuse, the round trip to
// the dense form, the form-independent entries, products and objective against the dense ones,
// find_defect on sparse values, and kkt_residuals of both forms (the workspace overload without
// allocation).
#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "hitask/core/error.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/core/qp_problem.hpp"

namespace hitask {
namespace {

using Sparse = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A random sparse symmetric n x n matrix (both triangles) and a random sparse m x n one, each
// entry present with probability `density`.
struct RandomPair {
  Eigen::MatrixXd H, C;
};

RandomPair random_pair(int n, int m, double density, std::uint32_t seed) {
  std::mt19937 rnd(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  RandomPair r{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(m, n)};
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i <= j; ++i) {
      if (unit(rnd) < density) {
        r.H(i, j) = normal(rnd);
        r.H(j, i) = r.H(i, j);
      }
    }
    for (int i = 0; i < m; ++i) {
      if (unit(rnd) < density)
        r.C(i, j) = normal(rnd);
    }
  }
  return r;
}

QpProblem sparse_problem(const Eigen::MatrixXd& H, const Eigen::MatrixXd& C) {
  const Sparse h = H.sparseView();
  const Sparse c = C.sparseView();
  QpProblem p(QpDims{static_cast<int>(H.cols()), static_cast<int>(C.rows())},
              SparseCapacity{static_cast<int>(h.nonZeros()), static_cast<int>(c.nonZeros())});
  p.set_sparse(h, c);
  return p;
}

QpProblem dense_problem(const Eigen::MatrixXd& H, const Eigen::MatrixXd& C) {
  QpProblem p(QpDims{static_cast<int>(H.cols()), static_cast<int>(C.rows())});
  p.H() = H;
  p.C() = C;
  return p;
}

// Finite bounds on some rows and variables, g random: the same in both forms.
void fill_vectors(QpProblem& p, std::uint32_t seed) {
  std::mt19937 rnd(seed);
  std::normal_distribution<double> normal;
  for (int j = 0; j < p.variables(); ++j) {
    p.g()(j) = normal(rnd);
    p.lb()(j) = j % 3 == 0 ? -kInf : -1.0 - std::abs(normal(rnd));
    p.ub()(j) = j % 4 == 0 ? kInf : 1.0 + std::abs(normal(rnd));
  }
  for (int i = 0; i < p.rows(); ++i) {
    p.lbC()(i) = i % 2 == 0 ? -kInf : normal(rnd) - 2.0;
    p.ubC()(i) = i % 5 == 0 ? p.lbC()(i) : normal(rnd) + 2.0;
    if (i % 5 == 0 && !std::isfinite(p.lbC()(i)))
      p.ubC()(i) = kInf;
  }
}

std::string set_sparse_error(QpProblem& p, const Sparse& H, const Sparse& C) {
  try {
    p.set_sparse(H, C);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(SparseForm, SetSparseRoundTripsThroughToDense) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const RandomPair r = random_pair(12, 7, 0.3, seed);
    QpProblem p = sparse_problem(r.H, r.C);
    fill_vectors(p, seed);
    EXPECT_TRUE(p.is_sparse());
    EXPECT_EQ(p.dims(), (QpDims{12, 7}));
    const QpProblem d = p.to_dense();
    EXPECT_FALSE(d.is_sparse());
    EXPECT_EQ(d.H(), r.H);
    EXPECT_EQ(d.C(), r.C);
    EXPECT_EQ(d.g(), p.g());
    EXPECT_EQ(d.lbC(), p.lbC());
    EXPECT_EQ(d.ubC(), p.ubC());
    EXPECT_EQ(d.lb(), p.lb());
    EXPECT_EQ(d.ub(), p.ub());
    // Only the upper triangle is read: the same problem from it alone.
    const Sparse upper = Sparse(r.H.sparseView()).triangularView<Eigen::Upper>();
    QpProblem q(p.dims(), p.sparse_capacity());
    q.set_sparse(upper, Sparse(r.C.sparseView()));
    EXPECT_EQ(q.to_dense().H(), r.H);
    EXPECT_EQ(q.sparse_H().nonZeros(), upper.nonZeros());
  }
}

TEST(SparseForm, EntriesProductsAndObjectiveAgreeWithTheDenseForm) {
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    const int n = 5 + static_cast<int>(seed) * 3;
    const int m = 2 + static_cast<int>(seed) * 2;
    const RandomPair r = random_pair(n, m, 0.2, 100 + seed);
    const QpProblem s = sparse_problem(r.H, r.C);
    QpProblem d = dense_problem(r.H, r.C);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i)
        EXPECT_EQ(s.H_entry(i, j), r.H(i, j)) << i << "," << j;
      for (int i = 0; i < m; ++i)
        EXPECT_EQ(s.C_entry(i, j), r.C(i, j)) << i << "," << j;
    }
    EXPECT_EQ(s.H_max_abs(), d.H_max_abs());
    EXPECT_EQ(s.C_max_abs(), d.C_max_abs());
    std::mt19937 rnd(seed);
    std::normal_distribution<double> normal;
    Eigen::VectorXd x(n), y(m);
    for (int j = 0; j < n; ++j)
      x(j) = normal(rnd);
    for (int i = 0; i < m; ++i)
      y(i) = normal(rnd);
    Eigen::VectorXd hx(n), cx(m), cty(n);
    s.multiply_H(x, hx);
    s.multiply_C(x, cx);
    s.multiply_C_transpose(y, cty);
    const auto close = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      return (a - b).lpNorm<Eigen::Infinity>() <= 1e-14 * (1.0 + b.lpNorm<Eigen::Infinity>());
    };
    EXPECT_TRUE(close(hx, r.H * x));
    EXPECT_TRUE(close(cx, r.C * x));
    EXPECT_TRUE(close(cty, r.C.transpose() * y));
    Eigen::VectorXd g(n);
    for (int j = 0; j < n; ++j)
      g(j) = normal(rnd);
    QpProblem sg = s;
    sg.g() = g;
    d.g() = g;
    const double f = 0.5 * x.dot(r.H * x) + g.dot(x);
    EXPECT_NEAR(sg.objective(x), f, 1e-13 * (1.0 + std::abs(f)));
    EXPECT_NEAR(d.objective(x), f, 1e-13 * (1.0 + std::abs(f)));
  }
}

TEST(SparseForm, ExplicitZerosAreEntriesOfThePattern) {
  std::vector<Eigen::Triplet<double>> h{{0, 0, 2.0}, {0, 1, 0.0}, {1, 1, 3.0}};
  Sparse H(2, 2);
  H.setFromTriplets(h.begin(), h.end());
  Sparse C(1, 2);
  std::vector<Eigen::Triplet<double>> c{{0, 1, 0.0}};
  C.setFromTriplets(c.begin(), c.end());
  QpProblem p(QpDims{2, 1}, SparseCapacity{3, 1});
  p.set_sparse(H, C);
  EXPECT_EQ(p.sparse_H().nonZeros(), 3);
  EXPECT_EQ(p.sparse_C().nonZeros(), 1);
  EXPECT_EQ(p.H_entry(1, 0), 0.0);
  // Values are written in place, in pattern order.
  p.H_values()(1) = 0.5;
  p.C_values()(0) = -4.0;
  EXPECT_EQ(p.H_entry(1, 0), 0.5);
  EXPECT_EQ(p.H_entry(0, 1), 0.5);
  EXPECT_EQ(p.C_entry(0, 1), -4.0);
  EXPECT_EQ(p.C_entry(0, 0), 0.0);
  // clear() keeps the pattern and zeroes the values.
  p.clear();
  EXPECT_EQ(p.sparse_H().nonZeros(), 3);
  EXPECT_EQ(p.H_max_abs(), 0.0);
  EXPECT_EQ(p.lb()(0), -kInf);
  EXPECT_THROW(p.resize(QpDims{1, 1}), InvalidArgument);
}

TEST(SparseForm, SetSparseNamesWhatDoesNotFit) {
  const RandomPair r = random_pair(4, 3, 0.6, 7);
  const Sparse H = r.H.sparseView();
  const Sparse C = r.C.sparseView();
  QpProblem dense(QpDims{4, 3});
  EXPECT_NE(set_sparse_error(dense, H, C).find("dense form"), std::string::npos);
  QpProblem small(QpDims{3, 3}, SparseCapacity{100, 100});
  EXPECT_NE(set_sparse_error(small, H, C).find("exceeds the capacity"), std::string::npos);
  QpProblem few(QpDims{4, 3}, SparseCapacity{1, 100});
  EXPECT_NE(set_sparse_error(few, H, C).find("H: more nonzeros than the sparse capacity"),
            std::string::npos);
  QpProblem few_c(QpDims{4, 3}, SparseCapacity{100, 1});
  EXPECT_NE(set_sparse_error(few_c, H, C).find("C: more nonzeros"), std::string::npos);
  QpProblem p(QpDims{4, 3}, SparseCapacity{100, 100});
  EXPECT_NE(set_sparse_error(p, H, Sparse(3, 5)).find("H must be n x n and C m x n"),
            std::string::npos);
  EXPECT_THROW(QpProblem(QpDims{2, 2}, SparseCapacity{-1, 0}), InvalidArgument);
}

TEST(SparseForm, SetPatternRefusesMalformedPatternsAndKeepsTheOldOne) {
  QpProblem p(QpDims{4, 3}, SparseCapacity{6, 5});
  // H: (0,0), (0,1), (1,1), (3,3); C: (0,0), (2,0), (1,2).
  const std::vector<int> hp{0, 1, 3, 3, 4}, hi{0, 0, 1, 3};
  const std::vector<int> cp{0, 2, 2, 3, 3}, ci{0, 2, 1};
  ASSERT_TRUE(p.set_pattern(QpDims{4, 3}, hp, hi, cp, ci));
  p.H_values().setConstant(1.0);
  const QpProblem before = p.to_dense();
  const auto refused = [&](QpDims dims, const std::vector<int>& a, const std::vector<int>& b,
                           const std::vector<int>& c,
                           const std::vector<int>& d) { return !p.set_pattern(dims, a, b, c, d); };
  EXPECT_TRUE(refused({4, 3}, {0, 1, 3, 3}, hi, cp, ci));                // wrong start count
  EXPECT_TRUE(refused({4, 3}, {1, 1, 3, 3, 4}, hi, cp, ci));             // first start not 0
  EXPECT_TRUE(refused({4, 3}, {0, 1, 3, 3, 3}, hi, cp, ci));             // last start != nnz
  EXPECT_TRUE(refused({4, 3}, {0, 2, 1, 3, 4}, hi, cp, ci));             // decreasing starts
  EXPECT_TRUE(refused({4, 3}, hp, {0, 1, 0, 3}, cp, ci));                // descending rows
  EXPECT_TRUE(refused({4, 3}, {0, 1, 3, 3, 4}, {0, 0, 0, 3}, cp, ci));   // repeated row
  EXPECT_TRUE(refused({4, 3}, {0, 2, 3, 3, 4}, {0, 1, 1, 3}, cp, ci));   // lower triangle (1,0)
  EXPECT_TRUE(refused({4, 3}, hp, hi, cp, {0, 3, 1}));                   // C row out of range
  EXPECT_TRUE(refused({4, 3}, hp, hi, {0, 2, 2, 3, 4}, {0, 2, 1, -1}));  // negative row
  EXPECT_TRUE(refused({5, 3}, {0, 1, 3, 3, 4, 4}, hi, {0, 2, 2, 3, 3, 3}, ci));  // dims > cap
  EXPECT_TRUE(refused({4, 3}, {0, 1, 2, 3, 4, 4}, {0, 1, 2, 3}, cp, ci));        // n + 2 starts
  const std::vector<int> many_p{0, 1, 3, 6, 10}, many_i{0, 0, 1, 0, 1, 2, 0, 1, 2, 3};
  EXPECT_TRUE(refused({4, 3}, many_p, many_i, cp, ci));  // 10 nonzeros > capacity 6
  EXPECT_EQ(p.dims(), (QpDims{4, 3}));
  EXPECT_EQ(p.to_dense().H(), before.H());
  EXPECT_EQ(p.to_dense().C(), before.C());
  // A smaller size with its own pattern is taken, values zeroed.
  ASSERT_TRUE(p.set_pattern(QpDims{2, 1}, std::vector<int>{0, 1, 2}, std::vector<int>{0, 1},
                            std::vector<int>{0, 0, 1}, std::vector<int>{0}));
  EXPECT_EQ(p.dims(), (QpDims{2, 1}));
  EXPECT_EQ(p.H_max_abs(), 0.0);
  QpProblem dense(QpDims{4, 3});
  EXPECT_FALSE(dense.set_pattern(QpDims{4, 3}, hp, hi, cp, ci));
}

TEST(SparseForm, SetPatternDoesNotAllocate) {
  QpProblem p(QpDims{4, 3}, SparseCapacity{6, 5});
  const std::vector<int> hp{0, 1, 3, 3, 4}, hi{0, 0, 1, 3};
  const std::vector<int> cp{0, 2, 2, 3, 3}, ci{0, 2, 1};
  test::AllocationScope scope;
  for (int k = 0; k < 100; ++k) {
    EXPECT_TRUE(p.set_pattern(QpDims{4, 3}, hp, hi, cp, ci));
    p.H_values()(k % 4) = k;
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(SparseForm, FindDefectNamesTheStoredEntry) {
  const RandomPair r = random_pair(6, 4, 0.5, 11);
  Eigen::MatrixXd H = r.H;
  H(1, 3) = H(3, 1) = 1.0;  // on the pattern
  Eigen::MatrixXd C = r.C;
  C(2, 4) = 1.0;
  QpProblem p = sparse_problem(H, C);
  ASSERT_FALSE(find_defect(p));
  const auto position = [](const QpProblem::ConstSparseView& M, int i, int j) {
    for (int k = M.outerIndexPtr()[j]; k < M.outerIndexPtr()[j + 1]; ++k) {
      if (M.innerIndexPtr()[k] == i)
        return k;
    }
    return -1;
  };
  const int h13 = position(p.sparse_H(), 1, 3);
  const int c24 = position(p.sparse_C(), 2, 4);
  ASSERT_GE(h13, 0);
  ASSERT_GE(c24, 0);

  p.H_values()(h13) = kNaN;
  ProblemDefect d = find_defect(p);
  EXPECT_EQ(d.kind, DefectKind::nonfinite_H);
  EXPECT_EQ(d.row, 1);
  EXPECT_EQ(d.col, 3);
  EXPECT_NE(d.describe(p).find("H(1,3) = nan"), std::string::npos) << d.describe(p);
  p.H_values()(h13) = 1e101;
  d = find_defect(p);
  EXPECT_EQ(d.kind, DefectKind::out_of_range_H);
  EXPECT_EQ(d.row, 1);
  EXPECT_EQ(d.col, 3);
  p.H_values()(h13) = 1e-101;  // only the range check sees it
  EXPECT_FALSE(find_defect(p));
  d = find_range_defect(p);
  EXPECT_EQ(d.kind, DefectKind::out_of_range_H);
  EXPECT_EQ(d.row, 1);
  EXPECT_EQ(d.col, 3);
  p.H_values()(h13) = 1.0;

  p.C_values()(c24) = -kInf;
  d = find_defect(p);
  EXPECT_EQ(d.kind, DefectKind::nonfinite_C);
  EXPECT_EQ(d.row, 2);
  EXPECT_EQ(d.col, 4);
  EXPECT_NE(d.describe(p).find("C(2,4) = -inf"), std::string::npos) << d.describe(p);
  p.C_values()(c24) = -1e120;
  d = find_defect(p);
  EXPECT_EQ(d.kind, DefectKind::out_of_range_C);
  EXPECT_EQ(d.row, 2);
  EXPECT_EQ(d.col, 4);
  // The order of find_defect: g before C.
  p.g()(5) = kNaN;
  EXPECT_EQ(find_defect(p).kind, DefectKind::nonfinite_g);
}

TEST(SparseForm, DenseFormDefectNamesTheForm) {
  const RandomPair r = random_pair(3, 2, 0.7, 5);
  const QpProblem s = sparse_problem(r.H, r.C);
  const QpProblem d = dense_problem(r.H, r.C);
  EXPECT_FALSE(dense_form_defect(d));
  const ProblemDefect defect = dense_form_defect(s);
  EXPECT_EQ(defect.kind, DefectKind::form_not_taken);
  EXPECT_NE(defect.describe(s).find("sparse form"), std::string::npos);
}

TEST(SparseForm, KktResidualsOfBothFormsAgreeAndTheWorkspaceOverloadDoesNotAllocate) {
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    const int n = 10 + 4 * static_cast<int>(seed);
    const int m = 6 + 3 * static_cast<int>(seed);
    const RandomPair r = random_pair(n, m, 0.25, 40 + seed);
    QpProblem s = sparse_problem(r.H, r.C);
    fill_vectors(s, seed);
    const QpProblem d = s.to_dense();
    std::mt19937 rnd(seed);
    std::normal_distribution<double> normal;
    Eigen::VectorXd x(n), y(m), z(n);
    for (int j = 0; j < n; ++j) {
      x(j) = 2.0 * normal(rnd);
      z(j) = normal(rnd);
    }
    for (int i = 0; i < m; ++i)
      y(i) = normal(rnd);
    const KktResiduals a = kkt_residuals(d, x, y, z);
    const KktResiduals b = kkt_residuals(s, x, y, z);
    Eigen::VectorXd work(n + m);
    KktResiduals c;
    {
      test::AllocationScope scope;
      c = kkt_residuals(s, x, y, z, work);
      EXPECT_EQ(scope.count(), 0u);
    }
    for (const KktResiduals& other : {b, c}) {
      const auto near = [](double u, double v) {
        return std::abs(u - v) <= 1e-14 * std::max(1.0, std::abs(v));
      };
      EXPECT_TRUE(near(other.stationarity, a.stationarity))
          << other.stationarity << " vs " << a.stationarity;
      EXPECT_TRUE(near(other.primal, a.primal)) << other.primal << " vs " << a.primal;
      EXPECT_TRUE(near(other.dual, a.dual)) << other.dual << " vs " << a.dual;
      EXPECT_TRUE(near(other.complementarity, a.complementarity))
          << other.complementarity << " vs " << a.complementarity;
      EXPECT_EQ(other.scale, a.scale);
    }
    // The dense form takes no workspace and does not allocate either.
    test::AllocationScope scope;
    const KktResiduals e = kkt_residuals(d, x, y, z, work.head(0));
    EXPECT_EQ(scope.count(), 0u);
    EXPECT_EQ(e.stationarity, a.stationarity);
  }
}

}  // namespace
}  // namespace hitask
