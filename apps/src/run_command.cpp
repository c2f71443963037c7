#include <iostream>

#include "cli_options.hpp"
#include "commands.hpp"
#include "experiment.hpp"
#include "progress.hpp"
#include "run_report.hpp"
#include "view_page.hpp"

namespace hitask::app {

void add_run_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run a task-stack scenario on the simulated impedance-controlled robot; print a "
      "summary and write the CSV time series and plots");
  struct Args {
    std::string stack;
    std::string solver;
    std::optional<double> rho;
    std::optional<double> duration;
    std::string out = "out";
    std::string record_qps;
    bool no_diagnosis = false;
    bool no_view = false;
    bool keep_plot_scripts = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("STACK", args->stack, "Task-stack YAML file with a simulation: section")
      ->required()
      ->check(CLI::ExistingFile);
  CLI::Option* solver = cmd->add_option("--solver", args->solver,
                                        "QP backend (see `hitask solvers`); default: the file's");
  CLI::Option* rho = cmd->add_option(
      "--rho", args->rho, "Regularization rho, a finite number >= 0; default: the file's");
  CLI::Option* duration =
      cmd->add_option("--duration", args->duration,
                      "Simulated seconds, finite and at least one control period (1 / "
                      "control_rate); default: the file's");
  cmd->add_option("--out", args->out,
                  "Output directory for run.csv, summary.json, fig4.png, positions.png, view.html")
      ->capture_default_str();
  CLI::Option* record = cmd->add_option(
      "--record-qps", args->record_qps,
      "Write every level QP of every cycle to FILE as JSON Lines (docs/qp-recording.md)");
  cmd->add_flag("--no-diagnosis", args->no_diagnosis,
                "Skip the conflict attribution (why a task is not met: printed, in run.csv and "
                "summary.json); it is part of each cycle's measured latency");
  cmd->add_flag("--no-view", args->no_view,
                "Do not write view.html (the run in 3D with plots, one self-contained page)");
  cmd->add_flag("--keep-plot-scripts", args->keep_plot_scripts,
                "Keep the gnuplot scripts and their logs beside the plots (fig4.png.gp, "
                "fig4.png.gp.log, ...), e.g. to restyle a figure");
  cmd->callback([args, solver, rho, duration, record] {
    RunOverrides overrides;
    // An option given as "" is an error, not "not given": count() tells them apart.
    if (solver->count() > 0)
      overrides.solver = args->solver;
    overrides.rho = checked_option(*rho, args->rho, ">= 0", [](double v) { return v >= 0; });
    overrides.duration =
        checked_option(*duration, args->duration, "> 0 s", [](double v) { return v > 0; });
    if (record->count() > 0)
      overrides.record_qps = args->record_qps;
    overrides.diagnose = !args->no_diagnosis;
    overrides.output_directory = args->out;
    Progress bar(1.0);
    const RunLog log = run_experiment(
        args->stack, overrides,
        [&](double done, double total) { bar.update(total > 0 ? done / total : 1.0); },
        [](const std::string& warning) { std::cerr << "hitask: warning: " << warning << "\n"; });
    bar.finish();
    std::cout << summary_table(log);
    write_run_outputs(log, args->out, args->keep_plot_scripts);
    std::string view;
    if (!args->no_view && view_available()) {
      view = args->out + "/view.html";
      write_view_page(log, view);
    } else if (!args->no_view) {
      std::cerr << "hitask: note: view.html not written: this build has no three.js "
                   "(HITASK_WITH_VIEW, docs/view.md)\n";
    }
    std::cout << "\nwrote " << args->out << "/run.csv, " << args->out << "/summary.json, "
              << args->out << "/fig4.png, " << args->out << "/positions.png"
              << (view.empty() ? "" : ", " + view) << "\n";
  });
}

}  // namespace hitask::app
