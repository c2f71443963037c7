#include <iostream>

#include "commands.hpp"
#include "experiment.hpp"
#include "progress.hpp"
#include "run_report.hpp"

namespace hitask::app {

void add_run_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run a task-stack scenario on the simulated impedance-controlled robot; print a "
      "summary and write the CSV time series and plots");
  struct Args {
    std::string stack;
    std::string solver;
    double rho = -1;
    double duration = -1;
    std::string out = "out";
    std::string record_qps;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("STACK", args->stack, "Task-stack YAML file with a simulation: section")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--solver", args->solver,
                  "QP backend (see `hitask solvers`); default: the file's");
  cmd->add_option("--rho", args->rho, "Regularization rho >= 0; default: the file's")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--duration", args->duration, "Simulated seconds; default: the file's")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", args->out, "Output directory for run.csv, fig4.png, positions.png")
      ->capture_default_str();
  cmd->add_option(
      "--record-qps", args->record_qps,
      "Write every level QP of every cycle to FILE as JSON Lines (docs/qp-recording.md)");
  cmd->callback([args] {
    RunOverrides overrides;
    if (!args->solver.empty())
      overrides.solver = args->solver;
    if (args->rho >= 0)
      overrides.rho = args->rho;
    if (args->duration > 0)
      overrides.duration = args->duration;
    if (!args->record_qps.empty())
      overrides.record_qps = args->record_qps;
    Progress bar(1.0);
    const RunLog log = run_experiment(args->stack, overrides, [&](double done, double total) {
      bar.update(total > 0 ? done / total : 1.0);
    });
    bar.finish();
    std::cout << summary_table(log);
    write_run_outputs(log, args->out);
    std::cout << "\nwrote " << args->out << "/run.csv, " << args->out << "/fig4.png, " << args->out
              << "/positions.png\n";
  });
}

}  // namespace hitask::app
