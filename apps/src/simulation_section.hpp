// The `simulation:` section of a task-stack file: start pose, duration, the simulator's settings
// and the environment (field reference: docs/task-stack.md, "simulation").
#pragma once

#include <Eigen/Core>
#include <string>

#include "hitask/robots/environment.hpp"
#include "hitask/robots/simulator.hpp"

namespace hitask::app {

struct SimulationSpec {
  double duration = 10.0;      ///< s
  Eigen::VectorXd start_pose;  ///< rad, size n
  SimulatorOptions simulator;
  Environment environment;
};

/// Reads the section from the file at `path` for an n-joint robot. Throws FileError
/// ("file:line:column: simulation.<field>: expected ..."); a missing section is an error too,
/// since a run needs a start pose.
SimulationSpec read_simulation_section(const std::string& path, int dof);

}  // namespace hitask::app
