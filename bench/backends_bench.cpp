// The same robot-sized QP sequences through every compiled-in backend: which backend fits a
// 500 Hz cycle?
//
// Each benchmark walks a precomputed sequence of drifting problems (consecutive control ticks,
// all matrices changing), one solve per benchmark iteration, each warm-started from the
// previous tick (the ActiveSet for active_set, the previous point for Ipopt and NLopt). Besides
// Google Benchmark's mean time per iteration, every solve is timed on its own, by the thread's
// CPU clock (CLOCK_THREAD_CPUTIME_ID: what the solve itself used, robust against other
// processes on a shared machine) and by the wall clock, and the counters report, over all
// solves of the run:
//   cpu_median_us, cpu_p99_us    per-solve thread CPU time
//   wall_median_us, wall_p99_us  per-solve wall time (includes preemption)
//   failures                     solves whose status was not usable
//   iterations                   the backend's iterations (NLopt: evaluations) per solve
//
//   hitask_bench_backends --benchmark_counters_tabular=true
//
// Problems:
//   anchor        n = 15, 20 two-sided rows, 15 finite bounds, dense H (docs/benchmarks.md)
//   paper_3       the paper's level shape: w = [qd; s], 7 joints, 3 task rows + 3 frozen rows,
//                 H = diag(rho I, I), rho = 0.01, bounds on qd only (s unbounded)
//   paper_6       as paper_3 with 6 task rows + 6 frozen rows
//
// And the sparse levels of a robot workcell (tests/solvers/qp_workcell.hpp), for the backends
// meant for them (sparse_ldl_ip, and active_set for comparison up to 60 arms):
//   workcell/<backend>/arms:A   A arms of 7 joints and 6 task rows each, 3 hard rows per arm,
//                               one coupling row per neighbouring pair: n = 13 A variables,
//                               about 10 A rows; g and the bounds drift, the pattern stays
//   workcell/sparse_ldl_ip/sparse_form/arms:A   the same QPs in the sparse form
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <string>
#include <vector>

#include "hitask/solvers/registry.hpp"
#include "qp_catalogue.hpp"
#include "qp_workcell.hpp"

