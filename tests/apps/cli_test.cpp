// The `hitask` command line, run as a user runs it: bad input is reported by the option, field or
// file it came from, with a non-zero exit code, before any long work starts; setup warnings go to
// stderr and the run goes on. Every invocation is bounded by `timeout 60`, whose exit code 124
// fails the test instead of hanging ctest.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

#ifndef HITASK_CLI
#error "HITASK_CLI must be the path of the hitask executable"
#endif
#ifndef HITASK_EXPECTED_VERSION
#error "HITASK_EXPECTED_VERSION must be the project version"
#endif

namespace {

namespace fs = std::filesystem;

struct Result {
  int code = -1;  ///< exit code; -1 if killed by a signal
  std::string out;
  std::string err;
};

// One shell word.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("hitask_cli_" + std::string(info->test_suite_name()) + "_" +
                                        info->name() + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path path(const std::string& name) const { return dir_ / name; }

  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }

  // Runs `hitask ARGS` (ARGS as a shell would split them) and captures exit code and output.
  Result hitask(const std::string& args) const {
    const fs::path err = path("stderr.txt");
    const std::string command =
        "timeout 60 " + quoted(HITASK_CLI) + " " + args + " 2>" + quoted(err.string());
    Result r;
    FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr) {
      ADD_FAILURE() << "popen failed for " << command;
      return r;
    }
    char buffer[4096];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0)
      r.out.append(buffer, n);
    const int status = pclose(pipe);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = read_file(err);
    return r;
  }

  fs::path dir_;
};

// The first line of a run's stack: line numbers below count from here.
const std::string kStack =
    "robot: lbr4\n"                                    // 1
    "stiffness: 200\n"                                 // 2
    "limits:\n"                                        // 3
    "  position_deg: 120\n"                            // 4
    "tasks:\n"                                         // 5
    "  - type: joint_position\n"                       // 6
    "    name: home\n"                                 // 7
    "    target_deg: [0, 30, 0, -60, 0, 45, 0]\n"      // 8
    "    gain: 1\n"                                    // 9
    "simulation:\n"                                    // 10
    "  duration: 0.2\n"                                // 11
    "  start_pose_deg: [10, 20, 0, -30, 0, 40, 0]\n";  // 12

// `text` with the first occurrence of `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos)
    text.replace(at, from.size(), to);
  return text;
}

void expect_contains(const std::string& text, std::initializer_list<std::string> parts) {
  for (const std::string& p : parts)
    EXPECT_NE(text.find(p), std::string::npos) << "'" << p << "' not in:\n" << text;
}

// One QP, min 1/2 |x|^2 - x0 - x1 s.t. x0 + x1 <= 1, x1 >= 0, as `hitask run --record-qps`
// writes it.
const std::string kRecord =
    R"({"cycle":0,"level":0,"n":2,"m":1,"H":[1,0,0,1],"g":[-1,-1],"C":[1,1],)"
    R"("lbC":[null],"ubC":[1],"lb":[null,0],"ub":[null,null]})"
    "\n";

TEST_F(Cli, VersionPrintsTheProjectVersion) {
  const Result r = hitask("--version");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, std::string("hitask ") + HITASK_EXPECTED_VERSION + "\n");
}

TEST_F(Cli, ShortRunSucceedsWithTheGivenDuration) {
  const fs::path stack = write("stack.yaml", kStack);
  const Result r = hitask("run " + quoted(stack) + " --duration 0.1 --rho 0 --solver active_set " +
                          "--out " + quoted(path("out")));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expect_contains(r.out, {"wrote"});
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  // 0.1 s at 500 Hz: a header and 50 cycles (the file's 0.2 s would give 100).
  std::ifstream csv(path("out") / "run.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);)
    ++lines;
  EXPECT_EQ(lines, 51);
}

// The output directory holds the results only; the plots' gnuplot scripts stay when asked for.
TEST_F(Cli, RunLeavesNoPlotScriptsUnlessAskedTo) {
  const fs::path stack = write("stack.yaml", kStack);
  const Result r =
      hitask("run " + quoted(stack) + " --duration 0.1 --no-view --out " + quoted(path("out")));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(path("out")))
    files.push_back(entry.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files,
            (std::vector<std::string>{"fig4.png", "positions.png", "run.csv", "summary.json"}));

  const Result kept =
      hitask("run " + quoted(stack) + " --duration 0.1 --no-view --keep-plot-scripts --out " +
             quoted(path("kept")));
  ASSERT_EQ(kept.code, 0) << kept.out << kept.err;
  for (const char* name : {"fig4.png.gp", "fig4.png.gp.log", "positions.png.gp"})
    EXPECT_TRUE(fs::exists(path("kept") / name)) << name;
}

