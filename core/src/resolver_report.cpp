// The resolver report in words, for logs and tools (off the real-time path).
#include "hitask/core/resolver_report.hpp"

#include <string>

namespace hitask {

std::string_view to_string(ResolveOutcome outcome) {
  switch (outcome) {
    case ResolveOutcome::ok:
      return "ok";
    case ResolveOutcome::level_failed:
      return "level_failed";
    case ResolveOutcome::top_level_failed:
      return "top_level_failed";
    case ResolveOutcome::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

std::string ResolverReport::summary() const {
  std::string out = "outcome " + std::string(to_string(outcome));
  if (failed_level >= 0)
    out += ", failed level " + std::to_string(failed_level + 1);
  out += ", command from " + (command_level >= 0 ? "level " + std::to_string(command_level + 1)
                                                 : std::string("the safe fallback"));
  out += ", cycle " + std::to_string(total_time_ns) + " ns (QP " + std::to_string(qp_time_ns) +
         " ns)\n";
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const LevelReport& level = levels[i];
    out += "  level " + std::to_string(i + 1) + ": " + std::string(to_string(level.status)) + ", " +
           std::to_string(level.rows) + " rows (QP " + std::to_string(level.qp_rows) +
           "), |s| = " + std::to_string(level.slack_norm) + ", " +
           std::to_string(level.active_constraints) + " active, " +
           std::to_string(level.iterations) + " iterations, " +
           std::to_string(level.solve_time_ns) + " ns\n";
  }
  return out;
}

}  // namespace hitask
