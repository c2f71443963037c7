// A run on a branching URDF (tests/data/lbr4_gripper.urdf): the stack names the tool's link and a
// frame of its own, a task acts on that frame, and the simulator integrates the whole tree.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "experiment.hpp"
#include "hitask/tasks/parameters.hpp"

namespace hitask::app {
namespace {

const std::string kGripper = std::string(HITASK_SOURCE_DIR) + "/tests/data/lbr4_gripper.urdf";

std::string scenario(const std::string& robot, const std::string& tasks) {
  const auto path = std::filesystem::temp_directory_path() /
                    (std::string("hitask_tree_run_") +
                     ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml");
  std::ofstream(path) << robot << "stiffness: 300\ntasks:\n"
                      << tasks << "simulation:\n  duration: 2.0\n"
                      << "  start_pose: [0.3, -0.5, 0, 1.0, 0, -0.6, 0, 0.01, 0.01]\n";
  return path.string();
}

TEST(TreeRun, TaskOnANamedFrameOfABranchingRobotConverges) {
  const std::string robot = "robot:\n  urdf: " + kGripper +
                            "\n  tip: flange\n  frames:\n"
                            "    lens: {link: camera, xyz: [0, 0, 0.02]}\n";
  const RunLog log = run_experiment(scenario(robot,
                                             "  - type: cartesian_pose\n    name: look\n"
                                             "    frame: lens\n    axes: [z]\n"
                                             "    target: 0.9\n    gain: 5\n"
                                             "  - type: joint_position\n    name: rest\n"
                                             "    target: [0, 0, 0, 0, 0, 0, 0, 0.02, 0.02]\n"
                                             "    gain: 1\n"));
  ASSERT_EQ(log.dof, 9);
  const double z = log.rows.back()[static_cast<std::size_t>(log.column("look.z"))];
  EXPECT_NEAR(z, 0.9, 1e-3);
  // The fingers (prismatic, outside the lens frame's path) follow their own task.
  const double finger =
      log.rows.back()[static_cast<std::size_t>(log.column("rest.finger_left_joint"))];
  EXPECT_NEAR(finger, 0.02, 5e-3);
}

TEST(TreeRun, BranchingRobotWithoutATipIsRefusedAtTheRobotField) {
  const std::string path = scenario("robot:\n  urdf: " + kGripper + "\n",
                                    "  - type: joint_position\n    target: 0\n    gain: 1\n");
  try {
    run_experiment(path);
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(":2:9: robot: the run reports the tool frame"), std::string::npos)
        << message;
    EXPECT_NE(message.find("name the tool's link with robot.tip"), std::string::npos) << message;
  }
}

TEST(TreeRun, RobotFieldErrorsPointAtTheirField) {
  const auto error = [](const std::string& robot) {
    try {
      run_experiment(scenario(robot, "  - type: joint_position\n    target: 0\n    gain: 1\n"));
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string message = error("robot:\n  urdf: " + kGripper +
                              "\n  tip: flange\n  frames:\n    lens: {link: lense}\n");
  EXPECT_NE(message.find(":5:5: robot.frames.lens: "), std::string::npos) << message;
  EXPECT_NE(message.find("link 'lense' is not a link at or below base"), std::string::npos)
      << message;
  message = error("robot:\n  urdf: " + kGripper + "\n  tip: palm\n");
  EXPECT_NE(message.find(":3:8: robot.tip: "), std::string::npos) << message;
  EXPECT_NE(message.find("tip link 'palm' not found"), std::string::npos) << message;
  message = error("robot:\n  urdf: no_such_dir/arm.urdf\n");
  EXPECT_NE(message.find(":2:9: robot: "), std::string::npos) << message;
}

}  // namespace
}  // namespace hitask::app
