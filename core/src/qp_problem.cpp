#include "hitask/core/qp_problem.hpp"

#include <string>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask {

namespace {

std::string dims_text(QpDims d) {
  return std::to_string(d.variables) + " variables x " + std::to_string(d.rows) + " rows";
}
}  // namespace

QpProblem::QpProblem(QpDims capacity) {
  reserve(capacity);
}

void QpProblem::reserve(QpDims capacity) {
  if (capacity.variables < 0 || capacity.rows < 0) {
    throw InvalidArgument("QpProblem capacity must be non-negative, got " + dims_text(capacity));
  }
  capacity_ = capacity;
  dims_ = capacity;
  H_.resize(capacity.variables, capacity.variables);
  g_.resize(capacity.variables);
  C_.resize(capacity.rows, capacity.variables);
  lbC_.resize(capacity.rows);
  ubC_.resize(capacity.rows);
  lb_.resize(capacity.variables);
  ub_.resize(capacity.variables);
  clear();
}

void QpProblem::resize(QpDims dims) {
  if (!capacity_.holds(dims)) {
    throw InvalidArgument("QpProblem::resize: " + dims_text(dims) + " exceeds the capacity " +
                          dims_text(capacity_));
  }
  dims_ = dims;
}

void QpProblem::clear() {
  H().setZero();
  g().setZero();
  C().setZero();
  lbC().setConstant(-kInfinity);
  ubC().setConstant(kInfinity);
  lb().setConstant(-kInfinity);
  ub().setConstant(kInfinity);
}

double QpProblem::objective(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  double value = 0.0;
  const auto h = H();
  for (int j = 0; j < dims_.variables; ++j) {
    value += x(j) * (0.5 * h.col(j).dot(x) + g_(j));
  }
  return value;
}

}  // namespace hitask
