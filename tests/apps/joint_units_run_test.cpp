// A run on a robot with revolute and prismatic joints: every place that shows a joint quantity
// (the summary's joint table, the plots' axes, the view page's panels) uses the joint's own unit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "experiment.hpp"
#include "hitask/tasks/parameters.hpp"
#include "run_report.hpp"
#include "summary_json.hpp"

namespace hitask::app {
namespace {

const std::string kSlider = std::string(HITASK_SOURCE_DIR) + "/tests/data/slider.urdf";

// A stack for tests/data/slider.urdf (or `robot`); `limits`, `task` and `start` replace its parts.
std::string slider_scenario(const std::string& limits = "",
                            const std::string& task = "    target: [0.5, 0.2, -0.3]\n",
                            const std::string& start = "  start_pose: [0, 0, 0]\n",
                            const std::string& robot = kSlider) {
  // One file per test: ctest runs the tests of this file in parallel processes.
  const auto path = std::filesystem::temp_directory_path() /
                    (std::string("hitask_joint_units_") +
                     ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml");
  std::ofstream(path) << "robot: " << robot << "\n"
                      << "stiffness: 200\n"
                      << limits
                      << "tasks:\n"
                         "  - type: joint_position\n"
                         "    name: reach\n"
                      << task
                      << "    gain: 2\n"
                         "simulation:\n"
                         "  duration: 0.5\n"
                      << start;
  return path.string();
}

// The message of the FileError that running `path` throws ("" if it runs).
std::string run_error(const std::string& path) {
  try {
    run_experiment(path);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

// The summary line of joint `name` in the joint table.
std::string joint_line(const std::string& summary, const std::string& name) {
  std::istringstream lines(summary.substr(summary.find("\njoints (")));
  std::string line;
  while (std::getline(lines, line)) {
    if (line.find(name + " ") != std::string::npos && line.find(" / ") != std::string::npos)
      return line;
  }
  return {};
}

TEST(JointUnitsRun, PrismaticJointsAreShownInMetresAndNewtons) {
  const RunLog log = run_experiment(slider_scenario());
  ASSERT_EQ(log.dof, 3);
  EXPECT_FALSE(joint_units(log, 0).linear);
  EXPECT_TRUE(joint_units(log, 1).linear);
  EXPECT_EQ(joint_units_label(log, &JointUnits::velocity), "rad/s | m/s");
  EXPECT_EQ(joint_units_label(log, &JointUnits::effort), "Nm | N");
  const LevelTaskInfo& reach = log.levels[0].tasks[0];
  EXPECT_EQ(task_units(log, reach), "rad | m");
  EXPECT_EQ(row_units(log, reach, 1), "m");
  // Plot legends carry the unit where a task's rows mix units.
  EXPECT_EQ(row_legend(log, reach, 0), "turn [rad]");
  EXPECT_EQ(row_legend(log, reach, 1), "slide [m]");

  const std::string summary = summary_table(log);
  const std::string slide = joint_line(summary, "slide");
  ASSERT_FALSE(slide.empty()) << summary;
  // Limits from the URDF: 0.4 m, 0.3 m/s, 200 N, in the unit of a length, never in degrees.
  EXPECT_NE(slide.find("/ 0.400 m "), std::string::npos) << slide;
  EXPECT_NE(slide.find("/ 0.300 m/s "), std::string::npos) << slide;
  EXPECT_NE(slide.find("/ 200.00 N "), std::string::npos) << slide;
  EXPECT_EQ(slide.find("deg"), std::string::npos) << slide;
  const std::string turn = joint_line(summary, "turn");
  ASSERT_FALSE(turn.empty()) << summary;
  EXPECT_NE(turn.find("/ 143.2 deg "), std::string::npos) << turn;  // 2.5 rad
  EXPECT_NE(turn.find("/ 50.00 Nm "), std::string::npos) << turn;
  // The task table gives each row its joint's unit.
  EXPECT_NE(summary.find("0.200 m\n"), std::string::npos) << summary;   // slide's target
  EXPECT_NE(summary.find("0.500 rad "), std::string::npos) << summary;  // turn's target

  // summary.json stays in SI units and says which family each joint's entries are in.
  const nlohmann::json doc = nlohmann::json::parse(summary_json(log));
  EXPECT_EQ(doc["joints"][0]["position_unit"], "rad");
  EXPECT_EQ(doc["joints"][1]["position_unit"], "m");
  EXPECT_DOUBLE_EQ(doc["joints"][1]["position_max"].get<double>(), 0.4);
}

// Degrees mean nothing for a length: a _deg field that reaches a prismatic joint is refused at
// the field, never converted by pi / 180.
TEST(JointUnitsRun, DegreesOnAPrismaticJointAreRefusedAtTheField) {
  const std::string limit = run_error(slider_scenario("limits:\n  velocity_deg: 20\n"));
  EXPECT_NE(limit.find(".yaml:4:17:"), std::string::npos) << limit;
  EXPECT_NE(limit.find("field 'limits.velocity_deg': joint 2 (slide) is prismatic: its velocity "
                       "limit is in m/s, not in degrees; give 'velocity' in SI units"),
            std::string::npos)
      << limit;

  // A per-joint list is refused at its prismatic entry too.
  const std::string per_joint =
      run_error(slider_scenario("limits:\n  position_deg: [100, 20, 100]\n"));
  EXPECT_NE(per_joint.find("'limits.position_deg': joint 2 (slide) is prismatic"),
            std::string::npos)
      << per_joint;

  const std::string target = run_error(slider_scenario("", "    target_deg: [20, 10, 0]\n"));
  EXPECT_NE(target.find("task 1 'reach' (joint_position): field 'target_deg': joint 2 (slide) is "
                        "prismatic: its target is in m"),
            std::string::npos)
      << target;
  // A task on the revolute joints only may use degrees.
  EXPECT_EQ(run_error(slider_scenario("", "    joints: [1, 3]\n    target_deg: [20, -10]\n")), "");

  const std::string start =
      run_error(slider_scenario("", "    target: 0\n", "  start_pose_deg: [0, 5, 0]\n"));
  EXPECT_NE(start.find(".yaml:10:23:"), std::string::npos) << start;
  EXPECT_NE(start.find("field 'simulation.start_pose_deg': joint 2 (slide) is prismatic"),
            std::string::npos)
      << start;
}

TEST(JointUnitsRun, WarningsNameAPrismaticJointsBandInMetres) {
  const RunLog log = run_experiment(slider_scenario("", "    target: [0.5, 0.6, -0.3]\n"));
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("joint 2 (slide): 0.6 m is outside its position range [-0.4, "
                                 "0.4] m"),
            std::string::npos)
      << log.warnings[0];
}

// The model's load warnings (a massless moving link) reach the run's warnings, printed by
// `hitask run` and kept in summary.json.
TEST(JointUnitsRun, MasslessLinkReachesTheRunsWarnings) {
  std::ifstream in(kSlider);
  std::stringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  const std::string hand_mass = R"(<mass value="0.5"/>)";
  urdf.replace(urdf.find(hand_mass), hand_mass.size(), R"(<mass value="0"/>)");
  const auto massless = std::filesystem::temp_directory_path() / "hitask_massless_hand.urdf";
  std::ofstream(massless) << urdf;
  const RunLog log = run_experiment(slider_scenario(
      "", "    target: [0.5, 0.2, -0.3]\n", "  start_pose: [0, 0, 0]\n", massless.string()));
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("joint 'wrist' moves link 'hand' with zero mass"),
            std::string::npos)
      << log.warnings[0];
}

TEST(JointUnitsRun, RevoluteOnlyRobotKeepsOneUnit) {
  RunLog log;  // no model: every joint is taken as revolute
  log.dof = 2;
  EXPECT_EQ(joint_units_label(log, &JointUnits::position), "rad");
  EXPECT_EQ(joint_units_label(log, &JointUnits::acceleration), "rad/s^2");
  EXPECT_EQ(joint_units_label(log, &JointUnits::effort), "Nm");
}

}  // namespace
}  // namespace hitask::app