TEST_F(Cli, RunWritesTheViewPageUnlessNoView) {
  const fs::path stack = write("stack.yaml", kStack);
  const Result r = hitask("run " + quoted(stack) + " --duration 0.1 --out " + quoted(path("out")));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
#if HITASK_VIEW_AVAILABLE
  expect_contains(r.out, {path("out").string() + "/view.html\n"});
  EXPECT_GT(fs::file_size(path("out") / "view.html"), 100000u);  // three.js alone is 850 kB
#else
  expect_contains(r.err, {"view.html not written"});
#endif
  const Result no_view =
      hitask("run " + quoted(stack) + " --duration 0.1 --no-view --out " + quoted(path("bare")));
  ASSERT_EQ(no_view.code, 0) << no_view.out << no_view.err;
  EXPECT_EQ(no_view.out.find("view.html"), std::string::npos) << no_view.out;
  EXPECT_TRUE(fs::exists(path("bare") / "run.csv"));
  EXPECT_FALSE(fs::exists(path("bare") / "view.html"));
}

TEST_F(Cli, RunRejectsNonFiniteNumbers) {
  const fs::path stack = write("stack.yaml", kStack);
  for (const std::string option : {"--rho", "--duration"}) {
    for (const std::string value : {"nan", "inf", "-inf", "1e400"}) {
      // --rho=-inf: a separate "-inf" would read as short options.
      const Result r = hitask("run " + quoted(stack) + " " + option + "=" + value + " --out " +
                              quoted(path("out")));
      EXPECT_EQ(r.code, 1) << option << " " << value << ": " << r.out << r.err;
      expect_contains(r.err, {option + " must be a finite number", "'" + value + "'"});
      EXPECT_FALSE(fs::exists(path("out"))) << option << " " << value << ": the run went on";
    }
  }
}

TEST_F(Cli, RunStatesTheRuleOfRhoAndDuration) {
  const fs::path stack = write("stack.yaml", kStack);
  const auto expect_rule = [&](const std::string& args, const std::string& message) {
    const Result r = hitask("run " + quoted(stack) + " " + args);
    EXPECT_EQ(r.code, 1) << args << ": " << r.err;
    expect_contains(r.err, {message});
    EXPECT_EQ(r.err.find("not in range"), std::string::npos) << r.err;
  };
  expect_rule("--rho -1", "--rho must be >= 0, got -1");
  expect_rule("--duration 0", "--duration must be > 0 s, got 0");
  expect_rule("--duration -2", "--duration must be > 0 s, got -2");
  expect_rule("--rho ''", "--rho must be a number >= 0, got ''");
}

TEST_F(Cli, DurationShorterThanOneControlPeriodIsAnError) {
  const fs::path stack = write("stack.yaml", kStack);
  Result r = hitask("run " + quoted(stack) + " --duration 1e-9 --out " + quoted(path("out")));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  expect_contains(r.err,
                  {"--duration 1e-09 s", "shorter than one control period", "0.002 s", "500 Hz"});
  EXPECT_EQ(r.err.find("gnuplot"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("out")));

  const fs::path file = write("short.yaml", replaced(kStack, "duration: 0.2", "duration: 0.001"));
  r = hitask("run " + quoted(file) + " --out " + quoted(path("out")));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  expect_contains(r.err, {file.string() + ":11:13: simulation.duration: 0.001 s",
                          "shorter than one control period"});
}

TEST_F(Cli, UnknownOrEmptySolverIsTheOptionsError) {
  const fs::path stack = write(
      "stack.yaml", replaced(kStack, "stiffness: 200\n", "stiffness: 200\nbackend: active_set\n"));
  Result r = hitask("run " + quoted(stack) + " --solver qpoases");
  EXPECT_EQ(r.code, 1) << r.err;
  expect_contains(r.err, {"--solver: unknown backend 'qpoases', expected one of: active_set"});
  EXPECT_EQ(r.err.find("stack.yaml"), std::string::npos) << r.err;

  r = hitask("run " + quoted(stack) + " --solver ''");
  EXPECT_EQ(r.code, 1) << r.err;
  expect_contains(r.err, {"--solver: expected a backend name (one of: active_set"});
}

