#include "hitask/core/qp_problem.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "allocation_counter.hpp"
#include "hitask/core/active_set.hpp"
#include "hitask/core/error.hpp"
#include "hitask/core/qp_options.hpp"
#include "hitask/core/qp_solution.hpp"

namespace hitask {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(QpProblem, StartsEmptyAndUnbounded) {
  QpProblem p({3, 2});
  EXPECT_EQ(p.variables(), 3);
  EXPECT_EQ(p.rows(), 2);
  EXPECT_TRUE(p.H().isZero());
  EXPECT_EQ(p.lb()(0), -kInf);
  EXPECT_EQ(p.ubC()(1), kInf);
}

TEST(QpProblem, ResizeWithinCapacityDoesNotAllocate) {
  QpProblem p({10, 8});
  QpSolution s({10, 8});
  test::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) {
    const QpDims d{1 + k % 10, k % 9};
    p.resize(d);
    s.resize(d);
    p.H().setIdentity();
    p.C().setOnes();
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(ActiveSet, AssignCopiesDimsAndEntriesWithoutAllocating) {
  ActiveSet from({3, 2});
  from.set_row(1, ActiveSide::upper);
  from.set_bound(0, ActiveSide::lower);
  from.resize({2, 2});
  ActiveSet to({5, 4});
  to.set_row(0, ActiveSide::equality);
  {
    test::AllocationScope scope;
    to.assign(from);
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_TRUE(to == from);
  EXPECT_EQ(to.capacity(), (QpDims{5, 4}));
  ActiveSet small({1, 1});
  EXPECT_THROW(small.assign(from), InvalidArgument);
}

TEST(QpProblem, ResizeBeyondCapacityNamesBothSizes) {
  QpProblem p({4, 2});
  try {
    p.resize({5, 2});
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("5 variables x 2 rows"), std::string::npos) << e.what();
  }
}

TEST(QpProblem, ObjectiveMatchesDefinition) {
  QpProblem p({2, 0});
  p.H() << 2, 1, 1, 3;
  p.g() << -1, 4;
  Eigen::Vector2d x(0.5, -2.0);
  const double expected = 0.5 * x.dot(p.H() * x) + p.g().dot(x);
  EXPECT_DOUBLE_EQ(p.objective(x), expected);
}

TEST(QpOptions, ValidateNamesTheField) {
  QpOptions o;
  EXPECT_NO_THROW(o.validate());
  o.primal_tolerance = -1;
  try {
    o.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("primal_tolerance"), std::string::npos);
  }
  o = QpOptions{};
  o.max_iterations = -1;
  EXPECT_THROW(o.validate(), InvalidArgument);
}

TEST(AllocationCounter, SeesAllocations) {
  test::AllocationScope scope;
  // Stored through a volatile pointer so the compiler cannot elide the new/delete pair.
  int* volatile p = new int(3);
  delete p;
  EXPECT_GE(scope.count(), 1u);
  if (test::counts_malloc()) {
    const std::size_t before = scope.count();
    Eigen::VectorXd v(100);
    v.setZero();
    EXPECT_GT(scope.count(), before);
  }
}

}  // namespace
}  // namespace hitask
