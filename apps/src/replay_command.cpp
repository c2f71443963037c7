#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_options.hpp"
#include "commands.hpp"
#include "experiment.hpp"
#include "explain.hpp"
#include "hitask/core/error.hpp"
#include "hitask/solvers/registry.hpp"
#include "qp_replay.hpp"

namespace hitask::app {

void add_replay_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Re-solve every QP of a recording (hitask run --record-qps) with one or more backends; "
      "report latency, iterations, statuses and agreement with the recorded solutions");
  struct Args {
    std::string file;
    std::vector<std::string> solvers;
    std::string write_solutions;
    std::string cycle_times;
    bool json = false;
    std::string warm_start = "previous_cycle";
    std::optional<long> max_cycles;
    std::optional<double> budget_us;
    std::string clock = "wall";
    std::optional<long> explain;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("FILE", args->file, "QP recording, JSON Lines (docs/qp-recording.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--solver", args->solvers,
                  "Backend to replay with (repeatable); default: every available backend. All "
                  "names are checked before the first replay");
  CLI::Option* write_solutions = cmd->add_option(
      "--write-solutions", args->write_solutions,
      "Write one JSON line per replayed QP: cycle, level, solver, x, status, iterations, "
      "solve_ns (opened before the first replay)");
  CLI::Option* cycle_times =
      cmd->add_option("--cycle-times", args->cycle_times,
                      "Write 'solver cycle ns' per replayed cycle (tab-separated) to FILE "
                      "(opened before the first replay)");
  cmd->add_flag("--json", args->json, "Print the summary as JSON instead of tables");
  cmd->add_option("--warm-start", args->warm_start,
                  "previous_cycle: each level from its own active set of the previous cycle "
                  "(the resolver's rule); none: cold starts")
      ->check(CLI::IsMember({"previous_cycle", "none"}))
      ->capture_default_str();
  CLI::Option* max_cycles =
      cmd->add_option("--max-cycles", args->max_cycles,
                      "Replay only the first N cycles of the file, N >= 0 (default: all)");
  CLI::Option* budget_us =
      cmd->add_option("--budget-us", args->budget_us,
                      "Time budget per cycle for the over-budget count, us, a finite number > 0 "
                      "and <= 1e12 (default: 2000)");
  cmd->add_option("--clock", args->clock,
                  "wall: steady clock (what a control loop sees); thread_cpu: CPU time of the "
                  "replaying thread (for shared machines)")
      ->check(CLI::IsMember({"wall", "thread_cpu"}))
      ->capture_default_str();
  CLI::Option* explain = cmd->add_option(
      "--explain", args->explain,
      "Print why each unmet task of recorded cycle CYCLE (>= 0) misses its rate and what "
      "removing each cause recovers (re-solved with the first --solver, default active_set); "
      "no replay");
  cmd->callback([args, write_solutions, cycle_times, max_cycles, budget_us, explain] {
    // Every check and every output file before the first replay, which can take minutes (Ipopt).
    ReplayOptions options;
    options.warm_start =
        args->warm_start == "none" ? ReplayWarmStart::none : ReplayWarmStart::previous_cycle;
    options.max_cycles = checked_option(*max_cycles, args->max_cycles, ">= 0", [](long v) {
                           return v >= 0;
                         }).value_or(-1);
    options.clock = args->clock == "thread_cpu" ? ReplayClock::thread_cpu : ReplayClock::wall;
    // The upper bound keeps the budget in ns within an int64.
    const double budget =
        checked_option(*budget_us, args->budget_us, "> 0 and <= 1e12", [](double v) {
          return v > 0 && v <= 1e12;
        }).value_or(2000.0);
    options.budget_ns = static_cast<std::int64_t>(budget * 1000.0);
    std::vector<std::string> solvers = args->solvers;
    for (const std::string& solver : solvers)
      check_backend_choice("--solver", solver);
    const std::optional<long> explain_cycle_number =
        checked_option(*explain, args->explain, ">= 0", [](long v) { return v >= 0; });
    if (explain_cycle_number) {
      const QpRecording recording = read_qp_recording(args->file);
      const std::string solver = solvers.empty() ? "active_set" : solvers.front();
      std::cout << explain_text(explain_cycle(recording, *explain_cycle_number, solver),
                                *explain_cycle_number, recording);
      return;
    }
    if (solvers.empty()) {
      for (const BackendInfo& info : backends()) {
        if (info.available)
          solvers.emplace_back(info.name);
      }
    }

    const QpRecording recording = read_qp_recording(args->file);
    std::ofstream solutions;
    if (write_solutions->count() > 0) {
      solutions.open(args->write_solutions);
      if (!solutions)
        throw InvalidArgument("--write-solutions: cannot write '" + args->write_solutions + "'");
    }
    std::ofstream times;
    if (cycle_times->count() > 0) {
      times.open(args->cycle_times);
      if (!times)
        throw InvalidArgument("--cycle-times: cannot write '" + args->cycle_times + "'");
    }

    std::vector<BackendReplay> results;
    for (const std::string& solver : solvers) {
      if (!args->json)
        std::cerr << "replaying with " << solver << " ...\n";
      std::function<void(const ReplayedQp&)> observer;
      if (solutions.is_open()) {
        observer = [&](const ReplayedQp& q) { solutions << solution_json_line(q, solver) << "\n"; };
      }
      results.push_back(replay_backend(recording, solver, options, observer));
    }
    if (solutions.is_open()) {
      solutions.close();
      if (!solutions)
        throw InvalidArgument("--write-solutions: writing '" + args->write_solutions + "' failed");
    }
    if (times.is_open()) {
      times << "solver\tcycle\tns\n";
      for (const BackendReplay& r : results) {
        for (std::size_t k = 0; k < r.cycle_times.size(); ++k)
          times << r.solver << "\t" << r.cycle_ids[k] << "\t" << r.cycle_times[k] << "\n";
      }
      times.close();
      if (!times)
        throw InvalidArgument("--cycle-times: writing '" + args->cycle_times + "' failed");
    }
    if (args->json) {
      std::cout << summary_json(recording, options, results) << "\n";
    } else {
      print_summary(std::cout, recording, options, results);
    }
  });
}

}  // namespace hitask::app
