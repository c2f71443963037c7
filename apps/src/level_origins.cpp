#include "level_origins.hpp"

#include "hitask/core/resolver.hpp"

namespace hitask::app {

LevelOrigins level_origins(const Resolver& resolver, int level,
                           const std::vector<std::string>& joint_names) {
  LevelOrigins origins;
  origins.dof = resolver.dof();
  origins.own_rows = static_cast<int>(resolver.task_matrix(level).rows());
  origins.rows = resolver.row_origins(level);
  origins.lower_source = resolver.shaper().lower_source();
  origins.upper_source = resolver.shaper().upper_source();
  for (int l = 0; l < resolver.level_count(); ++l) {
    origins.tasks.emplace_back();
    for (const Task* task : resolver.level(l).tasks)
      origins.tasks.back().push_back(task->name());
  }
  origins.joints = joint_names;
  return origins;
}

std::string_view to_string(BoundSource source) {
  switch (source) {
    case BoundSource::position:
      return "position";
    case BoundSource::velocity:
      return "velocity";
    case BoundSource::acceleration:
      return "acceleration";
    case BoundSource::torque:
      return "torque";
    case BoundSource::none:
      break;
  }
  return "none";
}

bool bound_source_from_name(std::string_view name, BoundSource& source) {
  for (BoundSource s : {BoundSource::none, BoundSource::position, BoundSource::velocity,
                        BoundSource::acceleration, BoundSource::torque}) {
    if (to_string(s) == name) {
      source = s;
      return true;
    }
  }
  return false;
}

}  // namespace hitask::app
