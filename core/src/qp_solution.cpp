#include "hitask/core/qp_solution.hpp"

#include <string>

#include "hitask/core/error.hpp"

namespace hitask {

void QpSolution::reserve(QpDims capacity) {
  if (capacity.variables < 0 || capacity.rows < 0) {
    throw InvalidArgument("QpSolution capacity must be non-negative");
  }
  capacity_ = capacity;
  dims_ = capacity;
  x_.setZero(capacity.variables);
  y_.setZero(capacity.rows);
  z_.setZero(capacity.variables);
  active.reserve(capacity);
  reset();
}

void QpSolution::resize(QpDims dims) {
  if (!capacity_.holds(dims)) {
    throw InvalidArgument("QpSolution::resize: " + std::to_string(dims.variables) + " x " +
                          std::to_string(dims.rows) + " exceeds the capacity");
  }
  dims_ = dims;
  active.resize(dims);
}

void QpSolution::reset() {
  x().setZero();
  row_multipliers().setZero();
  bound_multipliers().setZero();
  active.clear();
  status = QpStatus::not_run;
  iterations = 0;
  objective = 0.0;
  primal_residual = 0.0;
  dual_residual = 0.0;
  defect = ProblemDefect{};
}

void QpSolution::reject(ProblemDefect problem_defect) {
  reset();
  defect = problem_defect;
  status = QpStatus::invalid_problem;
}

}  // namespace hitask
