// Where the rows and bounds of one recorded level QP come from: what `hitask replay --explain`
// needs to attribute a task's error (format 2 of docs/qp-recording.md).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/conflict_diagnosis.hpp"
#include "hitask/core/joint_limit_shaping.hpp"

namespace hitask {
class Resolver;
}

namespace hitask::app {

struct LevelOrigins {
  int dof = 0;       ///< x = [qd (dof); slacks]
  int own_rows = 0;  ///< the level's own soft rows, each with its slack
  /// Per QP row: same_level_task (this level's), higher_task, or joint_torque (index = joint).
  std::vector<ConstraintOrigin> rows;
  std::vector<BoundSource> lower_source;  ///< per joint: the limit that set lb
  std::vector<BoundSource> upper_source;
  std::vector<std::vector<std::string>> tasks;  ///< task names per level
  std::vector<std::string> joints;
};

/// The origins of level `level`'s QP as the resolver built it this cycle.
LevelOrigins level_origins(const Resolver& resolver, int level,
                           const std::vector<std::string>& joint_names);

std::string_view to_string(BoundSource source);
/// Inverse of to_string; false if `name` is not one.
bool bound_source_from_name(std::string_view name, BoundSource& source);

}  // namespace hitask::app
