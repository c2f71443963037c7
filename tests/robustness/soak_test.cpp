// Copyright (c) hitask contributors. BSD-3-Clause.
// A short soak (20,000 cycles, or HITASK_SOAK_CYCLES) of the Table II controller against the
// quasi-static plant with randomized targets, contacts and rare faults. The full run is
// `hitask_soak --cycles 1000000` (docs/robustness.md).
#include "soak.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace hitask::test {
namespace {

TEST(Soak, RandomizedTargetsAndContactsHoldEveryLimitWithoutAllocating) {
  SoakOptions options;
  // The same 20,000 cycles under ASan/UBSan (about 5 s there): with the acceleration step bound
  // the first 10,000 cycles of this seed touch no wall, and a run without contact would prove
  // nothing about contacts.
  options.cycles = 20000;
  if (const char* env = std::getenv("HITASK_SOAK_CYCLES"))
    options.cycles = std::atol(env);
  options.seed = 7;
  const SoakResult r = run_soak(options);
  RecordProperty("report", r.report());
  std::printf("%s", r.report().c_str());
  EXPECT_EQ(r.cycles, options.cycles);
  EXPECT_EQ(r.allocations, 0u);
  EXPECT_EQ(r.limits.nonfinite_commands, 0);
  EXPECT_EQ(r.limits.invalid_input_nonzero, 0);
  EXPECT_LE(r.limits.worst_box_violation, 1e-9);
  EXPECT_LE(r.limits.worst_velocity_excess, 1e-9);
  EXPECT_LE(r.limits.worst_position_excess, 1e-9);
  EXPECT_LE(r.limits.worst_torque_excess, 1e-6);
  EXPECT_TRUE(soak_statuses_documented(r));
  // With the conflict attribution on (as `hitask run` has it): its shares partition every
  // unmet task's error, and it allocated nothing either (counted above).
  EXPECT_GT(r.attributions, 1000);
  EXPECT_LE(r.worst_share_sum_error, 1e-9);
  // The run is not vacuous: targets moved, walls were touched, faults were injected.
  EXPECT_GE(r.target_changes, 5);
  EXPECT_GT(r.contact_cycles, 0);
}

}  // namespace
}  // namespace hitask::test
