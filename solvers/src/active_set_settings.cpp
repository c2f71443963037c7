#include "hitask/solvers/active_set_settings.hpp"

#include <cmath>
#include <string>

#include "hitask/core/error.hpp"

namespace hitask {

namespace {
void require(bool ok, const char* field, const char* expected, double value) {
  if (!ok) {
    throw InvalidArgument(std::string("ActiveSetSettings.") + field + " must be " + expected +
                          ", got " + std::to_string(value));
  }
}
bool fraction(double v) {
  return v > 0.0 && v < 1.0;
}
bool finite_at_least(double v, double low) {
  return std::isfinite(v) && v >= low;
}
}  // namespace

void ActiveSetSettings::validate() const {
  require(std::isfinite(proximal_weight) && proximal_weight > 0.0, "proximal_weight",
          "a finite number > 0", proximal_weight);
  require(max_proximal_iterations >= 1, "max_proximal_iterations", ">= 1", max_proximal_iterations);
  require(fraction(dependence_tolerance), "dependence_tolerance", "in (0, 1)",
          dependence_tolerance);
  require(fraction(last_resort_tolerance), "last_resort_tolerance", "in (0, 1)",
          last_resort_tolerance);
  require(sign_tolerance >= 0.0 && sign_tolerance < 1.0, "sign_tolerance", "in [0, 1)",
          sign_tolerance);
  require(finite_at_least(degenerate_step, 0.0), "degenerate_step", "finite and >= 0",
          degenerate_step);
  require(finite_at_least(refine_fraction, 0.0), "refine_fraction", "finite and >= 0",
          refine_fraction);
  require(max_refinements >= 0, "max_refinements", ">= 0", max_refinements);
  require(finite_at_least(unresolvable_factor, 1.0), "unresolvable_factor", "finite and >= 1",
          unresolvable_factor);
  require(finite_at_least(certificate_rounding, 1.0), "certificate_rounding", "finite and >= 1",
          certificate_rounding);
  require(max_entries >= 1 && max_entries <= 254, "max_entries", "in 1..254", max_entries);
  require(fraction(semidefinite_pivot), "semidefinite_pivot", "in (0, 1)", semidefinite_pivot);
  require(finite_at_least(inaccurate_factor, 1.0), "inaccurate_factor", "finite and >= 1",
          inaccurate_factor);
  require(finite_at_least(narrow_band, 0.0), "narrow_band", "finite and >= 0", narrow_band);
  require(finite_at_least(row_rounding, 0.0), "row_rounding", "finite and >= 0", row_rounding);
  require(equilibration_passes >= 0, "equilibration_passes", ">= 0", equilibration_passes);
  require(sparse_rows_from >= 1, "sparse_rows_from", ">= 1", sparse_rows_from);
  require(fraction(equilibrated_residual), "equilibrated_residual", "in (0, 1)",
          equilibrated_residual);
  require(minimum_iteration_cap >= 1, "minimum_iteration_cap", ">= 1", minimum_iteration_cap);
}

}  // namespace hitask
