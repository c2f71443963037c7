// QP recording and replay: a recorded run replays with the in-house solver to the recorded
// solutions, files from other producers are read by the format of docs/qp-recording.md, and
// malformed lines are reported with their line number and field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "experiment.hpp"
#include "hitask/core/error.hpp"
#include "qp_recorder.hpp"
#include "qp_replay.hpp"

namespace hitask::app {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("hitask_replay_" + name + "_" +
                    std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  return dir;
}

QpRecording from_text(const std::string& text) {
  std::istringstream in(text);
  return read_qp_recording(in, "src");
}

// Expects reading `text` to fail with a message that contains every one of `parts`.
void expect_error(const std::string& text, std::initializer_list<std::string> parts) {
  try {
    from_text(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    for (const std::string& p : parts)
      EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
  }
}

// min 1/2 |x|^2 - x0 - x1  s.t.  x0 + x1 <= 1,  x1 >= 0: solution (0.5, 0.5).
const std::string kGood = R"({"cycle":0,"level":0,"n":2,"m":1,"H":[1,0,0,1],"g":[-1,-1],"C":[1,1],)"
                          R"("lbC":[null],"ubC":[1],"lb":[null,0],"ub":[null,null]})";

std::string with(const std::string& key, const std::string& value,
                 const std::string& base = kGood) {
  // Replaces the value of `key` in a one-line record of the form "key":value.
  const std::string marker = "\"" + key + "\":";
  const auto start = base.find(marker);
  if (start == std::string::npos)
    return base;
  auto pos = start + marker.size();
  int depth = 0;
  auto end = pos;
  for (; end < base.size(); ++end) {
    const char c = base[end];
    if (c == '[')
      ++depth;
    if (c == ']')
      --depth;
    if (depth == 0 && (c == ',' || c == '}'))
      break;
  }
  if (base[pos] == '[')
    end = base.find(']', pos) + 1;
  return base.substr(0, pos) + value + base.substr(end);
}

std::string without(const std::string& key, const std::string& base = kGood) {
  std::string s = with(key, "0", base);
  const std::string marker = ",\"" + key + "\":0";
  const auto at = s.find(marker);
  return at == std::string::npos ? s : s.erase(at, marker.size());
}

std::string cycle(long c, const std::string& base = kGood) {
  return with("cycle", std::to_string(c), base);
}

TEST(QpReplay, RecordedRunReplaysToTheRecordedSolutionsWithActiveSet) {
  const auto dir = temp_dir("roundtrip");
  const std::string file = (dir / "table2.jsonl").string();
  RunOverrides overrides;
  overrides.duration = 0.2;  // 100 cycles
  overrides.record_qps = file;
  const RunLog log = run_experiment(
      std::string(HITASK_SOURCE_DIR) + "/scenarios/table2_point_to_point.yaml", overrides);
  ASSERT_EQ(log.rows.size(), 100U);

  const QpRecording rec = read_qp_recording(file);
  EXPECT_EQ(rec.cycles, 100);
  EXPECT_EQ(rec.max_level, 3);  // Table II has four levels
  ASSERT_GE(rec.records.size(), 100U);
  for (const QpRecord& r : rec.records) {
    ASSERT_TRUE(r.x.has_value());
    ASSERT_TRUE(r.status.has_value());
    EXPECT_EQ(r.solver, "active_set");
  }

  long written = 0;
  const BackendReplay replay =
      replay_backend(rec, "active_set", {}, [&](const ReplayedQp&) { ++written; });
  EXPECT_EQ(replay.qps, static_cast<long>(rec.records.size()));
  EXPECT_EQ(written, replay.qps);
  EXPECT_EQ(replay.cycles, 100);
  EXPECT_EQ(replay.cycle_times.size(), 100U);
  EXPECT_EQ(replay.iterations.count, replay.qps);
  // Usable recorded solutions are matched by usable replays, to far below the solver tolerance
  // scale of the commands (rad/s).
  long usable_recorded = 0;
  for (const QpRecord& r : rec.records)
    usable_recorded += is_usable(*r.status) ? 1 : 0;
  EXPECT_GE(replay.compared, usable_recorded - replay.status_differs);
  EXPECT_GT(replay.compared, replay.qps * 9 / 10);
  EXPECT_LT(replay.max_dx, 1e-7);
  EXPECT_LT(replay.max_objective_gap, 1e-9);
  EXPECT_LT(replay.max_violation, 1e-8);

  std::filesystem::remove_all(dir);
}

TEST(QpReplay, ReplayWithColdStartsAgreesToo) {
  const QpRecording rec = from_text(kGood + "\n" + cycle(1) + "\n" + cycle(2) + "\n");
  ReplayOptions options;
  options.warm_start = ReplayWarmStart::none;
  const BackendReplay r = replay_backend(rec, "active_set", options);
  EXPECT_EQ(r.qps, 3);
  EXPECT_EQ(r.status_counts[static_cast<int>(QpStatus::solved)], 3);
}

TEST(QpReplay, FileOfAnotherProducerReplays) {
  // Pretty spacing, keys in another order, unknown fields (ignored), integers for doubles, a CRLF
  // line ending, blank lines, no recorded solution on one line, a recorded x on another.
  const std::string text =
      "\n"
      "{ \"producer\": \"matlab\", \"ub\": [null, null], \"lb\": [null, 0.0], \"n\": 2, \"m\": "
      "1,\r\n"
      "{\"level\": 0, \"cycle\": 7, \"n\": 2, \"m\": 1, \"H\": [1.0, 0.0, 0.0, 1.0], "
      "\"g\": [-1, -1], \"C\": [1, 1], \"lbC\": [null], \"ubC\": [1], \"lb\": [null, 0], "
      "\"ub\": [null, null], \"meta\": {\"note\": \"extra\"}}\r\n"
      "   \n" +
      with("x", "[0.5,0.5]", cycle(8, kGood.substr(0, kGood.size() - 1) + ",\"x\":[0,0]}")) + "\n";
  // The first non-blank line above is not a whole object: it is an error on line 2.
  expect_error(text, {"src:2:", "not valid JSON"});

  const std::string good = text.substr(text.find("{\"level\""));
  const QpRecording rec = from_text(good);
  ASSERT_EQ(rec.records.size(), 2U);
  EXPECT_EQ(rec.records[0].line, 1);
  EXPECT_EQ(rec.records[0].cycle, 7);
  EXPECT_FALSE(rec.records[0].x.has_value());
  EXPECT_EQ(rec.records[1].line, 3);
  ASSERT_TRUE(rec.records[1].x.has_value());
  EXPECT_EQ(rec.cycles, 2);

  const BackendReplay r = replay_backend(rec, "active_set", {}, [](const ReplayedQp& q) {
    EXPECT_EQ(q.solution->status, QpStatus::solved);
    EXPECT_NEAR(q.solution->x()(0), 0.5, 1e-9);
    EXPECT_NEAR(q.solution->x()(1), 0.5, 1e-9);
  });
  EXPECT_EQ(r.qps, 2);
  EXPECT_EQ(r.compared, 1);  // only the line with a recorded x
  EXPECT_LT(r.max_dx, 1e-9);
  EXPECT_EQ(r.status_differs, 0);
}

TEST(QpReplay, NullBoundsAreInfinite) {
  const QpRecording rec = from_text(kGood);
  const QpProblem& p = rec.records.at(0).problem;
  EXPECT_EQ(p.lbC()(0), -kInf);
  EXPECT_EQ(p.ubC()(0), 1.0);
  EXPECT_EQ(p.lb()(0), -kInf);
  EXPECT_EQ(p.lb()(1), 0.0);
  EXPECT_EQ(p.ub()(0), kInf);
  EXPECT_EQ(p.ub()(1), kInf);
  // Row-major H and C.
  const QpRecording two_rows = from_text(
      with("C", "[1,2,3,4]", with("m", "2", with("lbC", "[null,null]", with("ubC", "[1,1]")))));
  EXPECT_EQ(two_rows.records.at(0).problem.C()(0, 1), 2.0);
  EXPECT_EQ(two_rows.records.at(0).problem.C()(1, 0), 3.0);
}

TEST(QpReplay, WriterOutputReadsBackExactly) {
  QpProblem p(QpDims{3, 2});
  p.H() << 2.0, 0.1, 0.0, 0.1, 1.0 / 3.0, 0.0, 0.0, 0.0, 1e-300;
  p.g() << 0.1, -2.5e-17, 3.0;
  p.C() << 1.0, 2.0, 3.0, -1.0, 0.5, 1.0 / 7.0;
  p.lbC() << -kInf, -1.0;
  p.ubC() << 4.0, kInf;
  p.lb() << -1.0, -kInf, 0.0;
  p.ub() << kInf, 2.0, 0.0;
  QpSolution s(QpDims{3, 2});
  s.x() << 0.25, -1.0 / 3.0, 0.0;
  s.status = QpStatus::solved_inaccurate;
  s.iterations = 4;

  const auto dir = temp_dir("writer");
  const std::string file = (dir / "w.jsonl").string();
  {
    QpJsonlWriter writer(file);
    writer.write({5, 2, &p, &s, "active_set", 1234});
  }
  const QpRecording rec = read_qp_recording(file);
  ASSERT_EQ(rec.records.size(), 1U);
  const QpRecord& r = rec.records[0];
  EXPECT_EQ(r.cycle, 5);
  EXPECT_EQ(r.level, 2);
  EXPECT_EQ(r.problem.H(), p.H());
  EXPECT_EQ(r.problem.g(), p.g());
  EXPECT_EQ(r.problem.C(), p.C());
  EXPECT_EQ(r.problem.lbC(), p.lbC());
  EXPECT_EQ(r.problem.ubC(), p.ubC());
  EXPECT_EQ(r.problem.lb(), p.lb());
  EXPECT_EQ(r.problem.ub(), p.ub());
  ASSERT_TRUE(r.x.has_value());
  EXPECT_EQ(*r.x, s.x());
  EXPECT_EQ(r.status, QpStatus::solved_inaccurate);
  EXPECT_EQ(r.solver, "active_set");
  EXPECT_EQ(r.iterations, 4);
  EXPECT_EQ(r.solve_ns, 1234);
  std::filesystem::remove_all(dir);
}

TEST(QpReplay, MalformedLinesNameTheLineAndTheField) {
  const std::string head = kGood + "\n" + cycle(1) + "\n";  // lines 1 and 2 are fine
  const auto at3 = [&](const std::string& bad) { return head + bad + "\n" + cycle(9) + "\n"; };

  expect_error(at3(cycle(2, with("H", "[1,0,0]"))), {"src:3:", "'H'", "4 entries", "got 3"});
  expect_error(at3(cycle(2, with("g", "[1,2,3]"))), {"src:3:", "'g'", "2 entries", "got 3"});
  expect_error(at3(cycle(2, with("C", "[1]"))), {"src:3:", "'C'", "2 entries", "got 1"});
  expect_error(at3(cycle(2, with("lbC", "[]"))), {"src:3:", "'lbC'", "1 entries", "got 0"});
  expect_error(at3(cycle(2, with("ub", "[1]"))), {"src:3:", "'ub'", "2 entries"});
  expect_error(at3(cycle(2, without("g"))), {"src:3:", "missing field 'g'"});
  expect_error(at3(cycle(2, without("n"))), {"src:3:", "missing field 'n'"});
  expect_error(at3(cycle(2, with("C", "[1,\"a\"]"))), {"src:3:", "'C'", "entry 1", "string"});
  expect_error(at3(cycle(2, with("H", "[1,0,null,1]"))), {"src:3:", "'H'", "entry 2", "null"});
  expect_error(at3(cycle(2, with("n", "\"2\""))), {"src:3:", "'n'", "integer"});
  expect_error(at3(cycle(2, with("m", "1.5"))), {"src:3:", "'m'", "integer"});
  expect_error(at3(cycle(2, with("H", "[1,0.5,0,1]"))), {"src:3:", "'H'", "not symmetric"});
  expect_error(at3(cycle(2, with("lb", "[2,0]", with("ub", "[1,null]")))),
               {"src:3:", "lb/ub", "lb(0) = 2 is greater than ub(0) = 1"});
  expect_error(at3(cycle(2, with("lbC", "[3]"))), {"src:3:", "lbC/ubC", "greater than"});
  expect_error(at3(cycle(2, with("x", "[1]", kGood.substr(0, kGood.size() - 1) + ",\"x\":0}"))),
               {"src:3:", "'x'", "2 entries"});
  expect_error(at3(cycle(2, kGood.substr(0, kGood.size() - 1) + ",\"status\":\"great\"}")),
               {"src:3:", "'status'", "unknown status"});
  expect_error(at3("{\"cycle\": 2,"), {"src:3:", "not valid JSON"});
  expect_error(at3("[1,2]"), {"src:3:", "JSON object"});
  expect_error(at3(cycle(2, with("g", "[-1e400,0]"))), {"src:3:", "out of the range", "1e400"});
  // Order: cycle 1 again, level 0, after (1, 0).
  expect_error(at3(cycle(1)), {"src:3:", "increasing (cycle, level) order"});
}

TEST(QpReplay, SolutionLinesParse) {
  const QpRecording rec = from_text(kGood + "\n" + with("level", "1", kGood) + "\n");
  std::vector<std::string> lines;
  replay_backend(rec, "active_set", {}, [&](const ReplayedQp& q) {
    lines.push_back(solution_json_line(q, "active_set"));
  });
  ASSERT_EQ(lines.size(), 2U);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const nlohmann::json j = nlohmann::json::parse(lines[i]);
    EXPECT_EQ(j.at("cycle").get<long>(), 0);
    EXPECT_EQ(j.at("level").get<int>(), static_cast<int>(i));
    EXPECT_EQ(j.at("solver").get<std::string>(), "active_set");
    EXPECT_EQ(j.at("status").get<std::string>(), "solved");
    ASSERT_EQ(j.at("x").size(), 2U);
    EXPECT_NEAR(j.at("x")[0].get<double>(), 0.5, 1e-9);
    EXPECT_GE(j.at("iterations").get<int>(), 0);
    EXPECT_GE(j.at("solve_ns").get<long>(), 0);
  }
}

TEST(QpReplay, WarmStartsComeFromTheSameLevelOfThePreviousCycle) {
  // Two levels of different size alternate; each level's second solve is warm-started from its
  // first, so the in-house solver needs no active-set change there.
  const std::string level1 =
      with("level", "1",
           with("n", "3",
                with("H", "[1,0,0,0,1,0,0,0,1]",
                     with("g", "[-1,-1,-1]",
                          with("C", "[1,1,1]",
                               with("lb", "[null,0,null]", with("ub", "[null,null,null]")))))));
  const QpRecording rec =
      from_text(kGood + "\n" + level1 + "\n" + cycle(1) + "\n" + cycle(1, level1) + "\n");
  std::vector<int> iterations;
  replay_backend(rec, "active_set", {},
                 [&](const ReplayedQp& q) { iterations.push_back(q.solution->iterations); });
  ASSERT_EQ(iterations.size(), 4U);
  EXPECT_GT(iterations[0], 0);  // cold: the row x0 + x1 <= 1 enters
  EXPECT_GT(iterations[1], 0);
  EXPECT_LE(iterations[2], iterations[0]);
  EXPECT_LE(iterations[3], iterations[1]);
}

TEST(QpReplay, DistributionUsesNearestRank) {
  std::vector<double> v;
  for (int i = 1; i <= 1000; ++i)
    v.push_back(1001 - i);
  const Distribution d = distribution(v);
  EXPECT_EQ(d.count, 1000);
  EXPECT_EQ(d.median, 500);
  EXPECT_EQ(d.p90, 900);
  EXPECT_EQ(d.p99, 990);
  EXPECT_EQ(d.p999, 999);
  EXPECT_EQ(d.max, 1000);
  EXPECT_DOUBLE_EQ(d.mean, 500.5);
}

TEST(QpReplay, MaxCyclesLimitsTheReplay) {
  const QpRecording rec =
      from_text(kGood + "\n" + with("level", "1") + "\n" + cycle(1) + "\n" + cycle(2) + "\n");
  ReplayOptions options;
  options.max_cycles = 2;
  const BackendReplay r = replay_backend(rec, "active_set", options);
  EXPECT_EQ(r.cycles, 2);
  EXPECT_EQ(r.qps, 3);
  ASSERT_EQ(r.cycle_ids.size(), 2U);
  EXPECT_EQ(r.cycle_ids[1], 1);
}

}  // namespace
}  // namespace hitask::app
