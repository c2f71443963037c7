// QP replay: re-solves every QP of a recording (read by qp_recording.hpp) in order with a
// backend, warm-starting each level from its own active set of the previous cycle
// the way the resolver does. Reports latency, iterations, statuses and agreement with the
// recorded solution. Reading allocates and throws; it is for analysis, never a real-time loop.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/qp_options.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"
#include "hitask/core/qp_status.hpp"
#include "qp_recording.hpp"

namespace hitask::app {

/// Where each replayed solve takes its warm start from.
enum class ReplayWarmStart {
  /// This level's active set of the last cycle in which this backend solved it with a usable
  /// status, if the level's dims are unchanged; else cold (the resolver's previous_cycle mode).
  previous_cycle,
  /// Cold start every solve.
  none,
};

/// The clock around each solve.
enum class ReplayClock {
  wall,        ///< std::chrono::steady_clock: what a control loop sees, preemption included
  thread_cpu,  ///< CLOCK_THREAD_CPUTIME_ID: CPU time of the replaying thread only (shared
               ///< machines); each reading costs a system call, about 0.1-0.5 us
};

struct ReplayOptions {
  ReplayWarmStart warm_start = ReplayWarmStart::previous_cycle;
  ReplayClock clock = ReplayClock::wall;
  /// Replay only the records of the first `max_cycles` cycles of the file (< 0: all).
  long max_cycles = -1;
  /// Options given to the backend's setup().
  QpOptions qp;
  /// Budget per cycle for the over-budget count, ns. Default 2 ms (500 Hz).
  std::int64_t budget_ns = 2'000'000;
};

/// Order statistics of a sample (nearest rank: the p-quantile is the ceil(p N)-th smallest).
struct Distribution {
  long count = 0;
  double mean = 0.0;
  double median = 0.0;
  double p90 = 0.0;
  double p99 = 0.0;
  double p999 = 0.0;
  double max = 0.0;
};

/// Summarizes `values` (taken by value: it is sorted).
Distribution distribution(std::vector<double> values);

/// The result of replaying a recording with one backend.
struct BackendReplay {
  std::string solver;
  long qps = 0;
  long cycles = 0;
  std::array<long, kStatusCount> status_counts{};
  Distribution qp_ns;       ///< per QP solve time
  Distribution cycle_ns;    ///< per cycle: the sum of that cycle's QP solve times
  Distribution iterations;  ///< per QP
  std::int64_t budget_ns = 0;
  long cycles_over_budget = 0;
  /// Agreement with the recorded solution over the QPs where both statuses are usable
  /// (recorded status absent counts as usable if "x" is present).
  long compared = 0;
  double max_dx = 0.0;                    ///< max |x - x_recorded| (infinity norm)
  double max_objective_gap = 0.0;         ///< max |f(x) - f(x_recorded)|
  double max_violation = 0.0;             ///< max row/bound violation of x over usable replays
  long status_differs = 0;                ///< QPs whose status differs from the recorded one
  std::vector<std::int64_t> cycle_times;  ///< per replayed cycle, in order (ns)
  std::vector<long> cycle_ids;            ///< the recorded cycle number of each entry above
};

/// The solution of one replayed QP, handed to the observer of replay_backend.
struct ReplayedQp {
  const QpRecord* record = nullptr;
  const QpSolution* solution = nullptr;
  std::int64_t solve_ns = 0;
};

/// Re-solves every record (up to options.max_cycles) with the named backend, in file order.
/// Throws InvalidArgument/NotAvailable for a bad backend name (registry.hpp make_backend).
/// `observer`, if given, sees every solution (outside the timed region).
BackendReplay replay_backend(const QpRecording& recording, std::string_view backend,
                             const ReplayOptions& options = {},
                             const std::function<void(const ReplayedQp&)>& observer = {});

/// Largest violation of lbC <= C x <= ubC and lb <= x <= ub (0 if feasible).
double max_violation(const QpProblem& problem, const Eigen::Ref<const Eigen::VectorXd>& x);

/// The JSON of a replayed solution, one line: cycle, level, solver, x, status, iterations,
/// solve_ns (no trailing newline).
std::string solution_json_line(const ReplayedQp& replayed, std::string_view solver);

/// The summary of one or more backend replays as a JSON document (pretty-printed).
std::string summary_json(const QpRecording& recording, const ReplayOptions& options,
                         const std::vector<BackendReplay>& results);

/// The human-readable summary tables.
void print_summary(std::ostream& out, const QpRecording& recording, const ReplayOptions& options,
                   const std::vector<BackendReplay>& results);

}  // namespace hitask::app
