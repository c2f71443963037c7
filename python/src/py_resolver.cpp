// Copyright (c) hitask contributors. BSD-3-Clause.
#include "py_resolver.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "hitask/core/error.hpp"
#include "hitask/solvers/registry.hpp"
#include "python_task.hpp"

namespace hitask::python {

namespace {

std::vector<py::object> level_tasks(const py::handle& entry, std::string& name) {
  std::vector<py::object> tasks;
  const auto append = [&](const py::handle& item) {
    if (!py::isinstance<Task>(item))
      throw InvalidArgument("Resolver: a level holds hitask.Task objects, got " +
                            std::string(py::str(py::type::handle_of(item))));
    tasks.push_back(py::reinterpret_borrow<py::object>(item));
  };
  if (py::isinstance<Task>(entry)) {
    append(entry);
  } else if (py::isinstance<py::tuple>(entry) && py::len(entry) == 2 &&
             py::isinstance<py::str>(entry[py::int_(0)])) {
    name = entry[py::int_(0)].cast<std::string>();
    for (const py::handle item : entry[py::int_(1)])
      append(item);
  } else if (py::isinstance<py::sequence>(entry) && !py::isinstance<py::str>(entry)) {
    for (const py::handle item : entry)
      append(item);
  } else {
    throw InvalidArgument("Resolver: a stack entry is a Task, a list of Tasks or (name, [Task])");
  }
  if (tasks.empty())
    throw InvalidArgument("Resolver: a level needs at least one task");
  return tasks;
}

}  // namespace

PyResolver::PyResolver(py::object robot, const Eigen::MatrixXd& stiffness,
                       const py::sequence& stack, py::object backend,
                       const ResolverOptions& options)
    : robot_(std::move(robot)) {
  if (py::isinstance<py::str>(backend))
    backend = py::cast(make_backend(backend.cast<std::string>()));
  backend_ = std::move(backend);
  std::vector<TaskLevel> levels;
  for (const py::handle entry : stack) {
    TaskLevel level;
    std::vector<py::object> objects = level_tasks(entry, level.name);
    for (const py::object& object : objects) {
      Task* task = object.cast<Task*>();
      level.tasks.push_back(task);
      if (dynamic_cast<PythonTask*>(task) != nullptr)
        python_tasks_.push_back(task);
    }
    if (level.name.empty()) {
      for (const Task* task : level.tasks)
        level.name += (level.name.empty() ? "" : "+") + task->name();
    }
    levels.push_back(std::move(level));
    level_objects_.push_back(std::move(objects));
  }
  const RobotModel& model = robot_.cast<const RobotModel&>();
  QpBackend& qp = backend_.cast<QpBackend&>();
  resolver_ = std::make_unique<Resolver>(model, stiffness, std::move(levels), qp, options);
}

const ResolverReport& PyResolver::resolve_into(const Eigen::Ref<const Eigen::VectorXd>& q,
                                               const Eigen::Ref<const Eigen::VectorXd>& q_v,
                                               const Eigen::Ref<const Eigen::VectorXd>& qd_v_prev,
                                               Eigen::Ref<Eigen::VectorXd> qd_v) {
  const int n = resolver_->dof();
  if (q.size() != n || q_v.size() != n || qd_v_prev.size() != n || qd_v.size() != n) {
    throw InvalidArgument("resolve: q, q_v, qd_v_prev and qd_v need " + std::to_string(n) +
                          " entries each");
  }
  {
    // Python tasks take the GIL back inside; other threads may run meanwhile.
    py::gil_scoped_release release;
    resolver_->resolve(q, q_v, qd_v_prev, qd_v);
  }
  raise_task_errors();
  return resolver_->report();
}

void PyResolver::raise_task_errors() {
  std::shared_ptr<py::error_already_set> first;
  for (Task* task : python_tasks_) {
    auto error = static_cast<PythonTask*>(task)->take_error();
    if (error && !first)
      first = std::move(error);
  }
  if (first)
    throw py::error_already_set(*first);
}

py::list PyResolver::levels() const {
  py::list out;
  for (int i = 0; i < resolver_->level_count(); ++i) {
    py::list tasks;
    for (const py::object& task : level_objects_[static_cast<std::size_t>(i)])
      tasks.append(task);
    out.append(py::make_tuple(resolver_->level(i).name, tasks));
  }
  return out;
}

}  // namespace hitask::python
