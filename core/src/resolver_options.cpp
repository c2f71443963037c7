// Checking ResolverOptions at setup, and the shaping options they imply.
#include <cmath>
#include <string>

#include "hitask/core/error.hpp"
#include "hitask/core/resolver.hpp"

namespace hitask {

void ResolverOptions::validate() const {
  const auto fail = [](const std::string& field, const std::string& expected, double value) {
    throw InvalidArgument("resolver options: " + field + " must be " + expected + ", got " +
                          std::to_string(value));
  };
  if (!(period > 0.0) || !std::isfinite(period))
    fail("period", "finite and > 0 s", period);
  if (!(rho >= 0.0) || !std::isfinite(rho))
    fail("rho", "finite and >= 0", rho);
  try {
    conflict.validate();
  } catch (const InvalidArgument& error) {
    throw InvalidArgument(std::string("resolver options: conflict: ") + error.what());
  }
  if (!(wrench_damping >= 0.0) || !std::isfinite(wrench_damping)) {
    fail("wrench_damping", "finite and >= 0", wrench_damping);
  }
  switch (freeze_mode) {
    case FreezeMode::shifted_band:
    case FreezeMode::relax_violated_side:
      break;
    default:
      fail("freeze_mode", "shifted_band or relax_violated_side", static_cast<int>(freeze_mode));
  }
  switch (warm_start) {
    case WarmStartMode::none:
    case WarmStartMode::previous_cycle_or_level_above:
      break;
    default:
      fail("warm_start", "a WarmStartMode value", static_cast<int>(warm_start));
  }
  try {
    qp.validate();
  } catch (const InvalidArgument& error) {
    throw InvalidArgument(std::string("resolver options: qp: ") + error.what());
  }
}

JointLimitShapingOptions ResolverOptions::shaping() const {
  JointLimitShapingOptions shaping;
  shaping.period = period;
  shaping.acceleration_step_bound = acceleration_step_bound;
  return shaping;
}

}  // namespace hitask
