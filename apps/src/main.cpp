// hitask: hierarchical inequality task control for joint-impedance controlled robots.
#include <exception>
#include <iostream>
#include <string>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "hitask: hierarchical inequality task control for joint-impedance controlled robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("hitask ") + HITASK_VERSION);
  hitask::app::add_solvers_command(app);
  hitask::app::add_run_command(app);
  hitask::app::add_robot_command(app);
  hitask::app::add_replay_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "hitask: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
