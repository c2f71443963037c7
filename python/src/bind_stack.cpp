// Copyright (c) hitask contributors. BSD-3-Clause.
// Task-stack files: the robot, K, limits, tasks and resolver options a file describes.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>
#include <string_view>
#include <vector>

#include "bindings.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/registry.hpp"
#include "hitask/tasks/task_stack.hpp"
#include "py_resolver.hpp"
#include "stack_robot.hpp"

namespace hitask::python {

namespace {

/// A loaded file: owns its tasks; Python task objects taken from it keep it alive.
struct LoadedStack {
  std::string path;
  TaskStack stack;
  py::object robot;  // KdlRobot with the file's limits
  ResolverOptions options;
};

std::unique_ptr<LoadedStack> load_stack(const std::string& path) {
  auto loaded = std::make_unique<LoadedStack>();
  loaded->path = path;
  const TaskStackFile file = read_task_stack_file(path);
  KdlRobot robot = load_stack_robot(file);
  std::vector<std::string_view> names;
  for (const BackendInfo& info : backends())
    names.push_back(info.name);
  loaded->stack = build_task_stack(file, robot, TaskRegistry::with_builtins(), names);
  robot.set_limits(loaded->stack.limits);
  loaded->robot = py::cast(std::move(robot));
  loaded->options = resolver_options(loaded->stack);
  return loaded;
}

// The stack's tasks as Python objects that keep `self` (the owner) alive.
py::list task_objects(const py::object& self, const std::vector<Task*>& tasks) {
  py::list out;
  for (Task* task : tasks)
    out.append(py::cast(task, py::return_value_policy::reference_internal, self));
  return out;
}

py::list level_entries(const py::object& self) {
  const auto& loaded = self.cast<const LoadedStack&>();
  py::list out;
  for (const TaskLevel& level : loaded.stack.levels)
    out.append(py::make_tuple(level.name, task_objects(self, level.tasks)));
  return out;
}

}  // namespace

void bind_stack(py::module_& m) {
  py::class_<LoadedStack>(m, "TaskStack")
      .def_readonly("path", &LoadedStack::path)
      .def_property_readonly("robot_name", [](const LoadedStack& s) { return s.stack.robot; })
      .def_readonly("robot", &LoadedStack::robot)
      .def_property_readonly("control_rate",
                             [](const LoadedStack& s) { return s.stack.control_rate; })
      .def_property_readonly("period", [](const LoadedStack& s) { return s.stack.period; })
      .def_property_readonly("stiffness", [](const LoadedStack& s) { return s.stack.stiffness; })
      .def_property_readonly("limits", [](const LoadedStack& s) { return s.stack.limits; })
      .def_property_readonly("backend", [](const LoadedStack& s) { return s.stack.backend; })
      .def_readonly("resolver_options", &LoadedStack::options)
      .def_property_readonly("tasks",
                             [](const py::object& self) {
                               std::vector<Task*> tasks;
                               for (const auto& t : self.cast<const LoadedStack&>().stack.tasks)
                                 tasks.push_back(t.get());
                               return task_objects(self, tasks);
                             })
      .def_property_readonly("levels", &level_entries, "[(name, [Task, ...]), ...]")
      .def(
          "make_resolver",
          [](const py::object& self, py::object backend) {
            const auto& loaded = self.cast<const LoadedStack&>();
            if (backend.is_none())
              backend = py::str(loaded.stack.backend);
            return PyResolver(loaded.robot, loaded.stack.stiffness, level_entries(self),
                              std::move(backend), loaded.options);
          },
          py::arg("backend") = py::none(),
          "A Resolver on the file's robot, K, levels and options (backend: the file's)");

  m.def("load_stack", &load_stack, py::arg("path"),
        "Reads a task-stack file (docs/task-stack.md); raises ValueError with file:line:column");
}

}  // namespace hitask::python
