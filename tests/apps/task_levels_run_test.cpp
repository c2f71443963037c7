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
  // The level's columns run over both tasks' rows; the handle's target is the fourth.
  EXPECT_NO_THROW(log.column("sigma_2_4"));
  EXPECT_THROW(log.column("sigma_2_5"), InvalidArgument);
  EXPECT_DOUBLE_EQ(log.value(0, "sigma_min_2_4"), 60.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(log.column("sigma_3_1"), log.column("sigma_max_2_4") + 3);  // slack, status between

  // Both tasks of the level are met by the end (6 s; gains 3/s after the 20 deg/s limit).
  EXPECT_EQ(log.failed_cycles, 0);
  const std::size_t last = log.rows.size() - 1;
  EXPECT_NEAR(log.value(last, "p_x"), 0.45, 1e-3);
  EXPECT_NEAR(log.value(last, "p_y"), 0.45, 1e-3);
  EXPECT_NEAR(log.value(last, "p_z"), 0.45, 1e-3);
  EXPECT_NEAR(log.value(last, "sigma_2_4"), 60.0 * std::numbers::pi / 180.0, 1e-3);

  // One summary line per task; tasks of one level share its number.
  const std::string summary = summary_table(log);
  EXPECT_NE(summary.find("\n2     goal "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\n2     handle "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\n3     posture "), std::string::npos) << summary;
}

}  // namespace
}  // namespace hitask::app
