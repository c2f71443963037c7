// One full control cycle of the resolver (kinematics, task rows, joint-limit shaping, every
// level's QP) for the paper's Table II and Table III stacks on the LBR IV, and both at once on
// dual_lbr4 (scenarios/dual_arm_decoupled.yaml, 14 joints, 7 levels), and the two arms
// carrying a bar (scenarios/dual_arm_carry.yaml, a user-defined coupling task), and the
// workcells of N = 1 to 16 arms (workcell_stack(), decoupled and coupled), per backend.
//
// The states replayed are a recorded closed-loop run: the stack's resolver drives q_v from the
// scenario's start pose for 2000 cycles (4 s) while the physical arm follows with a first-order
// lag (q += 0.3 (q_v - q) per cycle), so the QPs drift like control ticks and the warm starts
// are those of a real loop. Each benchmark iteration is one cycle of that replay.
// Counters (from the resolver's own steady_clock timing): median and p99 of the full cycle and
// of its QP part, and the rest (cycle - QP), and the slowest cycle, in ns. The `untimed`
// variant turns the resolver's clock reads off and times the cycle around resolve(): the
// cycle a loop pays that does not read the per-level times, without the QP part. The
// `diagnosis` variant adds the conflict attribution (ResolverOptions::diagnose_conflicts): its
// cost is in the cycle and in `rest`, not in the QP part. The `blocks` variant solves each
// level of a cell of independent arms as its blocks (ResolverOptions::split_blocks). The
// `dense_form` variants give the sparse backend, and the block splitter, dense level QPs
// (ResolverOptions::sparse_levels off) instead of the sparse ones they take by default.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "../examples/dual_arm_carry/relative_position_task.hpp"
#include "../examples/workcell/workcell_stack.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"

#ifndef HITASK_SCENARIO_DIR
#error "HITASK_SCENARIO_DIR must name the scenarios/ folder"
#endif

