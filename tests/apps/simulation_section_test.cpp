#include "simulation_section.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "hitask/core/error.hpp"

namespace hitask::app {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("hitask_sim_" + name + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

std::string error_of(const std::string& text, int dof = 2) {
  const std::string path = write_temp(std::to_string(std::hash<std::string>{}(text)), text);
  try {
    read_simulation_section(path, dof);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(SimulationSection, ReadsEveryField) {
  const std::string path = write_temp("full", R"(robot: lbr4
simulation:
  duration: 3.5
  start_pose_deg: [90, -45]
  physics_rate: 5000
  damping_ratio: 0.9
  planes:
    - {point: [0.5, 0, 0], normal: [-2, 0, 0], stiffness: 1000, damping: 20}
  boxes:
    - {min: [0, 0, 0], max: [1, 1, 1]}
  pushes:
    - {start: 1, duration: 2, ramp: 0.5, force: [0, 10, 0]}
)");
  const SimulationSpec spec = read_simulation_section(path, 2);
  EXPECT_EQ(spec.duration, 3.5);
  EXPECT_NEAR(spec.start_pose(0), 1.5707963267948966, 1e-15);
  EXPECT_NEAR(spec.start_pose(1), -0.7853981633974483, 1e-15);
  EXPECT_EQ(spec.simulator.physics_rate, 5000);
  EXPECT_EQ(spec.simulator.damping_ratio, 0.9);
  ASSERT_EQ(spec.environment.planes.size(), 1u);
  EXPECT_EQ(spec.environment.planes[0].normal, Eigen::Vector3d(-1, 0, 0));  // normalized
  EXPECT_EQ(spec.environment.planes[0].law.stiffness, 1000);
  ASSERT_EQ(spec.environment.boxes.size(), 1u);
  EXPECT_EQ(spec.environment.boxes[0].law.stiffness, ContactLaw{}.stiffness);  // default
  ASSERT_EQ(spec.environment.pushes.size(), 1u);
  EXPECT_EQ(spec.environment.pushes[0].at(2.0), Eigen::Vector3d(0, 10, 0));
  EXPECT_EQ(spec.environment.pushes[0].at(1.25), Eigen::Vector3d(0, 5, 0));
}

TEST(SimulationSection, ErrorsNameTheFileLineAndField) {
  const std::string wrong_size = error_of("simulation:\n  start_pose_deg: [1, 2, 3]\n");
  EXPECT_NE(wrong_size.find(":2:"), std::string::npos) << wrong_size;
  EXPECT_NE(wrong_size.find("simulation.start_pose_deg"), std::string::npos) << wrong_size;
  EXPECT_NE(wrong_size.find("list of 2 numbers"), std::string::npos) << wrong_size;

  const std::string unknown = error_of("simulation:\n  start_pose: [0, 0]\n  speed: 3\n");
  EXPECT_NE(unknown.find(":3:"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("unknown field"), std::string::npos) << unknown;

  EXPECT_NE(error_of("robot: lbr4\n").find("section missing"), std::string::npos);
  EXPECT_NE(error_of("simulation:\n  duration: 2\n").find("start_pose_deg"), std::string::npos);
  EXPECT_NE(error_of("simulation:\n  start_pose: [0, .nan]\n").find("finite"), std::string::npos);
  EXPECT_NE(error_of("simulation:\n  start_pose: [0, 0]\n  duration: -1\n").find("> 0"),
            std::string::npos);
  EXPECT_NE(error_of("simulation:\n  start_pose: [0, 0]\n  planes:\n    - {point: [0, 0, 0]}\n")
                .find("missing field 'normal'"),
            std::string::npos);
  EXPECT_NE(error_of("simulation:\n  start_pose: [0, 0]\n  boxes:\n"
                     "    - {min: [0, 0, 1], max: [1, 1, 0]}\n")
                .find("max >= min"),
            std::string::npos);
  EXPECT_NE(error_of("simulation:\n  start_pose: [0, 0]\n  pushes:\n"
                     "    - {start: 0, duration: 0.1, ramp: 0.2, force: [1, 0, 0]}\n")
                .find("duration >= 2 ramp"),
            std::string::npos);
  EXPECT_NE(error_of("simulation: [\n").find(":"), std::string::npos);  // YAML syntax error
  try {
    read_simulation_section("/nonexistent/stack.yaml", 2);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/stack.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace hitask::app
