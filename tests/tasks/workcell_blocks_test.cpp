// A workcell's levels solved as their independent blocks (ResolverOptions::split_blocks) give
// the commands of the levels solved whole, cycle by cycle of a closed loop, and allocate only
// in the first cycle.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "allocation_counter.hpp"
#include "hitask/core/block_splitting.hpp"
#include "workcell_cell.hpp"

namespace hitask {
namespace {

using test::Cell;

TEST(WorkcellBlocks, SplitLevelsGiveTheCommandsOfWholeLevels) {
  const int arms = 4;
  Cell whole(arms, false);
  Cell split(arms, true);
  const int n = 7 * arms;
  test::ClosedLoop loop(arms, whole.resolver->options().period);
  Eigen::VectorXd qd_whole(n);
  Eigen::VectorXd qd_split(n);
  double worst = 0.0;
  std::size_t late_allocations = 0;
  const int cycles = 400;
  for (int k = 0; k < cycles; ++k) {
    const ResolverReport& a = whole.resolver->resolve(loop.q, loop.q_v, loop.prev, qd_whole);
    const ResolverReport* report = nullptr;
    if (k == 0) {
      // The first cycle sets up the blocks' solvers (it allocates); none after it does.
      report = &split.resolver->resolve(loop.q, loop.q_v, loop.prev, qd_split);
    } else {
      test::AllocationScope scope;
      report = &split.resolver->resolve(loop.q, loop.q_v, loop.prev, qd_split);
      late_allocations += scope.count();
    }
    const ResolverReport& b = *report;
    ASSERT_EQ(a.outcome, ResolveOutcome::ok) << "cycle " << k;
    ASSERT_EQ(b.outcome, ResolveOutcome::ok) << "cycle " << k;
    for (int level = 0; level < split.resolver->level_count(); ++level) {
      const auto& backend =
          dynamic_cast<const BlockSplittingBackend&>(split.resolver->level_backend(level));
      ASSERT_EQ(backend.last_block_count(), arms) << "cycle " << k << " level " << level;
    }
    worst = std::max(worst, (qd_whole - qd_split).lpNorm<Eigen::Infinity>());
    loop.step(qd_whole);
  }
  EXPECT_LE(worst, 1e-8);
  EXPECT_EQ(late_allocations, 0u);
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("largest_difference", text);
}

}  // namespace
}  // namespace hitask
