// The numerical outcome of one solve.
#pragma once

#include <cstdint>
#include <string_view>

namespace hitask {

/// What a solve achieved. Whatever the status, QpSolution::x() is finite (never NaN).
enum class QpStatus : std::uint8_t {
  /// Not solved yet. x is zero.
  not_run,
  /// Optimal within the requested tolerances. x is usable.
  solved,
  /// A point was returned whose KKT residuals exceed the requested tolerances but stay within
  /// 1e3 times them (backend's own judgement). x is usable with care: bounds on x hold, rows may
  /// be violated by up to the reported primal residual.
  solved_inaccurate,
  /// The constraints admit no point. x is the backend's last iterate, projected onto [lb, ub];
  /// not usable as a command.
  infeasible,
  /// The iteration cap was hit. x is the last iterate projected onto [lb, ub]; not usable.
  iteration_limit,
  /// A factorization broke down or the backend's library failed. x is the last finite iterate
  /// projected onto [lb, ub] (zero if there was none); not usable.
  numerical_error,
  /// The problem failed validation (see QpSolution::defect()). Nothing was solved; x is zero.
  invalid_problem,
};

/// True for the statuses whose x may be used as a command.
constexpr bool is_usable(QpStatus status) {
  return status == QpStatus::solved || status == QpStatus::solved_inaccurate;
}

/// Stable lower-case name, e.g. "solved", "iteration_limit".
std::string_view to_string(QpStatus status);

}  // namespace hitask
