// scenarios/dual_arm_carry.yaml through its own program's registry: a coupling task written
// outside the library (examples/dual_arm_carry/relative_position_task.hpp) holds the bar between
// the two tools while the left tool carries it.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <string>

#include "../../examples/dual_arm_carry/relative_position_task.hpp"
#include "experiment.hpp"
#include "hitask/tasks/parameters.hpp"

namespace hitask::app {
namespace {

const std::string kCarry = std::string(HITASK_SOURCE_DIR) + "/scenarios/dual_arm_carry.yaml";

TEST(DualArmCarry, TheBarKeepsItsLengthWhileTheArmsCarryIt) {
  TaskRegistry registry = TaskRegistry::with_builtins();
  carry::register_relative_position(registry);
  RunOverrides overrides;
  overrides.registry = &registry;
  const RunLog log = run_experiment(kCarry, overrides);
  ASSERT_EQ(log.dof, 14);
  EXPECT_EQ(log.failed_cycles, 0);
  // The bar's rows stay at (0, -0.6, 0) m all along (level 1, gain 5 from a start on target).
  double bar = 0.0;
  const char* axes[] = {"bar.row1", "bar.row2", "bar.row3"};
  const double target[] = {0.0, -0.6, 0.0};
  for (int a = 0; a < 3; ++a) {
    for (double v : log.series(axes[a]))
      bar = std::max(bar, std::abs(v - target[a]));
  }
  EXPECT_LE(bar, 2e-3) << "m";
  // The carry task brings the left end to its goal; the right end follows at the bar's offset.
  const std::vector<double> x = log.series("carry.x"), y = log.series("carry.y"),
                            z = log.series("carry.z");
  const Eigen::Vector3d end(x.back(), y.back(), z.back());
  EXPECT_LE((end - Eigen::Vector3d(0.55, -0.2, 0.45)).norm(), 0.02);
}

TEST(DualArmCarry, TheBuiltInRegistryNamesTheUnknownType) {
  try {
    run_experiment(kCarry);
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("relative_position"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hitask::app