namespace {

struct Recorded {
  std::vector<Eigen::VectorXd> q, q_v, qd_prev;
  std::map<std::string, int> failures;  // outcome of the recording run, for the log
};

struct Setup {
  std::unique_ptr<hitask::KdlRobot> robot;
  hitask::TaskStack stack;
  hitask::ResolverOptions options;
};

// "workcell_N" or "workcell_coupled_N": the number of arms N, and whether the cell is coupled.
// 0 arms for any other name.
int workcell_arms(const std::string& name, bool* coupled = nullptr) {
  if (name.rfind("workcell_", 0) != 0)
    return 0;
  const bool is_coupled = name.rfind("workcell_coupled_", 0) == 0;
  if (coupled != nullptr)
    *coupled = is_coupled;
  return std::stoi(name.substr(is_coupled ? 17 : 9));
}

// A stack from a scenario file, or a workcell's (workcell_arms()) from workcell_stack().
Setup load(const std::string& file) {
  Setup setup;
  bool coupled = false;
  const int arms = workcell_arms(file, &coupled);
  const hitask::TaskStackFile parsed =
      arms > 0 ? hitask::parse_task_stack(workcell::workcell_stack(arms, coupled), file)
               : hitask::read_task_stack_file(std::string(HITASK_SCENARIO_DIR) + "/" + file);
  hitask::ChainOptions chain;
  chain.tip_link = parsed.robot_tip.value;
  setup.robot =
      std::make_unique<hitask::KdlRobot>(hitask::KdlRobot::builtin(parsed.robot.value, chain));
  // The built-in types and the carry example's coupling task.
  hitask::TaskRegistry registry = hitask::TaskRegistry::with_builtins();
  carry::register_relative_position(registry);
  setup.stack = hitask::build_task_stack(parsed, *setup.robot, registry);
  setup.robot->set_limits(setup.stack.limits);
  setup.options = hitask::resolver_options(setup.stack);
  return setup;
}

// Start pose of the paper's runs (the Table II file's simulation section): tool pointing down;
// on each arm of a cell.
Eigen::VectorXd start_pose(int n) {
  const double d = std::acos(-1.0) / 180.0;
  Eigen::VectorXd arm(7);
  arm << 45 * d, -50 * d, 0, 60 * d, 0, -70 * d, 0;
  Eigen::VectorXd q(n);
  for (int j = 0; j < n; ++j)
    q(j) = arm(j % 7);
  return q;
}

Recorded record(const std::string& file, int cycles) {
  Setup setup = load(file);
  std::unique_ptr<hitask::QpBackend> backend = hitask::make_backend("active_set");
  hitask::Resolver resolver(*setup.robot, setup.stack.stiffness, setup.stack.levels, *backend,
                            setup.options);
  Recorded rec;
  const int n = setup.robot->dof();
  Eigen::VectorXd q = start_pose(n);
  Eigen::VectorXd q_v = q;
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd(n);
  for (int k = 0; k < cycles; ++k) {
    rec.q.push_back(q);
    rec.q_v.push_back(q_v);
    rec.qd_prev.push_back(prev);
    const hitask::ResolverReport& report = resolver.resolve(q, q_v, prev, qd);
    if (report.outcome != hitask::ResolveOutcome::ok) {
      const auto level = static_cast<std::size_t>(std::max(report.failed_level, 0));
      ++rec.failures[std::string(hitask::to_string(report.outcome)) + " at level " +
                     std::to_string(level + 1) + ": " +
                     std::string(hitask::to_string(report.levels[level].status))];
    }
    q_v += setup.options.period * qd;
    q += 0.3 * (q_v - q);
    prev = qd;
  }
  return rec;
}

double percentile(std::vector<double>& values, double p) {
  if (values.empty())
    return 0.0;
  const auto k = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

// The variants of the default backend: a cycle without the resolver's own clock reads
// (ResolverOptions::measure_time off), timed here around resolve() instead, so without the QP
// part; and the cycle with the conflict attribution.
struct Variant {
  bool untimed = false;
  bool diagnose = false;    // the conflict attribution of every unmet task (as `hitask run` has it)
  bool blocks = false;      // each level solved as its independent blocks (split_blocks)
  bool dense_form = false;  // dense level QPs for a backend that takes sparse ones
};

void full_cycle(benchmark::State& state, const std::string& file, const std::string& backend_name,
                const Recorded* rec, Variant variant) {
  Setup setup = load(file);
  setup.options.measure_time = !variant.untimed;
  setup.options.diagnose_conflicts = variant.diagnose;
  setup.options.split_blocks = variant.blocks;
  setup.options.sparse_levels = !variant.dense_form;
  std::unique_ptr<hitask::QpBackend> backend = hitask::make_backend(backend_name);
  hitask::Resolver resolver(*setup.robot, setup.stack.stiffness, setup.stack.levels, *backend,
                            setup.options);
  Eigen::VectorXd qd(setup.robot->dof());
  const std::size_t count = rec->q.size();
  std::vector<double> total, qp, rest;
  total.reserve(1 << 20);
  qp.reserve(1 << 20);
  rest.reserve(1 << 20);
  std::size_t k = 0;
  int failures = 0;
  for (auto _ : state) {
    using Clock = std::chrono::steady_clock;
    const auto start = variant.untimed ? Clock::now() : Clock::time_point{};
    const hitask::ResolverReport& report =
        resolver.resolve(rec->q[k], rec->q_v[k], rec->qd_prev[k], qd);
    benchmark::DoNotOptimize(qd.data());
    const auto end = variant.untimed ? Clock::now() : Clock::time_point{};
    if (report.outcome != hitask::ResolveOutcome::ok) {
      ++failures;
      if (failures == 1) {
        std::fprintf(stderr, "%s/%s first failed cycle (replay state %zu):\n%s", file.c_str(),
                     backend_name.c_str(), k, report.summary().c_str());
      }
    }
    if (variant.untimed && total.size() < total.capacity()) {
      total.push_back(std::chrono::duration<double, std::nano>(end - start).count());
    } else if (total.size() < total.capacity()) {
      total.push_back(static_cast<double>(report.total_time_ns));
      qp.push_back(static_cast<double>(report.qp_time_ns));
      rest.push_back(static_cast<double>(report.total_time_ns - report.qp_time_ns));
    }
    if (++k == count)
      k = 0;  // the replay restarts: warm starts from the last state (a jump)
  }
  state.counters["cycle_median_ns"] = percentile(total, 0.5);
  state.counters["cycle_p99_ns"] = percentile(total, 0.99);
  // The worst cycle: a solve that runs to its cap shows here long before it moves the p99 (it
  // includes the machine's own interruptions, so read it across repetitions).
  state.counters["cycle_max_ns"] = percentile(total, 1.0);
  if (!variant.untimed) {
    state.counters["qp_median_ns"] = percentile(qp, 0.5);
    state.counters["qp_p99_ns"] = percentile(qp, 0.99);
    state.counters["rest_median_ns"] = percentile(rest, 0.5);
    state.counters["rest_p99_ns"] = percentile(rest, 0.99);
  }
  state.counters["failed_cycles"] = failures;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::pair<std::string, std::string>> stacks{
      {"table2", "table2_point_to_point.yaml"},
      {"table3", "table3_cup_holding.yaml"},
      {"dual_arm_decoupled", "dual_arm_decoupled.yaml"},
      {"dual_arm_carry", "dual_arm_carry.yaml"},
      {"workcell_1", "workcell_1"},
      {"workcell_2", "workcell_2"},
      {"workcell_4", "workcell_4"},
      {"workcell_8", "workcell_8"},
      {"workcell_16", "workcell_16"},
      {"workcell_coupled_2", "workcell_coupled_2"},
      {"workcell_coupled_4", "workcell_coupled_4"},
      {"workcell_coupled_8", "workcell_coupled_8"},
      {"workcell_coupled_16", "workcell_coupled_16"}};
  // Recorded on first use, so that a filtered run records only the stacks it times.
  static std::vector<std::unique_ptr<Recorded>> recordings(stacks.size());
  for (std::size_t s = 0; s < stacks.size(); ++s) {
    bool coupled = false;
    const int arms = workcell_arms(stacks[s].first, &coupled);
    const bool workcell = arms > 0;
    for (const hitask::BackendInfo& info : hitask::backends()) {
      if (!info.available)
        continue;
      // The other backends where a run of theirs fits in a benchmark's time (sparse_ldl_ip,
      // made for the large sparse levels, on every workcell).
      if (workcell && info.name != "active_set" && info.name != "sparse_ldl_ip" &&
          (info.name != "ipopt" ? arms > 2 : arms > 8))
        continue;
      const std::pair<const char*, Variant> variants[] = {
          {"", {}},
          {"/untimed", {true, false, false}},
          {"/diagnosis", {false, true, false}},
          {"/blocks", {false, false, true}},
          {"/dense_form", {false, false, false, true}},
          {"/blocks/dense_form", {false, false, true, true}}};
      // Blocks on the cells: the coupled one splits only its levels above the coupling.
      const bool splits = workcell || stacks[s].first == "dual_arm_decoupled";
      for (const auto& [suffix, variant] : variants) {
        const bool is_default = suffix[0] == '\0';
        // The variants are compared on the default backend only: the clock and the attribution
        // on the paper's stacks, the blocks on the cells of arms.
        // The dense form against the sparse one on the cells: the sparse backend, and the
        // block splitter (which takes the sparse form) around the default one.
        if (variant.dense_form) {
          if (!workcell || info.name != (variant.blocks ? "active_set" : "sparse_ldl_ip"))
            continue;
        } else if (!is_default &&
                   (info.name != "active_set" || (variant.blocks ? !splits : workcell))) {
          continue;
        }
        const std::string name =
            "full_cycle/" + stacks[s].first + "/" + std::string(info.name) + suffix;
        const bool slow = info.name != "active_set";
        auto* bench = benchmark::RegisterBenchmark(
            name.c_str(), [file = stacks[s].second, backend = std::string(info.name),
                           rec = &recordings[s], variant](benchmark::State& st) {
              if (*rec == nullptr)
                *rec = std::make_unique<Recorded>(record(file, 2000));
              full_cycle(st, file, backend, rec->get(), variant);
            });
        bench->Unit(benchmark::kMicrosecond);
        if (slow)
          bench->Iterations(workcell ? 50 : 400);
      }
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
