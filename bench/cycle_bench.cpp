// One full control cycle (Resolver::resolve: kinematics, task rows, joint-limit shaping and every
// level QP) per backend, on scaled stacks: 2, 4 and 8 priority levels on serial chains of 7, 14
// and 28 joints. The chain follows a moving Cartesian target; the virtual set point is integrated
// and the physical robot follows it exactly (q = q_v), so the QP sequence drifts like a real run.
// Only resolve() is timed (manual time = thread CPU time, see thread_seconds()). The paper's
// Table II/III stacks are in resolver_bench.cpp; their 500 Hz latency distributions come from
// `hitask replay` of a recorded run (docs/benchmarks.md, "500 Hz latency report").
//
// Arguments: backend index (registry order), levels, joints.
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "dh_robot.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/builtin_tasks.hpp"

namespace {

// Manual time is the CPU time of this thread spent in resolve(): the machine these figures come
// from is shared, and wall time would count other jobs' time slices. On an idle machine both
// agree (plus about 0.2 us per reading of this clock).
double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

using hitask::test::DhJoint;
using hitask::test::DhRobot;

// A chain of `joints` joints made of LBR-like 7-joint segments (alternating +-90 deg twists),
// scaled so that the total reach stays about 1.1 m whatever the length.
DhRobot make_chain(int joints) {
  const double h = std::numbers::pi / 2;
  const double link = 1.1 / (0.5 * joints + 0.5);
  std::vector<DhJoint> dh;
  for (int i = 0; i < joints; ++i) {
    const double alpha = (i % 2 == 0) ? h : -h;
    const double d = (i % 2 == 0) ? link : 0.0;
    dh.push_back({0.0, i + 1 == joints ? 0.0 : alpha, d, 0.0});
  }
  hitask::JointLimits limits = hitask::JointLimits::unlimited(joints);
  for (int i = 0; i < joints; ++i) {
    limits.position_min(i) = -hitask::test::deg(120);
    limits.position_max(i) = hitask::test::deg(120);
    limits.velocity_max(i) = hitask::test::deg(60);
    limits.torque_max(i) = 100.0;
  }
  return DhRobot(std::move(dh), std::move(limits));
}

Eigen::MatrixXd rows_of_identity(int full, int first, int count) {
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(count, full);
  for (int r = 0; r < count; ++r)
    S(r, first + r) = 1.0;
  return S;
}

// Level 0: tool position (3 rows, moving target); level 1: orientation held at start (3 rows)
// or, with two levels, a joint posture; levels 2..L-1: joint-position tasks on successive groups
// of joints, the last on all joints. Joint targets alternate in sign to conflict with the pose.
struct ScaledStack {
  ScaledStack(int levels, int joints)
      : robot(make_chain(joints)),
        stiffness(200.0 * Eigen::MatrixXd::Identity(joints, joints)),
        q(Eigen::VectorXd::Constant(joints, 0.3)),
        qd(Eigen::VectorXd::Zero(joints)),
        qd_prev(Eigen::VectorXd::Zero(joints)) {
    for (int i = 0; i < joints; ++i)
      q(i) = (i % 2 == 0 ? 0.4 : -0.3) * (1.0 + 0.1 * i / joints);
    hitask::Pose tool;
    robot.forward_kinematics(q, tool);
    start = tool.position;

    auto position = std::make_unique<hitask::CartesianPoseTask>("position");
    position->set_subspace(rows_of_identity(6, 0, 3));
    position->set_gain(3.0);
    position_task = position.get();
    tasks.push_back(std::move(position));
    if (levels >= 3) {
      auto orientation = std::make_unique<hitask::CartesianPoseTask>("orientation");
      orientation->set_subspace(rows_of_identity(6, 3, 3));
      orientation->set_target(Eigen::Vector3d::Zero());
      orientation->set_gain(3.0);
      tasks.push_back(std::move(orientation));
    }
    const int joint_levels = levels - static_cast<int>(tasks.size());
    for (int k = 0; k < joint_levels; ++k) {
      auto posture =
          std::make_unique<hitask::JointPositionTask>("posture" + std::to_string(k), joints);
      const bool last = k + 1 == joint_levels;
      const int group = std::max(1, joints / std::max(1, joint_levels - 1));
      const int first = last ? 0 : std::min(k * group, joints - 1);
      const int count = last ? joints : std::min(group, joints - first);
      posture->set_subspace(rows_of_identity(joints, first, count));
      Eigen::VectorXd target(count);
      for (int r = 0; r < count; ++r)
        target(r) = ((first + r) % 2 == 0 ? 1.0 : -1.0) * 0.2;
      posture->set_target(target);
      posture->set_gain(0.3);
      tasks.push_back(std::move(posture));
    }
  }

