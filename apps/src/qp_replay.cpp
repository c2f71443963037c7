#include "qp_replay.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "hitask/core/error.hpp"
#include "hitask/core/level_backends.hpp"
#include "hitask/core/numeric.hpp"
#include "hitask/core/qp_backend.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"

namespace hitask::app {

namespace {

using json = nlohmann::json;

std::int64_t now_ns(ReplayClock clock) {
  if (clock == ReplayClock::thread_cpu) {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string_view clock_name(ReplayClock clock) {
  return clock == ReplayClock::thread_cpu ? "thread_cpu" : "wall";
}

json distribution_json(const Distribution& d) {
  return {{"count", d.count}, {"mean", d.mean},  {"median", d.median}, {"p90", d.p90},
          {"p99", d.p99},     {"p99.9", d.p999}, {"max", d.max}};
}

}  // namespace

Distribution distribution(std::vector<double> values) {
  Distribution d;
  d.count = static_cast<long>(values.size());
  if (values.empty())
    return d;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values)
    sum += v;
  d.mean = sum / static_cast<double>(values.size());
  const auto rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
    return values[std::clamp<std::size_t>(k, 1, values.size()) - 1];
  };
  d.median = rank(0.5);
  d.p90 = rank(0.9);
  d.p99 = rank(0.99);
  d.p999 = rank(0.999);
  d.max = values.back();
  return d;
}

double max_violation(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x) {
  double worst = 0.0;
  for (int i = 0; i < p.rows(); ++i) {
    const double cx = p.C().row(i).dot(x);
    worst = std::max({worst, p.lbC()(i) - cx, cx - p.ubC()(i)});
  }
  for (int j = 0; j < p.variables(); ++j)
    worst = std::max({worst, p.lb()(j) - x(j), x(j) - p.ub()(j)});
  return worst;
}

BackendReplay replay_backend(const QpRecording& recording, std::string_view name,
                             const ReplayOptions& options,
                             const std::function<void(const ReplayedQp&)>& observer) {
  const QpDims capacity{std::max(recording.max_dims.variables, 1), recording.max_dims.rows};
  const auto levels = static_cast<std::size_t>(recording.max_level + 1);
  // As in the resolver: one backend instance and one problem workspace per level when the
  // backend can be duplicated, else one of each for every level.
  // Unlike the resolver, every backend is sized for the recording's largest QP.
  const std::unique_ptr<QpBackend> first = make_backend(name);
  LevelBackends backends(*first, levels);
  backends.setup(capacity, options.qp);
  std::vector<QpProblem> workspaces(backends.distinct());
  for (QpProblem& work : workspaces)
    work.reserve(capacity);

  BackendReplay out;
  out.solver = std::string(name);
  out.budget_ns = options.budget_ns;
  std::vector<ActiveSet> previous(levels);
  std::vector<std::uint8_t> has_previous(levels, 0);
  for (ActiveSet& a : previous)
    a.reserve(capacity);
  QpSolution solution(capacity);
  std::vector<double> qp_ns;
  std::vector<double> iterations;
  qp_ns.reserve(recording.records.size());
  iterations.reserve(recording.records.size());

  long current_cycle = 0;
  std::int64_t cycle_sum = 0;
  const auto close_cycle = [&] {
    out.cycle_times.push_back(cycle_sum);
    out.cycle_ids.push_back(current_cycle);
    if (cycle_sum > options.budget_ns)
      ++out.cycles_over_budget;
    cycle_sum = 0;
  };

  for (const QpRecord& r : recording.records) {
    if (out.qps == 0 || r.cycle != current_cycle) {
      if (out.qps > 0)
        close_cycle();
      if (options.max_cycles >= 0 && out.cycles >= options.max_cycles)
        break;
      current_cycle = r.cycle;
      ++out.cycles;
    }
    const auto level = static_cast<std::size_t>(r.level);
    QpBackend& backend = backends.backend(level);
    QpProblem& work = workspaces[backends.slot(level)];
    const QpDims dims = r.problem.dims();
    work.resize(dims);
    work.H() = r.problem.H();
    work.g() = r.problem.g();
    work.C() = r.problem.C();
    work.lbC() = r.problem.lbC();
    work.ubC() = r.problem.ubC();
    work.lb() = r.problem.lb();
    work.ub() = r.problem.ub();
    solution.resize(dims);

    const ActiveSet* warm = nullptr;
    if (options.warm_start == ReplayWarmStart::previous_cycle && has_previous[level] != 0 &&
        previous[level].dims() == dims) {
      warm = &previous[level];
    }
    const std::int64_t start = now_ns(options.clock);
    const QpStatus status = backend.solve(work, solution, warm);
    const std::int64_t ns = now_ns(options.clock) - start;

    if (is_usable(status)) {
      previous[level].resize(solution.active.dims());
      previous[level] = solution.active;
      has_previous[level] = 1;
    } else {
      has_previous[level] = 0;
    }
    ++out.qps;
    cycle_sum += ns;
    qp_ns.push_back(static_cast<double>(ns));
    iterations.push_back(static_cast<double>(solution.iterations));
    ++out.status_counts[static_cast<std::size_t>(status)];
    if (r.status && *r.status != status)
      ++out.status_differs;
    if (is_usable(status)) {
      out.max_violation = std::max(out.max_violation, max_violation(work, solution.x()));
      const bool recorded_usable = r.x && (!r.status || is_usable(*r.status));
      if (recorded_usable) {
        ++out.compared;
        out.max_dx = std::max(out.max_dx, (solution.x() - *r.x).lpNorm<Eigen::Infinity>());
        out.max_objective_gap = std::max(
            out.max_objective_gap, std::abs(work.objective(solution.x()) - work.objective(*r.x)));
      }
    }
    if (observer)
      observer({&r, &solution, ns});
  }
  if (out.qps > 0 && (out.cycle_ids.empty() || out.cycle_ids.back() != current_cycle))
    close_cycle();

  out.qp_ns = distribution(std::move(qp_ns));
  out.iterations = distribution(std::move(iterations));
  std::vector<double> cycles(out.cycle_times.begin(), out.cycle_times.end());
  out.cycle_ns = distribution(std::move(cycles));
  return out;
}

std::string solution_json_line(const ReplayedQp& replayed, std::string_view solver) {
  const QpSolution& s = *replayed.solution;
  json x = json::array();
  for (Eigen::Index i = 0; i < s.x().size(); ++i)
    x.push_back(s.x()(i));  // finite by the QpStatus contract
  json line;
  line["cycle"] = replayed.record->cycle;
  line["level"] = replayed.record->level;
  line["solver"] = std::string(solver);
  line["x"] = std::move(x);
  line["status"] = std::string(to_string(s.status));
  line["iterations"] = s.iterations;
  line["solve_ns"] = replayed.solve_ns;
  return line.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string summary_json(const QpRecording& recording, const ReplayOptions& options,
                         const std::vector<BackendReplay>& results) {
  json doc;
  doc["file"] = recording.source;
  doc["records"] = recording.records.size();
  doc["cycles"] = recording.cycles;
  doc["max_n"] = recording.max_dims.variables;
  doc["max_m"] = recording.max_dims.rows;
  doc["warm_start"] =
      options.warm_start == ReplayWarmStart::previous_cycle ? "previous_cycle" : "none";
  doc["max_cycles"] = options.max_cycles;
  doc["clock"] = std::string(clock_name(options.clock));
  doc["budget_ns"] = options.budget_ns;
  json solvers = json::array();
  for (const BackendReplay& r : results) {
    json statuses = json::object();
    for (int s = 0; s < kStatusCount; ++s) {
      if (const long c = r.status_counts[static_cast<std::size_t>(s)]; c > 0)
        statuses[std::string(to_string(static_cast<QpStatus>(s)))] = c;
    }
    solvers.push_back({
        {"solver", r.solver},
        {"qps", r.qps},
        {"cycles", r.cycles},
        {"status", statuses},
        {"qp_ns", distribution_json(r.qp_ns)},
        {"cycle_ns", distribution_json(r.cycle_ns)},
        {"iterations", distribution_json(r.iterations)},
        {"cycles_over_budget", r.cycles_over_budget},
        {"budget_share_p99",
         r.budget_ns > 0 ? r.cycle_ns.p99 / static_cast<double>(r.budget_ns) : 0.0},
        {"agreement",
         {{"compared", r.compared},
          {"max_dx", r.max_dx},
          {"max_objective_gap", r.max_objective_gap},
          {"max_violation", r.max_violation},
          {"status_differs", r.status_differs}}},
    });
  }
  doc["solvers"] = std::move(solvers);
  return doc.dump(2);
}

void print_summary(std::ostream& out, const QpRecording& recording, const ReplayOptions& options,
                   const std::vector<BackendReplay>& results) {
  out << "replay of " << recording.source << ": " << recording.records.size() << " QPs in "
      << recording.cycles << " cycles (levels 0-" << recording.max_level
      << ", n <= " << recording.max_dims.variables << ", m <= " << recording.max_dims.rows
      << "), warm start: "
      << (options.warm_start == ReplayWarmStart::previous_cycle ? "previous cycle" : "none");
  if (options.max_cycles >= 0)
    out << ", first " << options.max_cycles << " cycles";
  out << ", clock: " << clock_name(options.clock);
  out << "\n\n";
  const std::ios::fmtflags flags = out.flags();
  const auto us = [&](double ns) -> std::ostream& {
    return out << std::setw(10) << std::fixed << std::setprecision(1) << ns / 1000.0;
  };

  out << "statuses (QPs)\n" << std::left << std::setw(14) << "solver" << std::right;
  for (int s = 1; s < kStatusCount; ++s)
    out << std::setw(18) << to_string(static_cast<QpStatus>(s));
  out << "\n";
  for (const BackendReplay& r : results) {
    out << std::left << std::setw(14) << r.solver << std::right;
    for (int s = 1; s < kStatusCount; ++s)
      out << std::setw(18) << r.status_counts[static_cast<std::size_t>(s)];
    out << "\n";
  }

  out << "\nper QP solve time (us)\n"
      << std::left << std::setw(14) << "solver" << std::right << std::setw(8) << "QPs"
      << std::setw(10) << "median" << std::setw(10) << "p90" << std::setw(10) << "p99"
      << std::setw(10) << "p99.9" << std::setw(10) << "max" << std::setw(10) << "iter med"
      << std::setw(10) << "iter max"
      << "\n";
  for (const BackendReplay& r : results) {
    out << std::left << std::setw(14) << r.solver << std::right << std::setw(8) << r.qps;
    us(r.qp_ns.median);
    us(r.qp_ns.p90);
    us(r.qp_ns.p99);
    us(r.qp_ns.p999);
    us(r.qp_ns.max);
    out << std::setw(10) << std::setprecision(0) << r.iterations.median << std::setw(10)
        << r.iterations.max << "\n";
  }

  out << "\nper cycle QP time (us), budget " << std::fixed << std::setprecision(1)
      << static_cast<double>(options.budget_ns) / 1000.0 << " us\n"
      << std::left << std::setw(14) << "solver" << std::right << std::setw(8) << "cycles"
      << std::setw(10) << "median" << std::setw(10) << "p90" << std::setw(10) << "p99"
      << std::setw(10) << "p99.9" << std::setw(10) << "max" << std::setw(12) << "p99/budget"
      << std::setw(8) << "over"
      << "\n";
  for (const BackendReplay& r : results) {
    out << std::left << std::setw(14) << r.solver << std::right << std::setw(8) << r.cycles;
    us(r.cycle_ns.median);
    us(r.cycle_ns.p90);
    us(r.cycle_ns.p99);
    us(r.cycle_ns.p999);
    us(r.cycle_ns.max);
    out << std::setw(11) << std::setprecision(2)
        << 100.0 * r.cycle_ns.p99 / static_cast<double>(std::max<std::int64_t>(r.budget_ns, 1))
        << "%" << std::setw(8) << r.cycles_over_budget << "\n";
  }

  out << "\nagreement with the recorded solution (QPs where both statuses are usable)\n"
      << std::left << std::setw(14) << "solver" << std::right << std::setw(10) << "compared"
      << std::setw(14) << "max |dx|" << std::setw(14) << "max |df|" << std::setw(14) << "max viol"
      << std::setw(16) << "status differs"
      << "\n";
  for (const BackendReplay& r : results) {
    out << std::left << std::setw(14) << r.solver << std::right << std::setw(10) << r.compared
        << std::scientific << std::setprecision(2) << std::setw(14) << r.max_dx << std::setw(14)
        << r.max_objective_gap << std::setw(14) << r.max_violation << std::setw(16)
        << r.status_differs << "\n";
  }
  out.flags(flags);
}

}  // namespace hitask::app
