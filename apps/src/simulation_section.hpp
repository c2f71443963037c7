// The `simulation:` section of a task-stack file: start pose, duration, the simulator's settings
// and the environment (field reference: docs/task-stack.md, "simulation").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hitask/robots/environment.hpp"
#include "hitask/robots/simulator.hpp"
#include "hitask/tasks/parameters.hpp"

namespace hitask::app {

struct SimulationSpec {
  double duration = 10.0;      ///< s
  SourceLocation duration_at;  ///< where `duration` was written; the section's key if omitted
  Eigen::VectorXd start_pose;  ///< rad, size n
  /// Where each entry of the start pose was written, and whether it was in degrees
  /// (start_pose_deg), so that messages can show the value as the file gave it.
  std::vector<SourceLocation> start_pose_at;
  bool start_pose_degrees = false;
  SimulatorOptions simulator;
  Environment environment;
};

/// Reads the section from the file at `path` for an n-joint robot. Throws FileError
/// ("file:line:column: simulation.<field>: expected ..."); a missing section is an error too,
/// since a run needs a start pose.
SimulationSpec read_simulation_section(const std::string& path, int dof);
/// The same for `robot`: its dof, and its frames for the planes', boxes' and pushes' `frame:`
/// (default: the tool frame; an unknown frame is an error at the field listing the frames).
SimulationSpec read_simulation_section(const std::string& path, const RobotModel& robot);

}  // namespace hitask::app