TEST_F(Cli, TaskStackNumbersYamlDoesNotReadAreNamed) {
  const auto expect_error = [&](const std::string& text, std::initializer_list<std::string> parts) {
    const fs::path stack = write("bad.yaml", text);
    const Result r = hitask("run " + quoted(stack) + " --out " + quoted(path("out")));
    EXPECT_EQ(r.code, 1) << r.err;
    expect_contains(r.err, parts);
    EXPECT_FALSE(fs::exists(path("out")));
  };
  const std::string bad = path("bad.yaml").string();
  expect_error(replaced(kStack, "[0, 30, 0, -60, 0, 45, 0]", "[0, nan, 0, -60, 0, 45, 0]"),
               {bad + ":8:", "'target_deg': entry 2: NaN is not allowed"});
  expect_error(replaced(kStack, "gain: 1\n", "gain: 1e400\n"),
               {bad + ":9:11:", "'gain': number out of range: '1e400' overflows a double"});
  const std::string head = kStack.substr(0, kStack.find("tasks:"));
  expect_error(head + "tasks: []\n" + kStack.substr(kStack.find("simulation:")),
               {bad + ":5:1:", "'tasks': empty stack: at least one task"});
  // YAML reads inf as a word; the message says how YAML writes infinity.
  expect_error(replaced(kStack, "position_deg: 120", "position_deg: inf"),
               {bad + ":4:", "got the word 'inf' (YAML writes infinity as .inf or -.inf"});
}

TEST_F(Cli, AnAbsurdDurationOrAnUnwritableOutputFailsBeforeTheRun) {
  const fs::path stack = write("stack.yaml", kStack);
  Result r = hitask("run " + quoted(stack) + " --duration 1e300 --out " + quoted(path("out")));
  EXPECT_EQ(r.code, 1) << r.out;
  expect_contains(r.err, {"--duration 1e+300 s is 5e+302 control cycles; at most 1e7 cycles"});
  r = hitask("run " + quoted(stack) + " --out " + quoted((stack / "out").string()));
  EXPECT_EQ(r.code, 1) << r.out;
  expect_contains(r.err,
                  {"--out: cannot create the output directory '" + (stack / "out").string()});
  EXPECT_EQ(r.out.find("tasks (final sigma"), std::string::npos) << "reported after the run";
  const fs::path in_file = write("long.yaml", replaced(kStack, "duration: 0.2", "duration: 1e12"));
  r = hitask("run " + quoted(in_file) + " --out " + quoted(path("out")));
  EXPECT_EQ(r.code, 1) << r.out;
  expect_contains(r.err, {in_file.string() + ":11:", "simulation.duration: 1e+12 s is"});
}

TEST_F(Cli, SetupWarningsGoToStderrAndTheRunGoesOn) {
  // Joint 1 starts at 130 deg and joint 2 is sent to 125 deg, both beyond the 120 deg limit; a
  // second task asks for a point 2.1 m from the base (the LBR IV reaches about 1.2 m).
  const std::string text =
      replaced(replaced(kStack, "[10, 20, 0, -30, 0, 40, 0]", "[130, 20, 0, -30, 0, 40, 0]"),
               "[0, 30, 0, -60, 0, 45, 0]", "[0, 125, 0, -60, 0, 45, 0]");
  const std::string with_pose = replaced(text, "simulation:\n",
                                         "  - type: cartesian_pose\n"     // 10
                                         "    name: far\n"                // 11
                                         "    axes: [x, y, z]\n"          // 12
                                         "    target: [2.0, 0.5, 0.3]\n"  // 13
                                         "    gain: 1\n"                  // 14
                                         "simulation:\n");                // 15
  const fs::path stack = write("stack.yaml", with_pose);
  const Result r = hitask("run " + quoted(stack) + " --duration 0.02 --out " + quoted(path("out")));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string file = stack.string();
  expect_contains(r.err,
                  {"warning: " + file + ":17:20: simulation.start_pose_deg: joint 1",
                   "starts at 130 deg, outside its position range [-120, 120] deg",
                   "warning: " + file +
                       ":8:17: task 1 'home' (joint_position): field "
                       "'target_deg': joint 2",
                   "125 deg is outside its position range [-120, 120] deg",
                   "warning: " + file +
                       ":13:13: task 2 'far' (cartesian_pose): field "
                       "'target'",
                   "x = 2, y = 0.5, z = 0.3 m lies at least 2.08", "beyond the arm's reach"});
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << "warnings belong on stderr";
  expect_contains(r.out, {"wrote"});
}

TEST_F(Cli, ReplayOfAnEmptyOrBlankFileIsAnError) {
  for (const std::string& text : {std::string(), std::string("\n   \n\t\n")}) {
    const fs::path file = write("empty.jsonl", text);
    const Result r = hitask("replay " + quoted(file) + " --solver active_set");
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    expect_contains(r.err, {file.string() + ": no QP records"});
    EXPECT_EQ(r.out.find("levels 0--1"), std::string::npos) << r.out;
  }
}

