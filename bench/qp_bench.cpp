// QP solves on sequences of slowly drifting robot-sized problems, cold and warm, with all
// matrices changing every tick or only g and the bounds. Each benchmark cycles through a
// precomputed sequence so that building the problems is not timed.
//
//   hitask_bench_qp --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "hitask/solvers/registry.hpp"
#include "qp_catalogue.hpp"

namespace hitask::test {
namespace {

constexpr int kTicks = 2000;

enum Shape { anchor = 0, random_small = 1, random_large = 2, paper = 3, paper_rho0 = 4 };

CatalogueProblem base_problem(int shape, int size) {
  switch (shape) {
    case anchor:
      return anchor_problem(7);
    case random_small:
    case random_large: {
      RandomQpSpec spec;
      spec.variables = size;
      spec.rows = std::min(30, 2 * size);
      spec.condition = 100.0;
      spec.active_fraction = 0.7;
      spec.equalities = true;
      spec.degenerate = false;
      spec.seed = 100 + size;
      return random_known_optimum(spec);
    }
    case paper:
      return paper_level(7, size, size, 0.01, false, 200 + size);
    default:
      return paper_level(7, size, size, 0.0, false, 300 + size);
  }
}

// A sequence of ticks of one drifting problem.
std::vector<QpProblem> sequence(int shape, int size, bool matrices_change) {
  const DriftingQp drift(base_problem(shape, size), 0.02, 500.0, 17);
  std::vector<QpProblem> out;
  out.reserve(kTicks);
  for (int t = 0; t < kTicks; ++t) {
    QpProblem& p = out.emplace_back(drift.base().dims());
    drift.write(t, matrices_change, p);
  }
  return out;
}

// Arguments: shape, size, matrices change (0/1), warm (0/1), validate (QpOptions::
// validate_problem, 0/1).
void BM_QpSequence(benchmark::State& state, const std::string& backend_name) {
  const int shape = static_cast<int>(state.range(0));
  const int size = static_cast<int>(state.range(1));
  const bool matrices_change = state.range(2) != 0;
  const bool warm = state.range(3) != 0;
  QpOptions options;
  options.validate_problem = state.range(4) != 0;
  const std::vector<QpProblem> problems = sequence(shape, size, matrices_change);
  const QpDims dims = problems.front().dims();
  const auto backend = make_backend(backend_name);
  backend->setup(dims, options);
  QpSolution solution(dims);
  std::size_t tick = 0;
  long iterations = 0;
  long active = 0;
  long failures = 0;
  long solves = 0;
  for (auto _ : state) {
    const QpProblem& p = problems[tick];
    const QpStatus status = backend->solve(p, solution, warm ? &solution.active : nullptr);
    benchmark::DoNotOptimize(solution.x().data());
    iterations += solution.iterations;
    active += solution.active.count();
    failures += is_usable(status) ? 0 : 1;
    ++solves;
    tick = tick + 1 == problems.size() ? 0 : tick + 1;
  }
  state.counters["n"] = dims.variables;
  state.counters["rows"] = dims.rows;
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
  state.counters["active"] = static_cast<double>(active) / static_cast<double>(solves);
  state.counters["failures"] = static_cast<double>(failures);
}

void shapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"shape", "size", "matrices", "warm", "validate"});
  for (int matrices : {1, 0}) {
    for (int warm : {1, 0}) {
      b->Args({anchor, 15, matrices, warm, 1});
      b->Args({anchor, 15, matrices, warm, 0});
      b->Args({random_small, 8, matrices, warm, 1});
      b->Args({random_large, 30, matrices, warm, 1});
      b->Args({paper, 6, matrices, warm, 1});   // n = 13, 12 rows
      b->Args({paper, 12, matrices, warm, 1});  // n = 19, 24 rows
      b->Args({paper_rho0, 6, matrices, warm, 1});
    }
  }
  b->Unit(benchmark::kMicrosecond);
}

// One family per compiled-in backend: "active_set", and the optional ones when built.
const bool kRegistered = [] {
  for (const BackendInfo& info : backends()) {
    if (!info.available)
      continue;
    const std::string name(info.name);
    benchmark::RegisterBenchmark(("qp/" + name).c_str(), [name](benchmark::State& s) {
      BM_QpSequence(s, name);
    })->Apply(shapes);
  }
  return true;
}();

}  // namespace
}  // namespace hitask::test

BENCHMARK_MAIN();
