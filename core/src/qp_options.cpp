#include "hitask/core/qp_options.hpp"

#include <cmath>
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

void QpOptions::validate() const {
  require_at_least_one(max_iterations, "max_iterations");
  require_positive(primal_tolerance, "primal_tolerance");
  require_positive(dual_tolerance, "dual_tolerance");
  require_positive(proximal_weight, "proximal_weight");
  require_at_least_one(max_proximal_iterations, "max_proximal_iterations");
}

}  // namespace hitask
