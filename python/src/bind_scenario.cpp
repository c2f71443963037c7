// Copyright (c) hitask contributors. BSD-3-Clause.
// Simulated runs of a scenario file, as `hitask run` does them.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <optional>
#include <string>

#include "bindings.hpp"
#include "experiment.hpp"
#include "run_report.hpp"

namespace hitask::python {

namespace {

using app::RunLog;

py::array_t<double> column_array(const RunLog& log, const std::string& name) {
  const auto c = static_cast<std::size_t>(log.column(name));
  py::array_t<double> out(static_cast<py::ssize_t>(log.rows.size()));
  auto view = out.mutable_unchecked<1>();
  for (std::size_t r = 0; r < log.rows.size(); ++r)
    view(static_cast<py::ssize_t>(r)) = log.rows[r][c];
  return out;
}

py::array_t<double> table_array(const RunLog& log) {
  const auto cols = static_cast<py::ssize_t>(log.columns.size());
  py::array_t<double> out({static_cast<py::ssize_t>(log.rows.size()), cols});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t r = 0; r < log.rows.size(); ++r) {
    for (py::ssize_t c = 0; c < cols; ++c)
      view(static_cast<py::ssize_t>(r), c) = log.rows[r][static_cast<std::size_t>(c)];
  }
  return out;
}

template <class T>
py::array_t<T> vector_array(const std::vector<T>& values) {
  return py::array_t<T>(static_cast<py::ssize_t>(values.size()), values.data());
}

RunLog run_scenario(const std::string& path, std::optional<std::string> solver,
                    std::optional<double> duration, std::optional<double> rho,
                    std::optional<std::string> record_qps) {
  app::RunOverrides overrides;
  overrides.solver = std::move(solver);
  overrides.duration = duration;
  overrides.rho = rho;
  overrides.record_qps = std::move(record_qps);
  py::gil_scoped_release release;
  return app::run_experiment(path, overrides);
}

}  // namespace

void bind_scenario(py::module_& m) {
  py::class_<RunLog>(m, "ScenarioResult")
      .def_readonly("stack_path", &RunLog::stack_path)
      .def_readonly("robot", &RunLog::robot)
      .def_readonly("solver", &RunLog::solver)
      .def_readonly("rho", &RunLog::rho)
      .def_readonly("period", &RunLog::period)
      .def_readonly("dof", &RunLog::dof)
      .def_readonly("joint_names", &RunLog::joint_names)
      .def_readonly("limits", &RunLog::limits)
      .def_readonly("columns", &RunLog::columns, "The columns of run.csv, in order")
      .def_readonly("failed_cycles", &RunLog::failed_cycles)
      .def_property_readonly("cycles", [](const RunLog& log) { return log.rows.size(); })
      .def("__getitem__", &column_array, py::arg("column"), "One column of run.csv (a copy)")
      .def("__contains__",
           [](const RunLog& log, const std::string& name) {
             return std::find(log.columns.begin(), log.columns.end(), name) != log.columns.end();
           })
      .def("__len__", [](const RunLog& log) { return log.rows.size(); })
      .def("table", &table_array, "All of run.csv as a (cycles, columns) array")
      .def_property_readonly("cycle_ns",
                             [](const RunLog& log) { return vector_array(log.cycle_ns); })
      .def_property_readonly("qp_ns", [](const RunLog& log) { return vector_array(log.qp_ns); })
      .def_property_readonly("summary", &app::summary_table, "The table `hitask run` prints")
      .def("share_in_band", &app::share_in_band, py::arg("level"), py::arg("first_row") = 0)
      .def("write_outputs", &app::write_run_outputs, py::arg("directory"),
           py::arg("keep_plot_scripts") = false,
           "Writes run.csv, summary.json, fig4.png and positions.png (needs gnuplot), as "
           "`hitask run --out`");

  m.def("run_scenario", &run_scenario, py::arg("path"), py::arg("solver") = py::none(),
        py::arg("duration") = py::none(), py::arg("rho") = py::none(),
        py::arg("record_qps") = py::none(),
        "Simulates a scenario file like `hitask run` (duration in s; record_qps: a JSONL path)");
}

}  // namespace hitask::python
