// Copyright (c) hitask contributors. BSD-3-Clause.
// The Python-side resolver: a hitask::Resolver plus references to the Python objects it uses (the
// robot, every task, the backend), so that they live as long as it does whatever happens to the
// caller's names, and the exceptions its Python tasks raised during a cycle.
#pragma once

#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "hitask/core/resolver.hpp"

namespace hitask::python {

namespace py = pybind11;

class PyResolver {
 public:
  /// `stack`: one entry per priority level, in priority order; an entry is a Task (a level of
  /// one), a sequence of Tasks (named after them, joined by '+') or a (name, [Task, ...]) pair.
  /// `backend`: a QpBackend or a backend name. Throws ValueError on misuse.
  PyResolver(py::object robot, const Eigen::MatrixXd& stiffness, const py::sequence& stack,
             py::object backend, const ResolverOptions& options);

  /// One cycle into the resolver's own qd_v; raises the first exception a Python task raised
  /// (after the C++ resolve() has returned and the level was reported failed).
  const ResolverReport& resolve_into(const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const Eigen::Ref<const Eigen::VectorXd>& q_v,
                                     const Eigen::Ref<const Eigen::VectorXd>& qd_v_prev,
                                     Eigen::Ref<Eigen::VectorXd> qd_v);

  Resolver& resolver() { return *resolver_; }
  const Resolver& resolver() const { return *resolver_; }
  py::object robot() const { return robot_; }
  py::object backend() const { return backend_; }
  /// Per level, its tasks as the Python objects given.
  py::list levels() const;

 private:
  void raise_task_errors();

  py::object robot_;
  py::object backend_;
  std::vector<std::vector<py::object>> level_objects_;
  std::vector<Task*> python_tasks_;  // the tasks implemented in Python (may raise)
  std::unique_ptr<Resolver> resolver_;
};

}  // namespace hitask::python
