// Each subcommand of the `hitask` tool registers itself on the top-level app.
#pragma once

#include <CLI/CLI.hpp>

namespace hitask::app {

/// `hitask solvers`: lists every QP backend and whether it was compiled in.
void add_solvers_command(CLI::App& app);

/// `hitask run STACK.yaml`: simulates a scenario and writes its time series and plots.
void add_run_command(CLI::App& app);

/// `hitask robot info|fk`: joints and limits, and forward kinematics, of a built-in or URDF robot.
void add_robot_command(CLI::App& app);

/// `hitask replay FILE`: re-solves a QP recording with each backend and reports latency.
void add_replay_command(CLI::App& app);

}  // namespace hitask::app
