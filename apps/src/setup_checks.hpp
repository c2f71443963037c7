// Setup checks of a run that warn instead of failing: inputs that load and run, but ask for what
// the limits or the arm's reach will not give, so the run cannot do what the file seems to say.
#pragma once

#include <string>
#include <vector>

#include "hitask/robots/kdl_robot.hpp"
#include "hitask/tasks/task_stack.hpp"
#include "simulation_section.hpp"

namespace hitask::app {

/// An upper bound on the distance of the tool point from the base origin over all q: the sum of
/// the distances between consecutive frames of the chain (base, each body, tool), which revolute
/// joints leave unchanged. Infinity if the chain has a prismatic joint.
double reach_bound(const KdlRobot& robot);

/// Throws FileError at the field where a value in degrees (`limits.<name>_deg`) applies to a
/// prismatic joint, whose positions are lengths. Call it before build_task_stack, which would
/// compare the converted number with the joint's own limit and report that instead.
void refuse_degree_limits_on_prismatic_joints(const TaskStackFile& file, const KdlRobot& robot);

/// The same for simulation.start_pose_deg and for a joint_position task's target_deg, min_deg or
/// max_deg on a prismatic joint. `file.levels` and `stack.tasks` as for setup_warnings.
void refuse_degrees_on_prismatic_joints(const TaskStackFile& file, const TaskStack& stack,
                                        const KdlRobot& robot, const SimulationSpec& simulation);

/// Warnings, each "file:line:column: message", for
///  - what the robot's model loaded with but looks wrong (KdlRobot::load_warnings(), which name
///    the URDF file instead);
///  - a start pose (simulation.start_pose / start_pose_deg) outside stack.limits' position range;
///  - a joint_position task whose target or band lies outside a joint's position range;
///  - a cartesian_pose task whose position target or band lies farther from the base than
///    reach_bound(robot).
/// `file.levels` and `stack.tasks` must hold the same tasks in the same order, as
/// build_task_stack makes them.
std::vector<std::string> setup_warnings(const TaskStackFile& file, const TaskStack& stack,
                                        const KdlRobot& robot, const SimulationSpec& simulation);

}  // namespace hitask::app
