// Copyright (c) hitask contributors. BSD-3-Clause.
#include "python_task.hpp"

#include <pybind11/eigen.h>

#include <limits>

#include "hitask/core/error.hpp"

namespace hitask::python {

const TaskContext& TaskContextView::get() const {
  if (context_ == nullptr)
    throw std::runtime_error("a TaskContext is valid only during the evaluate() it was given to");
  return *context_;
}

PythonTask::PythonTask(std::string name, int full_dimension, std::string type)
    : Task(std::move(name), full_dimension), type_(std::move(type)) {}

std::shared_ptr<py::error_already_set> PythonTask::take_error() {
  return std::exchange(error_, nullptr);
}

void PythonTask::keep_error(std::shared_ptr<py::error_already_set> error) {
  if (!error_)
    error_ = std::move(error);
}

void PythonTask::call_python(const std::shared_ptr<TaskContextView>& view,
                             Eigen::Ref<Eigen::VectorXd> sigma,
                             Eigen::Ref<Eigen::MatrixXd> jacobian) {
  const py::function override = py::get_override(static_cast<const Task*>(this), "evaluate");
  if (!override)
    throw py::type_error("task '" + name() + "': a hitask.Task subclass must define evaluate()");
  const py::tuple result = override(view);
  if (result.size() != 2)
    throw py::value_error("task '" + name() + "': evaluate() must return (sigma, jacobian)");
  const auto value = result[0].cast<Eigen::VectorXd>();
  const auto derivative = result[1].cast<Eigen::MatrixXd>();
  if (value.size() != sigma.size() || derivative.rows() != jacobian.rows() ||
      derivative.cols() != jacobian.cols()) {
    throw py::value_error(
        "task '" + name() + "': evaluate() returned sigma of size " + std::to_string(value.size()) +
        " and a " + std::to_string(derivative.rows()) + " x " + std::to_string(derivative.cols()) +
        " jacobian; expected " + std::to_string(sigma.size()) + " and " +
        std::to_string(jacobian.rows()) + " x " + std::to_string(jacobian.cols()));
  }
  sigma = value;
  jacobian = derivative;
}

void PythonTask::evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                          Eigen::Ref<Eigen::MatrixXd> jacobian) {
  py::gil_scoped_acquire gil;
  std::shared_ptr<TaskContextView> view;
  try {
    view = std::make_shared<TaskContextView>(context);
    call_python(view, sigma, jacobian);
    view->expire();
    return;
  } catch (py::error_already_set& e) {
    keep_error(std::make_shared<py::error_already_set>(std::move(e)));
  } catch (py::builtin_exception& e) {  // value_error, type_error, cast_error
    e.set_error();
    keep_error(std::make_shared<py::error_already_set>());
  } catch (const InvalidArgument& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
    keep_error(std::make_shared<py::error_already_set>());
  } catch (const std::exception& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
    keep_error(std::make_shared<py::error_already_set>());
  } catch (...) {
    PyErr_SetString(PyExc_RuntimeError, "unknown C++ exception in a Python task");
    keep_error(std::make_shared<py::error_already_set>());
  }
  if (view)
    view->expire();
  // Non-finite rows make the resolver fail this level and keep the levels above.
  sigma.setConstant(std::numeric_limits<double>::quiet_NaN());
  jacobian.setConstant(std::numeric_limits<double>::quiet_NaN());
}

}  // namespace hitask::python