namespace hitask::test {
namespace {

constexpr int kTicks = 500;

enum Shape { anchor = 0, paper_3 = 1, paper_6 = 2 };

CatalogueProblem base_problem(int shape) {
  switch (shape) {
    case anchor:
      return anchor_problem(7);
    case paper_3:
      return paper_level(7, 3, 3, 0.01, false, 203);
    default:
      return paper_level(7, 6, 6, 0.01, false, 206);
  }
}

std::vector<QpProblem> sequence(int shape) {
  const DriftingQp drift(base_problem(shape), 0.02, 500.0, 17);
  std::vector<QpProblem> out;
  out.reserve(kTicks);
  for (int t = 0; t < kTicks; ++t) {
    QpProblem& p = out.emplace_back(drift.base().dims());
    drift.write(t, true, p);
  }
  return out;
}

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

double percentile(std::vector<double>& values, double q) {
  if (values.empty())
    return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

void BM_Backend(benchmark::State& state, const std::string& backend_name) {
  const int shape = static_cast<int>(state.range(0));
  const std::vector<QpProblem> problems = sequence(shape);
  const QpDims dims = problems.front().dims();
  const auto backend = make_backend(backend_name);
  backend->setup(dims, QpOptions{});
  QpSolution solution(dims);
  std::vector<double> times_us;
  std::vector<double> cpu_us;
  times_us.reserve(static_cast<std::size_t>(state.max_iterations));
  cpu_us.reserve(static_cast<std::size_t>(state.max_iterations));
  std::size_t tick = 0;
  long iterations = 0;
  long failures = 0;
  for (auto _ : state) {
    const QpProblem& p = problems[tick];
    const double cpu_start = thread_cpu_us();
    const auto start = std::chrono::steady_clock::now();
    const QpStatus status = backend->solve(p, solution, &solution.active);
    const auto stop = std::chrono::steady_clock::now();
    cpu_us.push_back(thread_cpu_us() - cpu_start);
    benchmark::DoNotOptimize(solution.x().data());
    times_us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
    iterations += solution.iterations;
    failures += is_usable(status) ? 0 : 1;
    tick = tick + 1 == problems.size() ? 0 : tick + 1;
  }
  const auto solves = static_cast<double>(times_us.size());
  state.counters["n"] = dims.variables;
  state.counters["rows"] = dims.rows;
  state.counters["iterations"] = static_cast<double>(iterations) / solves;
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["cpu_median_us"] = percentile(cpu_us, 0.5);
  state.counters["cpu_p99_us"] = percentile(cpu_us, 0.99);
  state.counters["wall_median_us"] = percentile(times_us, 0.5);
  state.counters["wall_p99_us"] = percentile(times_us, 0.99);
}

// Solves per run: enough for a stable p99 without spending minutes in Ipopt.
benchmark::IterationCount solves_for(std::string_view backend) {
  if (backend == "active_set")
    return 20000;
  if (backend == "ipopt")
    return 500;
  return 2000;
}

// A drifting sequence of one workcell level: g and the bounds move, the sparsity pattern
// (and so the sparse backend's symbolic analysis) stays.
std::vector<QpProblem> workcell_sequence(int arms, int ticks) {
  WorkcellSpec spec;
  spec.arms = arms;
  spec.duplicates = 0;  // a repeated row would drift apart from its copy: infeasible
  spec.seed = 41;
  const CatalogueProblem base = workcell_level(spec);
  std::vector<QpProblem> out;
  out.reserve(static_cast<std::size_t>(ticks));
  for (int t = 0; t < ticks; ++t) {
    QpProblem& p = out.emplace_back(base.problem);
    const double phase = 0.1 * t;
    for (int j = 0; j < p.variables(); ++j)
      p.g()(j) += 0.05 * std::sin(phase + j);
    for (int i = 0; i < p.rows(); ++i) {
      const double shift = 0.01 * std::cos(phase + 2 * i);
      p.lbC()(i) += shift;
      p.ubC()(i) += shift;
    }
  }
  return out;
}

void BM_Workcell(benchmark::State& state, const std::string& backend_name, bool sparse) {
  const int arms = static_cast<int>(state.range(0));
  std::vector<QpProblem> problems = workcell_sequence(arms, 20);
  if (sparse) {
    for (QpProblem& p : problems)
      p = sparse_form(p);
  }
  const QpDims dims = problems.front().dims();
  const auto backend = make_backend(backend_name);
  backend->setup(dims, QpOptions{});
  QpSolution solution(dims);
  backend->solve(problems.front(), solution);  // the first solve of the pattern analyses it
  std::vector<double> cpu_us;
  std::size_t tick = 0;
  long iterations = 0;
  long failures = 0;
  long infeasible = 0;
  for (auto _ : state) {
    const double cpu_start = thread_cpu_us();
    const QpStatus status = backend->solve(problems[tick], solution, &solution.active);
    cpu_us.push_back(thread_cpu_us() - cpu_start);
    benchmark::DoNotOptimize(solution.x().data());
    iterations += solution.iterations;
    failures += is_usable(status) ? 0 : 1;
    infeasible += status == QpStatus::infeasible ? 1 : 0;
    tick = tick + 1 == problems.size() ? 0 : tick + 1;
  }
  state.counters["n"] = dims.variables;
  state.counters["rows"] = dims.rows;
  state.counters["infeasible"] = static_cast<double>(infeasible);
  state.counters["iterations"] =
      static_cast<double>(iterations) / static_cast<double>(cpu_us.size());
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["cpu_median_us"] = percentile(cpu_us, 0.5);
  state.counters["cpu_p99_us"] = percentile(cpu_us, 0.99);
}

const bool kWorkcellRegistered = [] {
  for (const BackendInfo& info : backends()) {
    if (!info.available || (info.name != "sparse_ldl_ip" && info.name != "active_set"))
      continue;
    const std::string name(info.name);
    for (const bool sparse : {false, true}) {
      if (sparse && name != "sparse_ldl_ip")
        continue;  // the backend that takes the sparse form
      auto* b = benchmark::RegisterBenchmark(
          ("workcell/" + name + (sparse ? "/sparse_form" : "")).c_str(),
          [name, sparse](benchmark::State& s) { BM_Workcell(s, name, sparse); });
      b->ArgName("arms")->Arg(4)->Arg(16)->Arg(60);
      if (name == "sparse_ldl_ip")
        b->Arg(154);
      b->Unit(benchmark::kMicrosecond);
    }
  }
  return true;
}();

const bool kRegistered = [] {
  for (const BackendInfo& info : backends()) {
    if (!info.available)
      continue;
    const std::string name(info.name);
    benchmark::RegisterBenchmark(("backends/" + name).c_str(),
                                 [name](benchmark::State& s) { BM_Backend(s, name); })
        ->ArgName("shape")
        ->Arg(anchor)
        ->Arg(paper_3)
        ->Arg(paper_6)
        ->Iterations(solves_for(name))
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
}  // namespace hitask::test

BENCHMARK_MAIN();
