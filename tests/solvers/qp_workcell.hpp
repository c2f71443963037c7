// Large sparse QPs of the shape of a robot workcell's priority level, with a known optimum:
// many arms, each with its joint velocities and the slacks of its task rows, so that the rows
// are block structured (one arm each, plus a few rows coupling neighbouring arms) and H is
// diagonal. Built like the catalogue: a chosen point x*, each constraint's role there and its
// multiplier, then g and the bounds that make the KKT conditions hold at x*.
#pragma once

#include <cstdint>

#include "qp_catalogue.hpp"

namespace hitask::test {

struct WorkcellSpec {
  int arms = 4;
  int joints = 7;        ///< joint velocities per arm (bounded)
  int task_rows = 6;     ///< equality task rows per arm, each with its own (free) slack
  int hard_rows = 3;     ///< inequality rows per arm over its joints (some active)
  bool coupling = true;  ///< one inequality row between each pair of neighbouring arms
  int duplicates = 2;    ///< rows repeated (rank-deficient C, consistent bounds)
  /// Weight of the joint velocities in H (the slacks have 1). 0 makes H singular.
  double rho = 0.01;
  /// Every other arm gets rho = 0 (H singular on its joints) when true.
  bool singular_arms = false;
  std::uint32_t seed = 1;
};

/// A workcell level with a known optimum (objective, x*; unique only if H is definite, which
/// it is not reported to be: `unique` is false when any rho is 0).
CatalogueProblem workcell_level(const WorkcellSpec& spec);

}  // namespace hitask::test
