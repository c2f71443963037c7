// Copyright (c) hitask contributors. BSD-3-Clause.
// QP recordings (JSON Lines, docs/qp-recording.md) and their replay through any backend.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <sstream>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "hitask/core/error.hpp"
#include "qp_replay.hpp"

namespace hitask::python {

namespace {

using app::BackendReplay;
using app::Distribution;
using app::QpRecord;
using app::QpRecording;

const QpRecord& record_at(const QpRecording& recording, py::ssize_t i) {
  const auto size = static_cast<py::ssize_t>(recording.records.size());
  if (i < 0)
    i += size;
  if (i < 0 || i >= size)
    throw py::index_error("record index out of range");
  return recording.records[static_cast<std::size_t>(i)];
}

app::ReplayOptions replay_options(const std::string& warm_start, const std::string& clock,
                                  long max_cycles, const QpOptions& qp, std::int64_t budget_ns) {
  app::ReplayOptions options;
  if (warm_start == "previous_cycle")
    options.warm_start = app::ReplayWarmStart::previous_cycle;
  else if (warm_start == "none")
    options.warm_start = app::ReplayWarmStart::none;
  else
    throw InvalidArgument("warm_start: expected 'previous_cycle' or 'none', got '" + warm_start +
                          "'");
  if (clock == "wall")
    options.clock = app::ReplayClock::wall;
  else if (clock == "thread_cpu")
    options.clock = app::ReplayClock::thread_cpu;
  else
    throw InvalidArgument("clock: expected 'wall' or 'thread_cpu', got '" + clock + "'");
  options.max_cycles = max_cycles;
  options.qp = qp;
  options.budget_ns = budget_ns;
  return options;
}

py::dict status_counts(const BackendReplay& r) {
  py::dict out;
  for (int s = 0; s < app::kStatusCount; ++s)
    out[py::cast(static_cast<QpStatus>(s))] = r.status_counts[static_cast<std::size_t>(s)];
  return out;
}

void bind_recording(py::module_& m) {
  py::class_<QpRecord>(m, "QpRecord")
      .def_readonly("line", &QpRecord::line)
      .def_readonly("cycle", &QpRecord::cycle)
      .def_readonly("level", &QpRecord::level)
      .def_readonly("problem", &QpRecord::problem)
      .def_readonly("x", &QpRecord::x, "The recorded solution, or None")
      .def_readonly("status", &QpRecord::status, "The recorded status, or None")
      .def_readonly("solver", &QpRecord::solver)
      .def_readonly("iterations", &QpRecord::iterations)
      .def_readonly("solve_ns", &QpRecord::solve_ns);
  py::class_<QpRecording>(m, "QpRecording")
      .def_readonly("source", &QpRecording::source)
      .def_readonly("max_dims", &QpRecording::max_dims)
      .def_readonly("cycles", &QpRecording::cycles)
      .def_readonly("max_level", &QpRecording::max_level)
      .def("__len__", [](const QpRecording& r) { return r.records.size(); })
      .def("__getitem__", &record_at, py::return_value_policy::reference_internal);
  m.def("read_qp_recording", py::overload_cast<const std::string&>(&app::read_qp_recording),
        py::arg("path"));
}

void bind_results(py::module_& m) {
  py::class_<Distribution>(m, "Distribution")
      .def_readonly("count", &Distribution::count)
      .def_readonly("mean", &Distribution::mean)
      .def_readonly("median", &Distribution::median)
      .def_readonly("p90", &Distribution::p90)
      .def_readonly("p99", &Distribution::p99)
      .def_readonly("p999", &Distribution::p999)
      .def_readonly("max", &Distribution::max);
  py::class_<BackendReplay>(m, "BackendReplay")
      .def_readonly("solver", &BackendReplay::solver)
      .def_readonly("qps", &BackendReplay::qps)
      .def_readonly("cycles", &BackendReplay::cycles)
      .def_property_readonly("status_counts", &status_counts, "{QpStatus: count}")
      .def_readonly("qp_ns", &BackendReplay::qp_ns)
      .def_readonly("cycle_ns", &BackendReplay::cycle_ns)
      .def_readonly("iterations", &BackendReplay::iterations)
      .def_readonly("budget_ns", &BackendReplay::budget_ns)
      .def_readonly("cycles_over_budget", &BackendReplay::cycles_over_budget)
      .def_readonly("compared", &BackendReplay::compared)
      .def_readonly("max_dx", &BackendReplay::max_dx)
      .def_readonly("max_objective_gap", &BackendReplay::max_objective_gap)
      .def_readonly("max_violation", &BackendReplay::max_violation)
      .def_readonly("status_differs", &BackendReplay::status_differs)
      .def_property_readonly("cycle_times",
                             [](const BackendReplay& r) {
                               return py::array_t<std::int64_t>(
                                   static_cast<py::ssize_t>(r.cycle_times.size()),
                                   r.cycle_times.data());
                             })
      .def_readonly("cycle_ids", &BackendReplay::cycle_ids);
}

void bind_replay_functions(py::module_& m) {
  m.def(
      "replay",
      [](const QpRecording& recording, const std::string& backend, const std::string& warm_start,
         const std::string& clock, long max_cycles, const QpOptions& qp, std::int64_t budget_ns) {
        const app::ReplayOptions options =
            replay_options(warm_start, clock, max_cycles, qp, budget_ns);
        py::gil_scoped_release release;
        return app::replay_backend(recording, backend, options);
      },
      py::arg("recording"), py::arg("backend") = "active_set",
      py::arg("warm_start") = "previous_cycle", py::arg("clock") = "wall",
      py::arg("max_cycles") = -1, py::arg("qp") = QpOptions{}, py::arg("budget_ns") = 2'000'000,
      "Re-solves every recorded QP with a backend (as `hitask replay`); returns a BackendReplay");
  m.def(
      "replay_summary",
      [](const QpRecording& recording, const std::vector<BackendReplay>& results,
         const std::string& warm_start, const std::string& clock, long max_cycles) {
        std::ostringstream out;
        app::print_summary(out, recording,
                           replay_options(warm_start, clock, max_cycles, QpOptions{}, 2'000'000),
                           results);
        return out.str();
      },
      py::arg("recording"), py::arg("results"), py::arg("warm_start") = "previous_cycle",
      py::arg("clock") = "wall", py::arg("max_cycles") = -1,
      "The tables `hitask replay` prints (give the options the results were replayed with)");
}

}  // namespace

void bind_replay(py::module_& m) {
  bind_recording(m);
  bind_results(m);
  bind_replay_functions(m);
}

}  // namespace hitask::python
