// Copyright (c) hitask contributors. BSD-3-Clause.
// The resolver, its options and its per-cycle report.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "hitask/core/resolver.hpp"
#include "py_resolver.hpp"

namespace hitask::python {

namespace {

using Eigen::VectorXd;

// The resolver's per-level accessors index without a check (real-time path).
int checked_level(const PyResolver& r, int level) {
  if (level < 0 || level >= r.resolver().level_count()) {
    throw py::index_error("level " + std::to_string(level) + " out of range [0, " +
                          std::to_string(r.resolver().level_count()) + ")");
  }
  return level;
}

void bind_enums(py::module_& m) {
  py::enum_<FreezeMode>(m, "FreezeMode")
      .value("shifted_band", FreezeMode::shifted_band)
      .value("relax_violated_side", FreezeMode::relax_violated_side);
  py::enum_<WarmStartMode>(m, "WarmStartMode")
      .value("none", WarmStartMode::none)
      .value("previous_cycle_or_level_above", WarmStartMode::previous_cycle_or_level_above);
  py::enum_<BlockerKind>(m, "BlockerKind")
      .value("joint_position", BlockerKind::joint_position)
      .value("joint_velocity", BlockerKind::joint_velocity)
      .value("joint_acceleration", BlockerKind::joint_acceleration)
      .value("joint_torque", BlockerKind::joint_torque)
      .value("higher_task", BlockerKind::higher_task)
      .value("same_level_task", BlockerKind::same_level_task);
  py::enum_<ResolveOutcome>(m, "ResolveOutcome")
      .value("ok", ResolveOutcome::ok)
      .value("level_failed", ResolveOutcome::level_failed)
      .value("top_level_failed", ResolveOutcome::top_level_failed)
      .value("invalid_input", ResolveOutcome::invalid_input);
}

void bind_options(py::module_& m) {
  py::class_<ConflictSettings>(m, "ConflictSettings")
      .def(py::init<>())
      .def_readwrite("slack_tolerance", &ConflictSettings::slack_tolerance)
      .def_readwrite("binding_tolerance", &ConflictSettings::binding_tolerance)
      .def_readwrite("rank_tolerance", &ConflictSettings::rank_tolerance)
      .def("validate", &ConflictSettings::validate);
  py::class_<ResolverOptions>(m, "ResolverOptions")
      .def(py::init<>())
      .def_readwrite("period", &ResolverOptions::period)
      .def_readwrite("rho", &ResolverOptions::rho)
      .def_readwrite("freeze_mode", &ResolverOptions::freeze_mode)
      .def_readwrite("acceleration_step_bound", &ResolverOptions::acceleration_step_bound)
      .def_readwrite("warm_start", &ResolverOptions::warm_start)
      .def_readwrite("measure_time", &ResolverOptions::measure_time)
      .def_readwrite("split_blocks", &ResolverOptions::split_blocks)
      .def_readwrite("sparse_levels", &ResolverOptions::sparse_levels)
      .def_readwrite("diagnose_conflicts", &ResolverOptions::diagnose_conflicts)
      .def_readwrite("conflict", &ResolverOptions::conflict)
      .def_readwrite("wrench_damping", &ResolverOptions::wrench_damping)
      .def_readwrite("qp", &ResolverOptions::qp)
      .def("validate", &ResolverOptions::validate);
}

void bind_reports(py::module_& m) {
  py::class_<Blocker>(m, "Blocker")
      .def_readonly("kind", &Blocker::kind)
      .def_readonly("level", &Blocker::level, "level of the blocking task; -1 for a joint limit")
      .def_readonly("index", &Blocker::index, "task within its level, or the joint")
      .def_property_readonly("side",
                             [](const Blocker& b) { return std::string(side_name(b.side)); })
      .def_readonly("share", &Blocker::share);
  py::class_<TaskConflict>(m, "TaskConflict")
      .def_readonly("unmet", &TaskConflict::unmet)
      .def_readonly("slack_norm", &TaskConflict::slack_norm)
      .def_readonly("unreachable", &TaskConflict::unreachable)
      .def_readonly("regularization", &TaskConflict::regularization)
      .def_property_readonly("blockers",
                             [](const TaskConflict& c) {
                               return std::vector<Blocker>(c.blockers().begin(),
                                                           c.blockers().end());
                             })
      .def("total_share", &TaskConflict::total_share);
  py::class_<LevelReport>(m, "LevelReport")
      .def_readonly("status", &LevelReport::status)
      .def_readonly("rows", &LevelReport::rows)
      .def_readonly("qp_rows", &LevelReport::qp_rows)
      .def_readonly("slack_norm", &LevelReport::slack_norm)
      .def_readonly("active_constraints", &LevelReport::active_constraints)
      .def_readonly("iterations", &LevelReport::iterations)
      .def_readonly("solve_time_ns", &LevelReport::solve_time_ns)
      .def_readonly("warm_start_source", &LevelReport::warm_start_source)
      .def_property_readonly("slack", [](const LevelReport& r) { return VectorXd(r.slack()); })
      .def_readonly("conflicts", &LevelReport::conflicts,
                    "one TaskConflict per task (ResolverOptions.diagnose_conflicts)");
  py::class_<ResolverReport>(m, "ResolverReport")
      .def_readonly("outcome", &ResolverReport::outcome)
      .def_readonly("failed_level", &ResolverReport::failed_level)
      .def_readonly("command_level", &ResolverReport::command_level)
      .def_readonly("levels", &ResolverReport::levels)
      .def_readonly("shaping_flags", &ResolverReport::shaping_flags)
      .def_readonly("total_time_ns", &ResolverReport::total_time_ns)
      .def_readonly("qp_time_ns", &ResolverReport::qp_time_ns)
      .def("summary", &ResolverReport::summary)
      .def("__repr__", [](const ResolverReport& r) { return r.summary(); });
}

void bind_resolver_class(py::module_& m) {
  using Ref = const Eigen::Ref<const VectorXd>&;
  py::class_<PyResolver>(m, "Resolver")
      .def(py::init<py::object, const Eigen::MatrixXd&, const py::sequence&, py::object,
                    const ResolverOptions&>(),
           py::arg("robot"), py::arg("stiffness"), py::arg("stack"),
           py::arg("backend") = std::string("active_set"), py::arg("options") = ResolverOptions{})
      .def(
          "resolve",
          [](PyResolver& r, Ref q, Ref q_v, Ref qd_v_prev) {
            VectorXd qd_v(r.resolver().dof());
            const ResolverReport& report = r.resolve_into(q, q_v, qd_v_prev, qd_v);
            return py::make_tuple(qd_v, ResolverReport(report));
          },
          py::arg("q"), py::arg("q_v"), py::arg("qd_v_prev"),
          "One cycle: returns (qd_v, report), both new objects")
      .def(
          "resolve_into",
          [](PyResolver& r, Ref q, Ref q_v, Ref qd_v_prev, Eigen::Ref<VectorXd> qd_v) {
            return r.resolve_into(q, q_v, qd_v_prev, qd_v).outcome;
          },
          py::arg("q"), py::arg("q_v"), py::arg("qd_v_prev"), py::arg("qd_v").noconvert(),
          "One cycle into qd_v (float64, size n, writable); returns the outcome. The report is "
          "resolver.report")
      .def_property_readonly(
          "report",
          [](const PyResolver& r) -> const ResolverReport& { return r.resolver().report(); },
          py::return_value_policy::reference_internal,
          "The last cycle's report, a live view (overwritten by the next cycle)")
      .def("reset_warm_start", [](PyResolver& r) { r.resolver().reset_warm_start(); })
      .def_property_readonly("options", [](const PyResolver& r) { return r.resolver().options(); })
      .def_property_readonly("dof", [](const PyResolver& r) { return r.resolver().dof(); })
      .def_property_readonly("level_count",
                             [](const PyResolver& r) { return r.resolver().level_count(); })
      .def_property_readonly("levels", &PyResolver::levels)
      .def_property_readonly("robot", &PyResolver::robot)
      .def(
          "blocker_name",
          [](const PyResolver& r, const Blocker& b) {
            return std::string(r.resolver().blocker_name(b));
          },
          py::arg("blocker"), "the blocking task's or joint's name")
      .def_property_readonly("backend", &PyResolver::backend)
      .def(
          "task_matrix",
          [](const PyResolver& r, int level) {
            return Eigen::MatrixXd(r.resolver().task_matrix(checked_level(r, level)));
          },
          py::arg("level"))
      .def(
          "sigma",
          [](const PyResolver& r, int level) {
            return VectorXd(r.resolver().sigma(checked_level(r, level)));
          },
          py::arg("level"));
}

}  // namespace

void bind_resolver(py::module_& m) {
  bind_enums(m);
  bind_options(m);
  bind_reports(m);
  bind_resolver_class(m);
}

}  // namespace hitask::python
