// Each subcommand of the `hitask` tool registers itself on the top-level app.
#pragma once

#include <CLI/CLI.hpp>

namespace hitask::app {

/// `hitask solvers`: lists every QP backend and whether it was compiled in.
void add_solvers_command(CLI::App& app);

}  // namespace hitask::app
