// The dense active set and the sparse interior point on a workcell's cascade: the same level
// QPs get the same answers, and a decoupled cell gets the same commands cycle by cycle of a
// closed loop.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hitask/core/qp_check.hpp"
#include "hitask/core/qp_options.hpp"
#include "hitask/solvers/sparse_ldl_ip_solver.hpp"
#include "workcell_cell.hpp"

namespace hitask {
namespace {

using test::Cell;

// What the sparse backend made of the level QPs the dense one solved.
struct TwinRecord {
  std::vector<double> dx;          // |x_dense - x_sparse|_inf per QP both solved usably
  std::vector<double> df;          // |f_dense - f_sparse| / (1 + |f_dense|), the same QPs
  int objective_beyond_bound = 0;  // QPs whose objectives differ by more than objective_bound
  int qps = 0;
  int sparse_unusable = 0;
  int sparse_solved = 0;
};

// Solves each QP with the dense backend (whose answer the resolver uses) and again, from cold,
// with the sparse one, and records the difference: both see exactly the same problems.
class TwinBackend final : public QpBackend {
 public:
  TwinBackend(std::unique_ptr<QpBackend> dense, std::unique_ptr<QpBackend> sparse,
              TwinRecord* record)
      : dense_(std::move(dense)), sparse_(std::move(sparse)), record_(record) {}

  std::string_view name() const noexcept override { return "twin"; }
  void setup(QpDims capacity, const QpOptions& options) override {
    dense_->setup(capacity, options);
    sparse_->setup(capacity, options);
    other_.reserve(capacity);
  }
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start) noexcept override {
    const QpStatus status = dense_->solve(problem, solution, warm_start);
    other_.resize(problem.dims());
    const QpStatus other = sparse_->solve(problem, other_, nullptr);
    ++record_->qps;
    record_->sparse_solved += other == QpStatus::solved ? 1 : 0;
    if (!is_usable(other)) {
      ++record_->sparse_unusable;
    } else if (is_usable(status)) {
      record_->dx.push_back((solution.x() - other_.x()).lpNorm<Eigen::Infinity>());
      const double gap = std::abs(solution.objective - other_.objective);
      record_->df.push_back(gap / (1.0 + std::abs(solution.objective)));
      record_->objective_beyond_bound += gap > objective_bound(problem, solution) ? 1 : 0;
    }
    return status;
  }
  QpDims capacity() const noexcept override { return dense_->capacity(); }

  // Both answers may violate a row by the primal tolerance (times the problem's scale), and a
  // row with multiplier y moves the optimum by y per unit of violation: so the objectives of
  // two answers within tolerance may differ by the largest multiplier times that, beyond
  // rounding.
  double objective_bound(const QpProblem& problem, const QpSolution& solution) const {
    const double scale = kkt_residuals(problem, solution.x(), solution.row_multipliers(),
                                       solution.bound_multipliers())
                             .scale;
    const double y = std::max({solution.row_multipliers().lpNorm<Eigen::Infinity>(),
                               other_.row_multipliers().lpNorm<Eigen::Infinity>(),
                               solution.bound_multipliers().lpNorm<Eigen::Infinity>(),
                               other_.bound_multipliers().lpNorm<Eigen::Infinity>()});
    return 1e-8 * (1.0 + std::abs(solution.objective)) +
           2.0 * y * QpOptions{}.primal_tolerance * scale;
  }
  std::unique_ptr<QpBackend> fresh_instance() const override {
    return std::make_unique<TwinBackend>(dense_->fresh_instance(), sparse_->fresh_instance(),
                                         record_);
  }

 private:
  std::unique_ptr<QpBackend> dense_;
  std::unique_ptr<QpBackend> sparse_;
  TwinRecord* record_;
  QpSolution other_;
};

double quantile(std::vector<double> values, double q) {
  if (values.empty())
    return 0.0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(q * static_cast<double>(values.size() - 1))];
}

void record_property(const std::string& key, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  ::testing::Test::RecordProperty(key, text);
}

