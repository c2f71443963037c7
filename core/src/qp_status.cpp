#include "hitask/core/qp_status.hpp"

namespace hitask {

std::string_view to_string(QpStatus status) {
  switch (status) {
    case QpStatus::not_run:
      return "not_run";
    case QpStatus::solved:
      return "solved";
    case QpStatus::solved_inaccurate:
      return "solved_inaccurate";
    case QpStatus::infeasible:
      return "infeasible";
    case QpStatus::iteration_limit:
      return "iteration_limit";
    case QpStatus::numerical_error:
      return "numerical_error";
    case QpStatus::invalid_problem:
      return "invalid_problem";
  }
  return "unknown";
}

}  // namespace hitask
