// Copyright (c) hitask contributors. BSD-3-Clause.
// The parts of the `hitask` Python module, each registered by one function (module.cpp calls
// them in dependency order: a type is registered before the signatures that use it).
#pragma once

#include <pybind11/pybind11.h>

namespace hitask::python {

namespace py = pybind11;

void bind_qp(py::module_& m);        // QpDims, QpProblem, QpOptions, QpSolution, backends
void bind_robots(py::module_& m);    // JointLimits, RobotModel, KdlRobot, load_robot
void bind_tasks(py::module_& m);     // TaskContext, Task (Python-subclassable), built-in tasks
void bind_resolver(py::module_& m);  // ResolverOptions, reports, Resolver
void bind_stack(py::module_& m);     // load_stack
void bind_scenario(py::module_& m);  // run_scenario
void bind_replay(py::module_& m);    // QP recordings and their replay

}  // namespace hitask::python
