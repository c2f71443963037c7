// A workcell's levels solved as their independent blocks (ResolverOptions::split_blocks) give
// the commands of the levels solved whole, cycle by cycle of a closed loop, and allocate only
// in the first cycle.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>

#include "../../examples/workcell/workcell_stack.hpp"
#include "allocation_counter.hpp"
#include "hitask/core/block_splitting.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"

namespace hitask {
namespace {

struct Cell {
  KdlRobot robot;
  TaskStack stack;
  std::unique_ptr<Resolver> resolver;

  Cell(int arms, bool split) : robot(KdlRobot::builtin("workcell_lbr4_" + std::to_string(arms))) {
    const TaskStackFile parsed = parse_task_stack(workcell::workcell_stack(arms), "workcell");
    stack = build_task_stack(parsed, robot, TaskRegistry::with_builtins());
    robot.set_limits(stack.limits);
    ResolverOptions options = resolver_options(stack);
    options.split_blocks = split;
    resolver = std::make_unique<Resolver>(robot, stack.stiffness, stack.levels,
                                          make_backend("active_set"), options);
  }
};

TEST(WorkcellBlocks, SplitLevelsGiveTheCommandsOfWholeLevels) {
  const int arms = 4;
  Cell whole(arms, false);
  Cell split(arms, true);
  const int n = 7 * arms;
  const double d = std::numbers::pi / 180.0;
  Eigen::VectorXd q(n);
  for (int j = 0; j < n; ++j) {
    const double start[7] = {45 * d, -50 * d, 0, 60 * d, 0, -70 * d, 0};
    q(j) = start[j % 7] + 0.05 * (j / 7);  // the arms start apart, so their levels differ
  }
  Eigen::VectorXd q_v = q;
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd_whole(n);
  Eigen::VectorXd qd_split(n);
  double worst = 0.0;
  std::size_t late_allocations = 0;
  const int cycles = 400;
  for (int k = 0; k < cycles; ++k) {
    const ResolverReport& a = whole.resolver->resolve(q, q_v, prev, qd_whole);
    const ResolverReport* report = nullptr;
    if (k == 0) {
      // The first cycle sets up the blocks' solvers (it allocates); none after it does.
      report = &split.resolver->resolve(q, q_v, prev, qd_split);
    } else {
      test::AllocationScope scope;
      report = &split.resolver->resolve(q, q_v, prev, qd_split);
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
    q_v += whole.resolver->options().period * qd_whole;
    q += 0.3 * (q_v - q);
    prev = qd_whole;
  }
  EXPECT_LE(worst, 1e-8);
  EXPECT_EQ(late_allocations, 0u);
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("largest_difference", text);
}

}  // namespace
}  // namespace hitask