TEST_F(Cli, ReplayChecksSolversAndOutputsBeforeTheFirstReplay) {
  const fs::path file = write("qps.jsonl", kRecord);
  const auto expect_early_error = [&](const std::string& args, const std::string& message) {
    const Result r = hitask("replay " + quoted(file) + " --solver active_set " + args);
    EXPECT_EQ(r.code, 1) << args << ": " << r.err;
    expect_contains(r.err, {message});
    EXPECT_EQ(r.err.find("replaying with"), std::string::npos) << args << ": " << r.err;
  };
  expect_early_error("--solver bogus", "--solver: unknown backend 'bogus', expected one of:");
  expect_early_error("--solver ''", "--solver: expected a backend name (one of: active_set");
  expect_early_error("--write-solutions /nonexistent-dir/x.jsonl",
                     "--write-solutions: cannot write '/nonexistent-dir/x.jsonl'");
  expect_early_error("--cycle-times /nonexistent-dir/t.tsv",
                     "--cycle-times: cannot write '/nonexistent-dir/t.tsv'");
  expect_early_error("--budget-us 0", "--budget-us must be > 0 and <= 1e12, got 0");
  expect_early_error("--budget-us nan", "--budget-us must be a finite number");
  expect_early_error("--max-cycles -1", "--max-cycles must be >= 0, got -1");
}

TEST_F(Cli, ReplayWithAGivenBudgetSucceeds) {
  const fs::path file = write("qps.jsonl", kRecord);
  const Result r = hitask("replay " + quoted(file) + " --solver active_set --budget-us 500 " +
                          "--cycle-times " + quoted(path("t.tsv")));
  ASSERT_EQ(r.code, 0) << r.err;
  expect_contains(r.out, {"1 QPs in 1 cycles", "budget 500.0 us"});
  expect_contains(read_file(path("t.tsv")), {"solver\tcycle\tns\n", "active_set\t0\t"});
}

TEST_F(Cli, RunSaysWhyATaskIsNotMetAndWritesSummaryJson) {
  const fs::path stack = write("stack.yaml", kStack);
  Result r = hitask("run " + quoted(stack) + " --out " + quoted(path("out")));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  // 0.2 s are far too short to reach the target: the task is never in band.
  expect_contains(r.out, {"why tasks are not met",
                          "home (level 1), unmet in 100 of 100 cycles:", "summary.json"});
  const std::string summary = read_file(path("out") / "summary.json");
  expect_contains(summary, {"\"format\": 1", "\"name\": \"home\"", "\"blockers\": [",
                            "\"diagnosis\": true", "\"latency_us\""});
  expect_contains(read_file(path("out") / "run.csv"), {",home.blocker,home.blocker_share"});

  r = hitask("run " + quoted(stack) + " --no-diagnosis --out " + quoted(path("plain")));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(r.out.find("why tasks are not met"), std::string::npos) << r.out;
  expect_contains(read_file(path("plain") / "summary.json"), {"\"diagnosis\": false"});
}

TEST_F(Cli, ReplayExplainsARecordedCycleAndRefusesWhatItCannotExplain) {
  const fs::path stack = write("stack.yaml", kStack);
  const fs::path qps = path("qps.jsonl");
  Result r = hitask("run " + quoted(stack) + " --record-qps " + quoted(qps) + " --out " +
                    quoted(path("out")));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  r = hitask("replay " + quoted(qps) + " --explain 40");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expect_contains(r.out, {"cycle 40 of", "home (level 1), |s| = ", "recovered if removed",
                          "regularization rho"});
  EXPECT_EQ(r.err.find("replaying with"), std::string::npos) << r.err;

  r = hitask("replay " + quoted(qps) + " --explain 5000");
  EXPECT_EQ(r.code, 1) << r.out;
  expect_contains(r.err, {"--explain: cycle 5000 is not in", "(its cycles run from 0 to 99)"});
  r = hitask("replay " + quoted(qps) + " --explain -1");
  EXPECT_EQ(r.code, 1) << r.out;
  expect_contains(r.err, {"--explain must be >= 0, got -1"});
  const fs::path old = write("old.jsonl", kRecord);
  r = hitask("replay " + quoted(old) + " --explain 0");
  EXPECT_EQ(r.code, 1) << r.out;
  expect_contains(r.err,
                  {old.string() + ":1: --explain needs the row origins of recording format 2"});
}

TEST_F(Cli, RobotRejectsNonFiniteNumbers) {
  Result r = hitask("robot info lbr4 --tool 0 nan 0");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  expect_contains(r.err, {"--tool must be finite numbers, got 'nan' (entry 2)"});

  r = hitask("robot fk lbr4 0 0 0 0 0 0 0 --tool-rpy 0 0 inf");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  expect_contains(r.err, {"--tool-rpy must be finite numbers, got 'inf' (entry 3)"});

  r = hitask("robot fk lbr4 0 0 nan 0 0 0 0");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  expect_contains(r.err, {"entry 3", "is not finite"});

  r = hitask("robot fk lbr4 0 0 0 0 0 0 0 --tool 0 0 0.1");
  EXPECT_EQ(r.code, 0) << r.err;
  expect_contains(r.out, {"position [m]"});
}

}  // namespace
