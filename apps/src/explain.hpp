// `hitask replay FILE --explain CYCLE`: the conflict attribution of one recorded cycle, and what
// each blocker costs: the level re-solved with that blocker removed (docs/resolver.md).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/conflict_diagnosis.hpp"
#include "qp_replay.hpp"

namespace hitask::app {

/// One cause of a task's error with the share of the error that removing it recovers.
struct ExplainedCause {
  std::string label;     ///< "orientation (level 2)", "A1 velocity limit", ...
  double share = 0.0;    ///< the attribution's share
  double recovered = 0;  ///< 1 - |s_t'|^2 / |s_t|^2 after removing it; NaN if not applicable
};

/// One unmet task of the explained cycle.
struct ExplainedTask {
  int level = 0;  ///< 0-based
  std::string name;
  double slack_norm = 0.0;
  std::vector<ExplainedCause> causes;  ///< blockers in the cascade's order, then unreachable and
                                       ///< regularization
  double recovered_all = 0.0;          ///< every blocker removed at once
};

/// Attribution and what-if re-solves of every level of `cycle`, solved with `backend`. Throws
/// InvalidArgument naming the file and line if the cycle is not in the recording, if its records
/// lack the format 2 origins, or if a level has fewer slacks than own rows (a recording of a
/// version that let the resolver drop equality slacks).
std::vector<ExplainedTask> explain_cycle(const QpRecording& recording, long cycle,
                                         std::string_view backend = "active_set",
                                         const ConflictSettings& settings = {});

/// The tables `replay --explain` prints.
std::string explain_text(const std::vector<ExplainedTask>& tasks, long cycle,
                         const QpRecording& recording);

}  // namespace hitask::app
