// view.html as `hitask run` writes it: one self-contained file (three.js inlined, nothing fetched
// from the network), carrying the run's data with the plots' extremes kept, under 10 MB for the
// 12 s Table II run; a URDF's box, cylinder and sphere visuals reach the page for every link.
#include "view_page.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "experiment.hpp"
#include "hitask/core/error.hpp"

namespace hitask::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The JSON of the page's data block.
json data_of(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"hitask-data\">";
  const std::size_t begin = page.find(open);
  EXPECT_NE(begin, std::string::npos);
  const std::size_t end = page.find("</script>", begin);
  return json::parse(page.substr(begin + open.size(), end - begin - open.size()));
}

double max_of(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

// True if some src= or href= (any case, spaces and a quote allowed) starts with //, http:// or
// https://. A scan rather than std::regex, which GCC 12 warns about under the sanitizers.
bool references_network(const std::string& page) {
  std::string lower(page.size(), ' ');
  std::transform(page.begin(), page.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const std::string attribute : {"src", "href"}) {
    for (std::size_t at = lower.find(attribute); at != std::string::npos;
         at = lower.find(attribute, at + 1)) {
      std::size_t i = at + attribute.size();
      const auto skip_spaces = [&] {
        while (i < lower.size() && std::isspace(static_cast<unsigned char>(lower[i])))
          ++i;
      };
      skip_spaces();
      if (i >= lower.size() || lower[i] != '=')
        continue;
      ++i;
      skip_spaces();
      if (i < lower.size() && (lower[i] == '"' || lower[i] == '\''))
        ++i;
      skip_spaces();
      for (const char* scheme : {"https:", "http:"}) {
        if (lower.compare(i, std::strlen(scheme), scheme) == 0) {
          i += std::strlen(scheme);
          break;
        }
      }
      if (lower.compare(i, 2, "//") == 0)
        return true;
    }
  }
  return false;
}

TEST(ViewPage, ReferencesNetworkFindsEveryFormOfAnAddress) {
  EXPECT_TRUE(references_network(R"(<img SRC = "https://x/y.png">)"));
  EXPECT_TRUE(references_network("<a href='//cdn/x.js'>"));
  EXPECT_TRUE(references_network("<link href=http://x/s.css>"));
  EXPECT_FALSE(references_network(R"(<img src="data:image/png;base64,AAAA"> xmlns="http://w3")"));
}

TEST(ViewPage, Table2PageIsSelfContainedCarriesTheRunAndStaysUnderTenMegabytes) {
  if (!view_available())
    GTEST_SKIP() << "built without three.js (HITASK_WITH_VIEW)";
  const RunLog log =
      run_experiment(std::string(HITASK_SOURCE_DIR) + "/scenarios/table2_point_to_point.yaml");
  ASSERT_EQ(log.rows.size(), 6000u);  // the file's 12 s at 500 Hz
  const std::string page = view_page(log);
  EXPECT_LT(page.size(), 10'000'000u);

  // Nothing is loaded from elsewhere: no script or stylesheet by address, no network URL as a
  // source or link (three.js's comments and XML namespaces mention http:// as plain text).
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_FALSE(references_network(page));
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_NE(page.find("THREE.OrbitControls"), std::string::npos);  // inlined, not referenced
  EXPECT_NE(page.find("WebGLRenderer"), std::string::npos);

  const json data = data_of(page);
  EXPECT_EQ(data["title"], "table2_point_to_point.yaml");
  // The LBR IV: the base, 7 links and the flange, which is the tool.
  ASSERT_EQ(data["links"].size(), 9u);
  EXPECT_EQ(data["links"][0]["name"], "link_0");
  EXPECT_EQ(data["links"][3]["parent"], 2);
  EXPECT_EQ(data["links"][8]["name"], "flange");
  EXPECT_EQ(data["tools"][0], 8);
  EXPECT_TRUE(data["visuals"].empty());  // the built-in robots carry none: capsules
  ASSERT_EQ(data["planes"].size(), 1u);
  EXPECT_DOUBLE_EQ(data["planes"][0]["point"][0].get<double>(), 0.7);

  // 50 Hz frames over 12 s (the last cycle closes them); the tool's pose in the first frame is
  // the forward kinematics of the start pose, q and q_v alike.
  const json& frames = data["frames"];
  ASSERT_EQ(frames["t"].size(), 601u);
  EXPECT_NEAR(frames["t"][300].get<double>(), 6.0, 1e-9);
  ASSERT_EQ(frames["q"][0].size(), 8u * 7u);  // 8 bodies, position and quaternion
  ASSERT_EQ(frames["q_v"].size(), 601u);
  for (int a = 0; a < 3; ++a) {
    const char* axis[] = {"p_x", "p_y", "p_z"};
    EXPECT_NEAR(frames["q"][0][7 * 7 + a].get<double>(), log.value(0, axis[a]), 1e-4);
    EXPECT_NEAR(frames["q"][600][7 * 7 + a].get<double>(), log.value(5999, axis[a]), 1e-4);
    EXPECT_NEAR(frames["q_v"][600][7 * 7 + a].get<double>(),
                log.value(5999, std::string("p_v_") + axis[a][2]), 1e-4);
  }

  // Plots: 1200 buckets, each series keeps its extremes. The force's peak (the impact) and the
  // joint velocity command's reach the page although each is one cycle of 6000.
  const json& plots = data["plots"];
  ASSERT_EQ(plots["t"].size(), 1200u);
  const json& force = plots["panels"][0];
  EXPECT_EQ(force["title"], "1. contact_force (wrench)");
  ASSERT_EQ(force["series"].size(), 3u);  // fx, its min and max
  EXPECT_EQ(force["series"][1]["value"], 5.0);
  EXPECT_EQ(force["series"][2]["value"], 10.0);
  const double peak = max_of(log.series("contact_force.fx"));
  EXPECT_NEAR(max_of(force["series"][0]["hi"].get<std::vector<double>>()), peak,
              1e-4 * std::abs(peak));
  // A spike of one cycle (not on a bucket's first cycle) survives the reduction to 1200 points.
  RunLog spiked = log;
  spiked.rows[2345][static_cast<std::size_t>(log.column("contact_force.fx"))] = 123.0;
  spiked.rows[4321][static_cast<std::size_t>(log.column("contact_force.fx"))] = -45.0;
  const json spiked_force = json::parse(view_data_json(spiked))["plots"]["panels"][0]["series"][0];
  EXPECT_EQ(max_of(spiked_force["hi"].get<std::vector<double>>()), 123.0);
  const std::vector<double> lows = spiked_force["lo"].get<std::vector<double>>();
  EXPECT_EQ(*std::min_element(lows.begin(), lows.end()), -45.0);
  EXPECT_EQ(lows[4321 / 5], -45.0);  // in its own bucket: 6000 cycles, 5 per bucket

  const json& velocities = plots["panels"][data["plots"]["panels"].size() - 2];
  EXPECT_EQ(velocities["title"], "joint velocity commands qd_v");
  const double qd_peak = max_of(log.series("qd_v_4"));
  EXPECT_NEAR(max_of(velocities["series"][3]["hi"].get<std::vector<double>>()), qd_peak, 1e-5);
  EXPECT_NEAR(velocities["series"][7]["value"].get<double>(), log.limits.velocity_max(0), 1e-5);
}

// A scenario for tests/data/shapes.urdf, written next to the test's other files.
std::string shapes_scenario() {
  const fs::path path = fs::temp_directory_path() / "hitask_view_shapes.yaml";
  std::ofstream(path) << "robot: " << HITASK_SOURCE_DIR << "/tests/data/shapes.urdf\n"
                      << "stiffness: 100\n"
                         "tasks:\n"
                         "  - type: cartesian_pose\n"
                         "    name: reach\n"
                         "    axes: [x, y, z]\n"
                         "    min: [0.1, -0.2, 0.3]\n"
                         "    max: [0.4, 0.2, 0.9]\n"
                         "    gain: 2\n"
                         "simulation:\n"
                         "  duration: 0.5\n"
                         "  start_pose_deg: [0, 30, 30]\n"
                         "  boxes:\n"
                         "    - min: [0.5, -0.1, 0]\n"
                         "      max: [0.7, 0.1, 0.2]\n"
                         "  pushes:\n"
                         "    - start: 0.1\n"
                         "      duration: 0.3\n"
                         "      ramp: 0.1\n"
                         "      force: [0, 5, 0]\n";
  return path.string();
}

TEST(ViewPage, CustomUrdfShowsEveryLinkWithItsBoxCylinderAndSphere) {
  if (!view_available())
    GTEST_SKIP() << "built without three.js (HITASK_WITH_VIEW)";
  const RunLog log = run_experiment(shapes_scenario());
  const json data = data_of(view_page(log));

  std::vector<std::string> names;
  for (const json& link : data["links"])
    names.push_back(link["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"base", "upper", "elbow", "hand", "finger"}));
  EXPECT_EQ(data["tools"][0], 4);  // the fixed finger is the chain's last body

  // Per visual: its link, kind and size; the mesh of "elbow" is skipped, "hand" has none.
  const json& v = data["visuals"];
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0]["link"], 0);
  EXPECT_EQ(v[0]["kind"], "box");
  EXPECT_EQ(v[0]["size"], json::parse("[0.3,0.2,0.1]"));
  EXPECT_DOUBLE_EQ(v[0]["pose"][2].get<double>(), 0.05);
  EXPECT_EQ(v[1]["link"], 1);
  EXPECT_EQ(v[1]["kind"], "cylinder");
  EXPECT_EQ(v[1]["size"], json::parse("[0.05,0.4,0]"));
  EXPECT_EQ(v[2]["link"], 2);
  EXPECT_EQ(v[2]["kind"], "sphere");
  EXPECT_DOUBLE_EQ(v[2]["size"][0].get<double>(), 0.07);
  EXPECT_EQ(v[3]["link"], 4);
  EXPECT_EQ(v[3]["kind"], "box");
  // rpy (0, 0, 0.5): a quaternion about z by 0.5 rad.
  EXPECT_NEAR(v[3]["pose"][5].get<double>(), std::sin(0.25), 1e-4);
  EXPECT_NEAR(v[3]["pose"][6].get<double>(), std::cos(0.25), 1e-4);

  // Every moving and fixed link has a pose per frame: 4 bodies of 7 numbers.
  EXPECT_EQ(data["frames"]["q"][0].size(), 4u * 7u);
  // The box obstacle, the task's band as a region, the push while it acts.
  ASSERT_EQ(data["boxes"].size(), 1u);
  EXPECT_EQ(data["boxes"][0]["max"], json::parse("[0.7,0.1,0.2]"));
  ASSERT_EQ(data["regions"].size(), 1u);
  EXPECT_TRUE(data["regions"][0]["band"].get<bool>());
  EXPECT_EQ(data["regions"][0]["min"], json::parse("[0.1,-0.2,0.3]"));
  const json& push = data["frames"]["push"];
  EXPECT_TRUE(push[0].is_null());
  EXPECT_EQ(push[12], json::parse("[0,5,0]"));  // t = 0.24 s: held at 5 N
  EXPECT_TRUE(push[24].is_null());              // t = 0.48 s: over
}

TEST(ViewPage, UnwritableFileIsNamed) {
  if (!view_available())
    GTEST_SKIP() << "built without three.js (HITASK_WITH_VIEW)";
  RunOverrides shorter;
  shorter.duration = 0.01;
  const RunLog log = run_experiment(shapes_scenario(), shorter);
  try {
    write_view_page(log, "/nonexistent-dir/view.html");
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/view.html"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hitask::app