TwinRecord twin_run(int arms, bool coupled, int cycles) {
  TwinRecord record;
  Cell cell(arms, false,
            std::make_unique<TwinBackend>(make_backend("active_set"), make_backend("sparse_ldl_ip"),
                                          &record),
            coupled);
  test::ClosedLoop loop(arms, cell.resolver->options().period);
  Eigen::VectorXd qd(7 * arms);
  for (int k = 0; k < cycles; ++k) {
    EXPECT_EQ(cell.resolver->resolve(loop.q, loop.q_v, loop.prev, qd).outcome, ResolveOutcome::ok)
        << "cycle " << k;
    loop.step(qd);
  }
  return record;
}

// The bound on x: where the level Hessian is rho = 0.01 on the joints and the frozen bands are
// a primal tolerance wide, two answers within tolerance may lie up to about tolerance * scale /
// rho apart (1e-4 here), and the coupled cell's conflicting levels reach that. The objectives
// agree to their bound on every QP, and x to 1e-8 on most.
TEST(WorkcellBackends, SparseSolvesTheDenseCascadesLevelQpsAlike) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  for (const bool coupled : {false, true}) {
    SCOPED_TRACE(coupled ? "coupled" : "decoupled");
    const TwinRecord record = twin_run(2, coupled, 400);
    EXPECT_EQ(record.qps, 1600);
    EXPECT_EQ(record.sparse_unusable, 0);
    EXPECT_EQ(record.objective_beyond_bound, 0);
    EXPECT_LE(quantile(record.dx, 0.5), 1e-8);
    if (!coupled) {
      EXPECT_EQ(record.sparse_solved, record.qps);
      EXPECT_LE(quantile(record.dx, 0.9), 1e-8);
    }
    const std::string tag = coupled ? "coupled_" : "decoupled_";
    record_property(tag + "median_dx", quantile(record.dx, 0.5));
    record_property(tag + "largest_dx", quantile(record.dx, 1.0));
    record_property(tag + "largest_relative_df", quantile(record.df, 1.0));
  }
}

// Both backends drive their own cascade, with the same inputs each cycle (the dense command
// closes the loop). Each level's frozen bands are centred on what that backend achieved above,
// so differences at rounding level carry down the cascade: the commands agree to 1e-8 in the
// median cycle and 1e-7 in the worst.
TEST(WorkcellBackends, DenseAndSparseGiveADecoupledCellTheSameCommands) {
  if (!SparseLdlIpSolver::available())
    GTEST_SKIP() << "built with HITASK_WITH_SUITESPARSE=OFF";
  const int arms = 2;
  Cell dense(arms, false, "active_set");
  Cell sparse(arms, false, "sparse_ldl_ip");
  const int n = 7 * arms;
  test::ClosedLoop loop(arms, dense.resolver->options().period);
  Eigen::VectorXd qd_dense(n);
  Eigen::VectorXd qd_sparse(n);
  std::vector<double> diff;
  for (int k = 0; k < 400; ++k) {
    const ResolverReport& a = dense.resolver->resolve(loop.q, loop.q_v, loop.prev, qd_dense);
    const ResolverReport& b = sparse.resolver->resolve(loop.q, loop.q_v, loop.prev, qd_sparse);
    ASSERT_EQ(a.outcome, ResolveOutcome::ok) << "cycle " << k;
    ASSERT_EQ(b.outcome, ResolveOutcome::ok) << "cycle " << k;
    for (std::size_t level = 0; level < b.levels.size(); ++level)
      EXPECT_EQ(b.levels[level].status, QpStatus::solved) << "cycle " << k << " level " << level;
    diff.push_back((qd_dense - qd_sparse).lpNorm<Eigen::Infinity>());
    loop.step(qd_dense);
  }
  EXPECT_LE(quantile(diff, 0.5), 1e-8);
  EXPECT_LE(quantile(diff, 1.0), 1e-7);
  record_property("median_difference", quantile(diff, 0.5));
  record_property("largest_difference", quantile(diff, 1.0));
}

}  // namespace
}  // namespace hitask
