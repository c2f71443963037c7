// Copyright (c) hitask contributors. BSD-3-Clause.
// The soak run: the Table II controller (resolver + active_set) against the quasi-static plant
// of control_loop.hpp for many cycles, with randomized position targets (some 2 m away), force
// bands, walls appearing ahead of the tool, pushes, and rare corrupted measurements. Every
// resolve() runs inside an AllocationScope; every command is checked against the hard limits.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "control_loop.hpp"
#include "hitask/core/qp_status.hpp"
#include "hitask/core/resolver_report.hpp"

namespace hitask::test {

struct SoakOptions {
  long cycles = 20000;
  std::uint64_t seed = 1;
  /// Print a line every this many cycles to stderr (0: never).
  long progress_every = 0;
  /// Run the conflict attribution in every resolve() (ResolverOptions::diagnose_conflicts).
  bool diagnose = true;
};

inline constexpr int kQpStatusCount = static_cast<int>(QpStatus::invalid_problem) + 1;
inline constexpr int kOutcomeCount = static_cast<int>(ResolveOutcome::invalid_input) + 1;

struct SoakResult {
  long cycles = 0;
  double wall_seconds = 0.0;
  double max_resolve_us = 0.0;
  double mean_resolve_us = 0.0;
  std::size_t allocations = 0;  ///< inside resolve() (AllocationScope)
  bool counts_malloc = false;   ///< whether malloc-level (Eigen) allocations were counted too
  std::array<long, kQpStatusCount> level_status{};  ///< over all levels and cycles
  std::array<long, kOutcomeCount> outcome{};
  long injected_nonfinite = 0;  ///< cycles whose q was corrupted with NaN (expect invalid_input)
  long injected_spikes = 0;
  long target_changes = 0;
  long far_targets = 0;
  long walls = 0;
  long contact_cycles = 0;
  double max_contact_force = 0.0;  ///< N
  LimitRecord limits;
  long attributions = 0;             ///< unmet task-cycles attributed (diagnose on)
  double worst_share_sum_error = 0;  ///< max |sum of a task's shares - 1| over them

  /// Human-readable report (several lines).
  std::string report() const;
};

SoakResult run_soak(const SoakOptions& options);

/// The statuses docs/robustness.md documents for the soak: a level QP built by the resolver is
/// never invalid_problem; every other level status may appear (failures fall back to the level
/// above or the safe command, see the failure policy); invalid_input exactly in the cycles with
/// a corrupted (NaN) measurement, where all levels are not_run.
inline bool soak_statuses_documented(const SoakResult& r) {
  const auto status = [&](QpStatus s) { return r.level_status[static_cast<std::size_t>(s)]; };
  const auto outcome = [&](ResolveOutcome o) { return r.outcome[static_cast<std::size_t>(o)]; };
  return status(QpStatus::invalid_problem) == 0 &&
         outcome(ResolveOutcome::invalid_input) == r.injected_nonfinite &&
         status(QpStatus::not_run) >= 4 * r.injected_nonfinite;
}

}  // namespace hitask::test
