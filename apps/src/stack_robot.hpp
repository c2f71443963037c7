// The robot model a task-stack file names: built-in or URDF, with its base, tip and frames.
#pragma once

#include "hitask/robots/kdl_robot.hpp"
#include "hitask/tasks/task_stack.hpp"

namespace hitask {

/// Loads `file.robot` with the file's `robot.base`, `robot.tip` and `robot.frames`. Throws
/// FileError at the field a problem comes from (an unknown link names the field that names it).
KdlRobot load_stack_robot(const TaskStackFile& file);

}  // namespace hitask
