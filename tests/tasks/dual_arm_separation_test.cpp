// scenarios/dual_arm_decoupled.yaml's controller separates: fed the same left-arm states as the
// single-arm Table II controller, every level's QP holds the single arm's QP as its left block,
// and the left-arm commands agree to what the levels' conditioning allows (docs/experiments.md,
// "Two arms in one cascade").
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "hitask/core/resolver.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/solvers/active_set_solver.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"

namespace hitask {
namespace {

const std::string kScenarios = std::string(HITASK_SOURCE_DIR) + "/scenarios/";

// The in-house solver, keeping a copy of every problem of the cycle (setup allocates the copies;
// the test does not check allocations).
class KeepingSolver final : public QpBackend {
 public:
  std::string_view name() const noexcept override { return "keeping"; }
  void setup(QpDims capacity, const QpOptions& options) override {
    solver_.setup(capacity, options);
  }
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start) noexcept override {
    problems.push_back(problem);
    return solver_.solve(problem, solution, warm_start);
  }
  QpDims capacity() const noexcept override { return solver_.capacity(); }
  std::vector<QpProblem> problems;

 private:
  ActiveSetSolver solver_;
};

struct Controller {
  KdlRobot robot = KdlRobot::builtin("lbr4");
  TaskStack stack;
  KeepingSolver solver;
  std::unique_ptr<Resolver> resolver;

  explicit Controller(const std::string& file) {
    const TaskStackFile parsed = read_task_stack_file(kScenarios + file);
    ChainOptions options;
    options.tip_link = parsed.robot_tip.value;
    robot = KdlRobot::builtin(parsed.robot.value, options);
    stack = build_task_stack(parsed, robot, TaskRegistry::with_builtins());
    robot.set_limits(stack.limits);
    resolver = std::make_unique<Resolver>(robot, stack.stiffness, stack.levels, solver,
                                          resolver_options(stack));
  }
};

// The rows and bounds of the dual QP that touch only the left joints, against the single QP.
double left_block_difference(const QpProblem& single, const QpProblem& dual) {
  double worst = (single.lb().head(7) - dual.lb().head(7)).cwiseAbs().maxCoeff();
  worst = std::max(worst, (single.ub().head(7) - dual.ub().head(7)).cwiseAbs().maxCoeff());
  int row = 0;
  for (int i = 0; i < dual.dims().rows; ++i) {
    if (dual.C().row(i).segment(7, 7).cwiseAbs().maxCoeff() != 0.0)
      continue;  // a right-arm row: it touches no left joint (checked by the row count below)
    if (row == single.dims().rows)
      return 1.0;
    worst = std::max(worst,
                     (single.C().row(row).head(7) - dual.C().row(i).head(7)).cwiseAbs().maxCoeff());
    worst = std::max({worst, std::abs(single.lbC()(row) - dual.lbC()(i)),
                      std::abs(single.ubC()(row) - dual.ubC()(i))});
    ++row;
  }
  return row == single.dims().rows ? worst : 1.0;
}

TEST(DualArmSeparation, LeftArmQpsAndCommandsAreTheSingleArmControllers) {
  Controller single("table2_point_to_point.yaml");
  Controller dual("dual_arm_decoupled.yaml");
  ASSERT_EQ(dual.robot.dof(), 14);
  ASSERT_EQ(dual.resolver->level_count(), 2 * single.resolver->level_count() - 1);
  Eigen::VectorXd q(14);
  q << 45, -50, 0, 60, 0, -70, 0, 45, -10, 0, 90, 0, -80, 0;
  q *= std::numbers::pi / 180.0;
  Eigen::VectorXd q_v = q, qd = Eigen::VectorXd::Zero(14), qd_prev = qd;
  Eigen::VectorXd qd_single = Eigen::VectorXd::Zero(7), qd_single_prev = qd_single;
  const int last = single.resolver->level_count() - 1;
  double data = 0.0, upper = 0.0, command = 0.0, gap = 0.0, violation = 0.0;
  for (int k = 0; k < 3000; ++k) {
    single.solver.problems.clear();
    dual.solver.problems.clear();
    single.resolver->resolve(q.head(7), q_v.head(7), qd_single_prev, qd_single);
    dual.resolver->resolve(q, q_v, qd_prev, qd);
    ASSERT_EQ(single.resolver->report().outcome, ResolveOutcome::ok) << k;
    ASSERT_EQ(dual.resolver->report().outcome, ResolveOutcome::ok) << k;
    for (int l = 0; l <= last; ++l) {
      // Left level l of the dual cascade is its level 2 l.
      const QpProblem& a = single.solver.problems[static_cast<std::size_t>(l)];
      const QpProblem& b = dual.solver.problems[static_cast<std::size_t>(2 * l)];
      if (l < last) {
        data = std::max(data, left_block_difference(a, b));
        upper = std::max(upper, (single.resolver->level_solution(l).x().head(7) -
                                 dual.resolver->level_solution(2 * l).x().head(7))
                                    .cwiseAbs()
                                    .maxCoeff());
      }
    }
    // The last level (the joint centre under seven frozen rows) is the ill-conditioned one: its
    // left solution in the dual cascade must solve the single arm's QP within its tolerances.
    const QpProblem& a = single.solver.problems[static_cast<std::size_t>(last)];
    const auto xd = dual.resolver->level_solution(2 * last).x();
    const auto xs = single.resolver->level_solution(last).x();
    Eigen::VectorXd x(a.dims().variables);
    x << xd.head(7), xd.tail(a.dims().variables - 7);
    const auto objective = [&](const Eigen::VectorXd& v) {
      return 0.5 * v.dot(a.H() * v) + a.g().dot(v);
    };
    const double own = objective(Eigen::VectorXd(xs));
    gap = std::max(gap, std::abs(objective(x) - own) / std::max(1e-12, std::abs(own)));
    const Eigen::VectorXd cx = a.C() * x;
    violation = std::max({violation, (cx - a.ubC()).maxCoeff(), (a.lbC() - cx).maxCoeff(),
                          (x - a.ub()).maxCoeff(), (a.lb() - x).maxCoeff()});
    command = std::max(command, (qd.head(7) - qd_single).cwiseAbs().maxCoeff());

    // A stiff arm: the state follows the set point; the left arm applies the single
    // controller's command, so both controllers see the same states.
    qd_prev = qd;
    qd_prev.head(7) = qd_single;
    qd_single_prev = qd_single;
    q_v += dual.stack.period * qd_prev;
    q += 0.3 * (q_v - q);
  }
  EXPECT_LE(data, 1e-3);       // bands of the wrench row (entries ~1e3) to 1e-6 of its scale
  EXPECT_LE(upper, 1e-6);      // levels above the last: rad/s
  EXPECT_LE(gap, 1e-4);        // relative objective gap in the single arm's last QP
  EXPECT_LE(violation, 1e-4);  // its rows and bounds
  EXPECT_LE(command, 2e-3);    // rad/s: the redundant joints, set by the last level alone
  RecordProperty("upper_levels_rad_s", std::to_string(upper));
  RecordProperty("last_level_command_rad_s", std::to_string(command));
}

}  // namespace
}  // namespace hitask
