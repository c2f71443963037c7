// `hitask run` on a stack with several tasks at one level: the example of docs/task-stack.md
// ("Several tasks at one level"), run as written. If this breaks, fix the docs too.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "experiment.hpp"
#include "hitask/core/error.hpp"
#include "run_report.hpp"

namespace hitask::app {
namespace {

// The first ```yaml block after `heading` in docs/task-stack.md.
std::string docs_example(const std::string& heading) {
  std::ifstream in(std::string(HITASK_SOURCE_DIR) + "/docs/task-stack.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::size_t at = doc.find(heading);
  if (at == std::string::npos)
    throw InvalidArgument("docs/task-stack.md has no heading '" + heading + "'");
  const std::size_t begin = doc.find("```yaml\n", at);
  const std::size_t end = doc.find("```\n", begin + 8);
  if (begin == std::string::npos || end == std::string::npos)
    throw InvalidArgument("no yaml block after '" + heading + "'");
  return doc.substr(begin + 8, end - begin - 8);
}

std::string write_temp(const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / "hitask_task_levels_example.yaml";
  std::ofstream(path) << text;
  return path.string();
}

TEST(TaskLevelsRun, DocsExampleRunsWithTwoTasksAtLevelTwo) {
  const std::string path = write_temp(docs_example("## Several tasks at one level"));
  const RunLog log = run_experiment(path);

  ASSERT_EQ(log.levels.size(), 3u);
  const LevelInfo& level = log.levels[1];
  EXPECT_EQ(level.name, "goal+handle");
  ASSERT_EQ(level.tasks.size(), 2u);
  EXPECT_EQ(level.tasks[0].name, "goal");
  EXPECT_EQ(level.tasks[0].first_row, 0);
  EXPECT_EQ(level.tasks[0].rows, 3);
  EXPECT_EQ(level.tasks[1].name, "handle");
  EXPECT_EQ(level.tasks[1].first_row, 3);
  EXPECT_EQ(level.tasks[1].rows, 1);
  EXPECT_EQ(level.rows, 4);
  // The level's columns run over both tasks' rows, each named after its task and axis; the
  // handle's target (joint 7, A6) is the fourth.
  EXPECT_EQ(sigma_column(level, 0), "goal.x");
  EXPECT_EQ(sigma_column(level, 3, "min"), "handle.A6.min");
  EXPECT_THROW(sigma_column(level, 4), InvalidArgument);
  EXPECT_EQ(log.column("handle.A6"), log.column("goal.z.max") + 1);
  EXPECT_DOUBLE_EQ(log.value(0, "handle.A6.min"), 60.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(log.column("posture.A1"), log.column("handle.A6.max") + 3);  // slack, status between

  // Both tasks of the level are met by the end (6 s; gains 3/s after the 20 deg/s limit).
  EXPECT_EQ(log.failed_cycles, 0);
  const std::size_t last = log.rows.size() - 1;
  EXPECT_NEAR(log.value(last, "p_x"), 0.45, 1e-3);
  EXPECT_NEAR(log.value(last, "p_y"), 0.45, 1e-3);
  EXPECT_NEAR(log.value(last, "p_z"), 0.45, 1e-3);
  EXPECT_NEAR(log.value(last, "handle.A6"), 60.0 * std::numbers::pi / 180.0, 1e-3);

  // One summary line per task; tasks of one level share its number.
  const std::string summary = summary_table(log);
  EXPECT_NE(summary.find("\n2     goal "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\n2     handle "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\n3     posture "), std::string::npos) << summary;
}

// A row that selects no single axis (a subspace row mixing components) is named by its place.
TEST(TaskLevelsRun, ColumnsOfRowsWithoutAnAxisAreNumberedWithinTheirTask) {
  LevelInfo level;
  level.name = "a+b";
  level.tasks = {{"a", "cartesian_pose", 0, 2, {"x", "row 2"}, false},
                 {"b", "user", 2, 2, {"row 1", "row 2"}, false}};
  level.rows = 4;
  EXPECT_EQ(sigma_column(level, 1), "a.row2");
  EXPECT_EQ(sigma_column(level, 2, "max"), "b.row1.max");
  EXPECT_EQ(sigma_column(level, 3), "b.row2");
}

}  // namespace
}  // namespace hitask::app
