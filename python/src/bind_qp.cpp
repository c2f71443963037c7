// Copyright (c) hitask contributors. BSD-3-Clause.
// QP types and backends, so that any backend can be run on a user's own problems.
#include <pybind11/eigen.h>
#include <pybind11/operators.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "hitask/core/error.hpp"
#include "hitask/core/qp_backend.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/active_set_solver.hpp"
#include "hitask/solvers/registry.hpp"

namespace hitask::python {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

void require_shape(const char* field, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows,
                   Eigen::Index want_cols) {
  if (rows != want_rows || cols != want_cols) {
    throw InvalidArgument(std::string(field) + ": expected " + std::to_string(want_rows) + " x " +
                          std::to_string(want_cols) + ", got " + std::to_string(rows) + " x " +
                          std::to_string(cols));
  }
}

void require_size(const char* field, Eigen::Index size, Eigen::Index want) {
  if (size != want) {
    throw InvalidArgument(std::string(field) + ": expected " + std::to_string(want) +
                          " entries, got " + std::to_string(size));
  }
}

std::string dims_repr(const QpDims& d) {
  return "QpDims(variables=" + std::to_string(d.variables) + ", rows=" + std::to_string(d.rows) +
         ")";
}

// The backend would read past the solution's storage or skip the capacity check otherwise.
void check_solve_arguments(const QpBackend& backend, const QpProblem& problem,
                           const QpSolution& solution) {
  if (!backend.capacity().holds(problem.dims())) {
    throw InvalidArgument("solve: problem " + dims_repr(problem.dims()) +
                          " exceeds the backend's capacity " + dims_repr(backend.capacity()) +
                          " (call setup() with a larger capacity)");
  }
  if (!solution.capacity().holds(problem.dims())) {
    throw InvalidArgument("solve: solution capacity " + dims_repr(solution.capacity()) +
                          " is smaller than the problem " + dims_repr(problem.dims()));
  }
}

void bind_status(py::module_& m) {
  py::enum_<QpStatus>(m, "QpStatus")
      .value("not_run", QpStatus::not_run)
      .value("solved", QpStatus::solved)
      .value("solved_inaccurate", QpStatus::solved_inaccurate)
      .value("infeasible", QpStatus::infeasible)
      .value("iteration_limit", QpStatus::iteration_limit)
      .value("numerical_error", QpStatus::numerical_error)
      .value("invalid_problem", QpStatus::invalid_problem)
      .def_property_readonly("usable", [](QpStatus s) { return is_usable(s); });
  m.def("is_usable", &is_usable, py::arg("status"));
}

void bind_dims_and_options(py::module_& m) {
  py::class_<QpDims>(m, "QpDims")
      .def(py::init([](int variables, int rows) {
             return QpDims{variables, rows};
           }),
           py::arg("variables") = 0, py::arg("rows") = 0)
      .def_readwrite("variables", &QpDims::variables)
      .def_readwrite("rows", &QpDims::rows)
      .def("holds", &QpDims::holds, py::arg("other"))
      .def(py::self == py::self)
      .def("__repr__", &dims_repr);

  py::class_<QpOptions>(m, "QpOptions")
      .def(py::init<>())
      .def_readwrite("max_iterations", &QpOptions::max_iterations)
      .def_readwrite("iterations_per_size", &QpOptions::iterations_per_size)
      .def("iteration_cap", &QpOptions::iteration_cap, py::arg("dims"), py::arg("at_least") = 1)
      .def_readwrite("primal_tolerance", &QpOptions::primal_tolerance)
      .def_readwrite("dual_tolerance", &QpOptions::dual_tolerance)
      .def_readwrite("validate_problem", &QpOptions::validate_problem)
      .def("validate", &QpOptions::validate);
}

void bind_problem(py::module_& m) {
  py::class_<QpProblem>(m, "QpProblem")
      .def(py::init<QpDims>(), py::arg("capacity"))
      .def(py::init([](int variables, int rows) {
             return QpProblem(QpDims{variables, rows});
           }),
           py::arg("variables"), py::arg("rows") = 0)
      .def_property_readonly("dims", &QpProblem::dims)
      .def_property_readonly("capacity", &QpProblem::capacity)
      .def_property_readonly("variables", &QpProblem::variables)
      .def_property_readonly("rows", &QpProblem::rows)
      .def("resize", &QpProblem::resize, py::arg("dims"))
      .def("clear", &QpProblem::clear)
      // Getters copy; setters check the shape against dims() and copy into the storage.
      .def_property(
          "H", [](const QpProblem& p) { return MatrixXd(p.H()); },
          [](QpProblem& p, const Eigen::Ref<const MatrixXd>& v) {
            require_shape("H", v.rows(), v.cols(), p.variables(), p.variables());
            p.H() = v;
          })
      .def_property(
          "g", [](const QpProblem& p) { return VectorXd(p.g()); },
          [](QpProblem& p, const Eigen::Ref<const VectorXd>& v) {
            require_size("g", v.size(), p.variables());
            p.g() = v;
          })
      .def_property(
          "C", [](const QpProblem& p) { return MatrixXd(p.C()); },
          [](QpProblem& p, const Eigen::Ref<const MatrixXd>& v) {
            require_shape("C", v.rows(), v.cols(), p.rows(), p.variables());
            p.C() = v;
          })
      .def_property(
          "lbC", [](const QpProblem& p) { return VectorXd(p.lbC()); },
          [](QpProblem& p, const Eigen::Ref<const VectorXd>& v) {
            require_size("lbC", v.size(), p.rows());
            p.lbC() = v;
          })
      .def_property(
          "ubC", [](const QpProblem& p) { return VectorXd(p.ubC()); },
          [](QpProblem& p, const Eigen::Ref<const VectorXd>& v) {
            require_size("ubC", v.size(), p.rows());
            p.ubC() = v;
          })
      .def_property(
          "lb", [](const QpProblem& p) { return VectorXd(p.lb()); },
          [](QpProblem& p, const Eigen::Ref<const VectorXd>& v) {
            require_size("lb", v.size(), p.variables());
            p.lb() = v;
          })
      .def_property(
          "ub", [](const QpProblem& p) { return VectorXd(p.ub()); },
          [](QpProblem& p, const Eigen::Ref<const VectorXd>& v) {
            require_size("ub", v.size(), p.variables());
            p.ub() = v;
          })
      .def(
          "objective",
          [](const QpProblem& p, const Eigen::Ref<const VectorXd>& x) {
            require_size("x", x.size(), p.variables());
            return p.objective(x);
          },
          py::arg("x"))
      .def("check", &check_problem, "Raises ValueError describing the first defect, if any");
}

void bind_solution(py::module_& m) {
  py::class_<ActiveSet>(m, "ActiveSet")
      .def(py::init<>())
      .def(py::init<const ActiveSet&>(), py::arg("other"))
      .def_property_readonly("dims", &ActiveSet::dims)
      .def("count", &ActiveSet::count);

  py::class_<QpSolution>(m, "QpSolution")
      .def(py::init<QpDims>(), py::arg("capacity"))
      .def(py::init([](int variables, int rows) {
             return QpSolution(QpDims{variables, rows});
           }),
           py::arg("variables"), py::arg("rows") = 0)
      .def_property_readonly("dims", &QpSolution::dims)
      .def_property_readonly("capacity", &QpSolution::capacity)
      .def_property_readonly("x", [](const QpSolution& s) { return VectorXd(s.x()); })
      .def_property_readonly("row_multipliers",
                             [](const QpSolution& s) { return VectorXd(s.row_multipliers()); })
      .def_property_readonly("bound_multipliers",
                             [](const QpSolution& s) { return VectorXd(s.bound_multipliers()); })
      .def_readonly("active", &QpSolution::active)
      .def_readonly("status", &QpSolution::status)
      .def_readonly("iterations", &QpSolution::iterations)
      .def_readonly("objective", &QpSolution::objective)
      .def_readonly("primal_residual", &QpSolution::primal_residual)
      .def_readonly("dual_residual", &QpSolution::dual_residual);
}

void bind_backend(py::module_& m) {
  py::class_<QpBackend>(m, "QpBackend")
      .def_property_readonly("name", [](const QpBackend& b) { return std::string(b.name()); })
      .def_property_readonly("capacity", &QpBackend::capacity)
      .def("setup", &QpBackend::setup, py::arg("capacity"), py::arg("options") = QpOptions{})
      .def(
          "setup",
          [](QpBackend& b, int variables, int rows, const QpOptions& options) {
            b.setup(QpDims{variables, rows}, options);
          },
          py::arg("variables"), py::arg("rows"), py::arg("options") = QpOptions{})
      .def(
          "solve",
          [](QpBackend& b, const QpProblem& problem, QpSolution& solution,
             const ActiveSet* warm_start) {
            check_solve_arguments(b, problem, solution);
            solution.resize(problem.dims());
            return b.solve(problem, solution, warm_start);
          },
          py::arg("problem"), py::arg("solution"), py::arg("warm_start") = nullptr,
          "Solves into a preallocated solution and returns its status (no allocation)")
      .def(
          "solve",
          [](QpBackend& b, const QpProblem& problem, const ActiveSet* warm_start) {
            QpSolution solution(problem.dims());
            check_solve_arguments(b, problem, solution);
            b.solve(problem, solution, warm_start);
            return solution;
          },
          py::arg("problem"), py::arg("warm_start") = nullptr,
          "Solves into a new QpSolution and returns it");

  using S = ActiveSetSettings;
  py::class_<S>(m, "ActiveSetSettings")
      .def(py::init<>())
      .def_readwrite("proximal_weight", &S::proximal_weight)
      .def_readwrite("max_proximal_iterations", &S::max_proximal_iterations)
      .def_readwrite("anti_cycling", &S::anti_cycling)
      .def_readwrite("eliminate_equality_slacks", &S::eliminate_equality_slacks)
      .def_readwrite("dependence_tolerance", &S::dependence_tolerance)
      .def_readwrite("last_resort_tolerance", &S::last_resort_tolerance)
      .def_readwrite("sign_tolerance", &S::sign_tolerance)
      .def_readwrite("degenerate_step", &S::degenerate_step)
      .def_readwrite("refine_fraction", &S::refine_fraction)
      .def_readwrite("max_refinements", &S::max_refinements)
      .def_readwrite("unresolvable_factor", &S::unresolvable_factor)
      .def_readwrite("certificate_rounding", &S::certificate_rounding)
      .def_readwrite("max_entries", &S::max_entries)
      .def_readwrite("semidefinite_pivot", &S::semidefinite_pivot)
      .def_readwrite("inaccurate_factor", &S::inaccurate_factor)
      .def_readwrite("narrow_band", &S::narrow_band)
      .def_readwrite("row_rounding", &S::row_rounding)
      .def_readwrite("minimum_iteration_cap", &S::minimum_iteration_cap)
      .def_readwrite("equilibration_passes", &S::equilibration_passes)
      .def_readwrite("sparse_rows_from", &S::sparse_rows_from)
      .def_readwrite("equilibrated_residual", &S::equilibrated_residual)
      .def("validate", &S::validate);
  py::class_<ActiveSetSolver, QpBackend>(m, "ActiveSetSolver")
      .def(py::init<const ActiveSetSettings&>(), py::arg("settings") = ActiveSetSettings{},
           "The in-house solver with its own settings (make_backend('active_set') has the "
           "defaults)")
      .def_property_readonly(
          "settings", [](const ActiveSetSolver& s) { return ActiveSetSettings(s.settings()); });

  m.def("backends", [] {
    py::list out;
    for (const BackendInfo& info : hitask::backends())
      out.append(py::make_tuple(std::string(info.name), info.available));
    return out;
  });
  m.def("default_backend_name", [] { return std::string(default_backend_name()); });
  m.def(
      "make_backend", [](const std::string& name) { return hitask::make_backend(name); },
      py::arg("name") = std::string(default_backend_name()));
}

}  // namespace

void bind_qp(py::module_& m) {
  bind_status(m);
  bind_dims_and_options(m);
  bind_problem(m);
  bind_solution(m);
  bind_backend(m);
}

}  // namespace hitask::python
