#include "hitask/solvers/sparse_ldl_ip_settings.hpp"

#include <cmath>
#include <string>

#include "hitask/core/error.hpp"

namespace hitask {

namespace {
void require(bool ok, const char* field, const char* expected, double value) {
  if (!ok) {
    throw InvalidArgument(std::string("SparseLdlIpSettings.") + field + " must be " + expected +
                          ", got " + std::to_string(value));
  }
}
bool open_fraction(double v) {
  return v > 0.0 && v < 1.0;
}
bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}
}  // namespace

void SparseLdlIpSettings::validate() const {
  require(minimum_iterations >= 1, "minimum_iterations", ">= 1", minimum_iterations);
  require(open_fraction(step_to_boundary), "step_to_boundary", "in (0, 1)", step_to_boundary);
  require(std::isfinite(centering_exponent) && centering_exponent >= 1.0, "centering_exponent",
          "a finite number >= 1", centering_exponent);
  require(max_centering > 0.0 && max_centering <= 1.0, "max_centering", "in (0, 1]", max_centering);
  require(positive(bound_push), "bound_push", "a finite number > 0", bound_push);
  require(positive(initial_multiplier), "initial_multiplier", "a finite number > 0",
          initial_multiplier);
  require(positive(primal_regularization), "primal_regularization", "a finite number > 0",
          primal_regularization);
  require(positive(dual_regularization), "dual_regularization", "a finite number > 0",
          dual_regularization);
  require(regularization_retries >= 0, "regularization_retries", ">= 0", regularization_retries);
  require(refinement_steps >= 0, "refinement_steps", ">= 0", refinement_steps);
  require(polish_passes >= 0, "polish_passes", ">= 0", polish_passes);
  require(open_fraction(refinement_tolerance), "refinement_tolerance", "in (0, 1)",
          refinement_tolerance);
  require(std::isfinite(max_row_weight) && max_row_weight > 1.0, "max_row_weight",
          "a finite number > 1", max_row_weight);
  require(termination_margin > 0.0 && termination_margin <= 1.0, "termination_margin", "in (0, 1]",
          termination_margin);
  require(complementarity_factor > 0.0 && complementarity_factor <= 1.0, "complementarity_factor",
          "in (0, 1]", complementarity_factor);
  require(open_fraction(stall_step), "stall_step", "in (0, 1)", stall_step);
  require(stall_iterations >= 1, "stall_iterations", ">= 1", stall_iterations);
  require(std::isfinite(divergence) && divergence > 1.0, "divergence", "a finite number > 1",
          divergence);
  require(std::isfinite(certificate_multiplier) && certificate_multiplier > 1.0,
          "certificate_multiplier", "a finite number > 1", certificate_multiplier);
  require(open_fraction(certificate_stationarity), "certificate_stationarity", "in (0, 1)",
          certificate_stationarity);
  require(open_fraction(certificate_gap), "certificate_gap", "in (0, 1)", certificate_gap);
  require(certificate_zero >= 0.0 && certificate_zero < 1.0, "certificate_zero", "in [0, 1)",
          certificate_zero);
}

}  // namespace hitask
