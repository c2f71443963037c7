// Setup warnings of a run: the arm's reach bound holds for every pose, and a run whose inputs
// ask for what the limits or the reach will not give carries a located warning for each.
#include "setup_checks.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "experiment.hpp"

namespace hitask::app {
namespace {

TEST(SetupChecks, ReachBoundHoldsForEveryPoseAndIsTightWhenStretched) {
  for (const std::string name : {"lbr4", "iiwa14"}) {
    const KdlRobot robot = KdlRobot::builtin(name);
    const double reach = reach_bound(robot);
    Pose tool;
    // At q = 0 both arms stand straight up: every link in line, so the bound is attained.
    robot.forward_kinematics(Eigen::VectorXd::Zero(robot.dof()), tool);
    EXPECT_NEAR(tool.position.norm(), reach, 1e-9) << name;
    std::mt19937 random(7);
    std::uniform_real_distribution<double> angle(-3.2, 3.2);
    Eigen::VectorXd q(robot.dof());
    for (int k = 0; k < 2000; ++k) {
      for (int j = 0; j < robot.dof(); ++j)
        q(j) = angle(random);
      robot.forward_kinematics(q, tool);
      ASSERT_LE(tool.position.norm(), reach + 1e-12) << name << " at q = " << q.transpose();
    }
  }
}

TEST(SetupChecks, RunLogCarriesTheWarningsAndTheCallbackSeesThem) {
  const auto path = std::filesystem::temp_directory_path() / "hitask_setup_checks_test.yaml";
  std::ofstream(path) << "robot: lbr4\n"
                         "stiffness: 200\n"
                         "limits:\n"
                         "  position_deg: 120\n"
                         "tasks:\n"
                         "  - type: joint_position\n"
                         "    name: home\n"
                         "    min: 2.2\n"  // line 8: 2.2 rad = 126 deg, above every joint's limit
                         "    gain: 1\n"
                         "  - type: cartesian_pose\n"
                         "    name: near\n"
                         "    axes: [x, y, z]\n"
                         "    target: [0.5, 0, 0.5]\n"  // reachable: no warning
                         "    gain: 1\n"
                         "simulation:\n"
                         "  duration: 0.01\n"
                         "  start_pose: [0, 0.5, 0, -1, 0, 1, 0]\n";
  std::vector<std::string> seen;
  const RunLog log =
      run_experiment(path.string(), {}, {}, [&](const std::string& w) { seen.push_back(w); });
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_EQ(seen, log.warnings);
  const std::string& w = log.warnings.front();
  EXPECT_EQ(
      w.rfind(path.string() + ":8:10: task 1 'home' (joint_position): field 'min': joint 1", 0), 0u)
      << w;
  EXPECT_NE(w.find("joint 7"), std::string::npos) << w;
  EXPECT_NE(w.find("[2.2, inf] rad is outside its position range"), std::string::npos) << w;
  EXPECT_EQ(log.rows.size(), 5u);  // the run went on
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace hitask::app
