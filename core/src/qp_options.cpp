#include "hitask/core/qp_options.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hitask/core/error.hpp"

namespace hitask {

namespace {
void require_positive(double value, const char* field) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw InvalidArgument(std::string("QpOptions.") + field + " must be a finite number > 0, got " +
                          std::to_string(value));
  }
}
void require_at_least_one(int value, const char* field) {
  if (value < 1) {
    throw InvalidArgument(std::string("QpOptions.") + field + " must be >= 1, got " +
                          std::to_string(value));
  }
}
}  // namespace

int QpOptions::iteration_cap(QpDims dims, int at_least) const {
  if (max_iterations > 0)
    return max_iterations;
  const long long size =
      static_cast<long long>(std::max(dims.variables, 0)) + std::max(dims.rows, 0);
  const long long automatic = static_cast<long long>(iterations_per_size) * size;
  return static_cast<int>(
      std::clamp<long long>(automatic, std::max(at_least, 1), std::numeric_limits<int>::max()));
}

void QpOptions::validate() const {
  if (max_iterations < 0) {
    throw InvalidArgument("QpOptions.max_iterations must be >= 0 (0: automatic), got " +
                          std::to_string(max_iterations));
  }
  require_at_least_one(iterations_per_size, "iterations_per_size");
  require_positive(primal_tolerance, "primal_tolerance");
  require_positive(dual_tolerance, "dual_tolerance");
}

}  // namespace hitask
