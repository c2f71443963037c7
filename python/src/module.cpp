// Copyright (c) hitask contributors. BSD-3-Clause.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "hitask/core/error.hpp"

PYBIND11_MODULE(hitask, m) {
  namespace py = pybind11;
  m.doc() = "Hierarchical inequality task control of joint-impedance robots (docs/python.md)";
  m.attr("__version__") = HITASK_VERSION;

  // FileError derives from InvalidArgument, so file:line:column messages arrive unchanged.
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error)
        std::rethrow_exception(error);
    } catch (const hitask::InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const hitask::NotAvailable& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  hitask::python::bind_qp(m);
  hitask::python::bind_robots(m);
  hitask::python::bind_tasks(m);
  hitask::python::bind_resolver(m);
  hitask::python::bind_stack(m);
  hitask::python::bind_scenario(m);
  hitask::python::bind_replay(m);
}
