#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "hitask/solvers/registry.hpp"

namespace hitask::app {

void add_solvers_command(CLI::App& app) {
  CLI::App* cmd =
      app.add_subcommand("solvers", "List the QP backends and whether each is compiled in");
  cmd->callback([] {
    std::cout << std::left << std::setw(14) << "name" << std::setw(12) << "available"
              << "description\n";
    for (const BackendInfo& info : backends()) {
      std::cout << std::setw(14) << info.name << std::setw(12) << (info.available ? "yes" : "no")
                << info.description;
      if (!info.available)
        std::cout << " (build with -D" << info.cmake_option << "=ON)";
      std::cout << "\n";
    }
  });
}

}  // namespace hitask::app
