// Copyright (c) hitask contributors. BSD-3-Clause.
// A task type written in Python: a subclass of hitask.Task whose evaluate(context) returns
// (sigma, jacobian). The resolver calls it inside its noexcept resolve(), so evaluate() takes the
// GIL, never lets an exception out, and on any error keeps the exception for the Python-side
// resolve() to raise and writes NaN rows, which fails this task's level. Not real-time safe.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "hitask/core/task.hpp"

namespace hitask::python {

namespace py = pybind11;

/// What a Python evaluate() sees of the cycle: valid only during that call (afterwards every
/// property raises), since it points into the resolver's workspace.
class TaskContextView {
 public:
  explicit TaskContextView(const TaskContext& context) : context_(&context) {}
  void expire() { context_ = nullptr; }
  /// Raises RuntimeError once expired.
  const TaskContext& get() const;

 private:
  const TaskContext* context_;
};

class PythonTask : public Task {
 public:
  PythonTask(std::string name, int full_dimension, std::string type);

  std::string_view type() const override { return type_; }

  /// The first exception raised since the last call, or null; clears it.
  std::shared_ptr<py::error_already_set> take_error();

 protected:
  void evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override;

 private:
  // Calls the Python override and copies its result; throws on any error.
  void call_python(const std::shared_ptr<TaskContextView>& view, Eigen::Ref<Eigen::VectorXd> sigma,
                   Eigen::Ref<Eigen::MatrixXd> jacobian);
  void keep_error(std::shared_ptr<py::error_already_set> error);

  std::string type_;
  std::shared_ptr<py::error_already_set> error_;
};

}  // namespace hitask::python
