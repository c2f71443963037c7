// Copyright (c) hitask contributors. BSD-3-Clause.
// Tasks: the base class (subclassable in Python), the four built-in types and the per-cycle
// context a Python task reads.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>

#include "bindings.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "python_task.hpp"

namespace hitask::python {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

void bind_context(py::module_& m) {
  // Every property copies (the context lives in the resolver's workspace for one call only).
  using View = TaskContextView;
  py::class_<View, std::shared_ptr<View>>(m, "TaskContext")
      .def_property_readonly("q", [](const View& v) { return VectorXd(v.get().q); })
      .def_property_readonly("q_v", [](const View& v) { return VectorXd(v.get().q_v); })
      .def_property_readonly("tool_position",
                             [](const View& v) { return VectorXd(v.get().tool.position); })
      .def_property_readonly("tool_rotation",
                             [](const View& v) { return MatrixXd(v.get().tool.rotation); })
      .def_property_readonly("tool_v_position",
                             [](const View& v) { return VectorXd(v.get().tool_v.position); })
      .def_property_readonly("tool_v_rotation",
                             [](const View& v) { return MatrixXd(v.get().tool_v.rotation); })
      .def_property_readonly("jacobian", [](const View& v) { return MatrixXd(v.get().jacobian); })
      .def_property_readonly("jacobian_v",
                             [](const View& v) { return MatrixXd(v.get().jacobian_v); })
      .def_property_readonly("stiffness", [](const View& v) { return MatrixXd(v.get().stiffness); })
      .def_property_readonly("wrench",
                             [](const View& v) { return VectorXd(v.get().wrench.wrench()); })
      .def_property_readonly("wrench_map",
                             [](const View& v) { return MatrixXd(v.get().wrench.map()); })
      .def_property_readonly("period", [](const View& v) { return v.get().period; });
}

void bind_task_base(py::module_& m) {
  py::class_<Task, PythonTask>(m, "Task")
      .def(py::init<std::string, int, std::string>(), py::arg("name"), py::arg("full_dimension"),
           py::arg("type") = "python",
           "Base of a task type written in Python: override evaluate(context) -> (sigma, jacobian)")
      .def_property_readonly("name", &Task::name)
      .def_property_readonly("type", [](const Task& t) { return std::string(t.type()); })
      .def_property_readonly("full_dimension", &Task::full_dimension)
      .def_property_readonly("rows", &Task::rows)
      .def_property_readonly("dof", &Task::dof)
      .def("prepare", &Task::prepare, py::arg("dof"))
      .def_property("subspace", &Task::subspace, &Task::set_subspace)
      .def("set_subspace", &Task::set_subspace, py::arg("S"))
      .def("set_bounds", &Task::set_bounds, py::arg("sigma_min"), py::arg("sigma_max"))
      .def("set_target", &Task::set_target, py::arg("target"))
      .def("set_gain", py::overload_cast<double>(&Task::set_gain), py::arg("gain"))
      .def("set_gain", py::overload_cast<const Eigen::Ref<const VectorXd>&>(&Task::set_gain),
           py::arg("gain"))
      .def_property_readonly("sigma_min", &Task::sigma_min)
      .def_property_readonly("sigma_max", &Task::sigma_max)
      .def_property_readonly("gain", &Task::gain)
      .def("__repr__", [](const Task& t) {
        return "<hitask task '" + t.name() + "' (" + std::string(t.type()) + "), " +
               std::to_string(t.rows()) + " rows>";
      });
}

void bind_builtin_tasks(py::module_& m) {
  py::class_<CartesianPoseTask, Task>(m, "CartesianPoseTask")
      .def(py::init<std::string>(), py::arg("name"))
      .def("set_reference_orientation", &CartesianPoseTask::set_reference_orientation,
           py::arg("R_ref"))
      .def("use_initial_orientation", &CartesianPoseTask::use_initial_orientation)
      .def_property_readonly("reference_is_initial", &CartesianPoseTask::reference_is_initial)
      .def_property_readonly("reference_orientation", &CartesianPoseTask::reference_orientation);
  py::class_<JointPositionTask, Task>(m, "JointPositionTask")
      .def(py::init<std::string, int>(), py::arg("name"), py::arg("dof"));
  py::class_<WrenchTask, Task>(m, "WrenchTask").def(py::init<std::string>(), py::arg("name"));
  py::class_<JointTorqueTask, Task>(m, "JointTorqueTask")
      .def(py::init<std::string, int>(), py::arg("name"), py::arg("dof"));
}

}  // namespace

void bind_tasks(py::module_& m) {
  bind_context(m);
  bind_task_base(m);
  bind_builtin_tasks(m);
}

}  // namespace hitask::python