  void step(double t, double period) {
    const Eigen::Vector3d target =
        start +
        Eigen::Vector3d(0.1 * std::sin(t), 0.1 * (std::cos(t) - 1.0), 0.05 * std::sin(2 * t));
    position_task->set_target(target);
    (void)period;
  }

  DhRobot robot;
  Eigen::MatrixXd stiffness;
  Eigen::VectorXd q;
  Eigen::VectorXd qd;
  Eigen::VectorXd qd_prev;
  Eigen::Vector3d start;
  std::vector<std::unique_ptr<hitask::Task>> tasks;
  hitask::CartesianPoseTask* position_task = nullptr;
};

void BM_Cycle_Scaled(benchmark::State& state) {
  const auto infos = hitask::backends();
  const auto& info = infos[static_cast<std::size_t>(state.range(0))];
  const int levels = static_cast<int>(state.range(1));
  const int joints = static_cast<int>(state.range(2));
  if (!info.available) {
    state.SkipWithError("backend not compiled in");
    return;
  }
  ScaledStack stack(levels, joints);
  std::vector<hitask::Task*> ptrs;
  for (const auto& t : stack.tasks)
    ptrs.push_back(t.get());
  hitask::ResolverOptions options;
  hitask::Resolver resolver(stack.robot, stack.stiffness, std::span<hitask::Task* const>(ptrs),
                            hitask::make_backend(info.name), options);

  // 10 s of motion, then back to the start: the sequence repeats without drifting away.
  const long period_cycles = 5000;
  const Eigen::VectorXd q0 = stack.q;
  long k = 0;
  long failed = 0;
  long qp_rows = 0;
  for (auto _ : state) {
    if (k == period_cycles) {
      k = 0;
      stack.q = q0;
      stack.qd_prev.setZero();
      resolver.reset_warm_start();
    }
    stack.step(static_cast<double>(k) * options.period, options.period);
    const double start = thread_seconds();
    const hitask::ResolverReport& report =
        resolver.resolve(stack.q, stack.q, stack.qd_prev, stack.qd);
    state.SetIterationTime(thread_seconds() - start);
    if (report.outcome != hitask::ResolveOutcome::ok)
      ++failed;
    qp_rows += report.levels.back().qp_rows;
    stack.q += options.period * stack.qd;
    stack.qd_prev = stack.qd;
    ++k;
  }
  state.SetLabel(std::string(info.name));
  state.counters["levels"] = levels;
  state.counters["joints"] = joints;
  state.counters["failed_cycles"] = static_cast<double>(failed);
  state.counters["last_level_rows"] =
      benchmark::Counter(static_cast<double>(qp_rows), benchmark::Counter::kAvgIterations);
}

void scaled_arguments(benchmark::internal::Benchmark* b) {
  const auto infos = hitask::backends();
  for (std::size_t i = 0; i < infos.size(); ++i) {
    for (int levels : {2, 4, 8}) {
      for (int joints : {7, 14, 28})
        b->Args({static_cast<long>(i), levels, joints});
    }
  }
  b->ArgNames({"backend", "levels", "joints"});
}

BENCHMARK(BM_Cycle_Scaled)->Apply(scaled_arguments)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
