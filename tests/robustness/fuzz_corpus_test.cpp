// Copyright (c) hitask contributors. BSD-3-Clause.
// Runs the fuzz-target bodies (fuzz/*_target.cpp) without libFuzzer: over each target's seed
// corpus (fuzz/corpus/<target>), over every input a fuzzer found and that is kept as a regression
// input (tests/robustness/data/<target>), and over a fixed set of pseudo-random inputs. A
// violated property throws PropertyViolation with its description; a crash fails the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "fuzz_check.hpp"

namespace hitask::fuzz {
namespace {

using Target = int (*)(const std::uint8_t*, std::size_t);

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Feeds every regular file of `dir` (sorted, hidden files skipped) to `target`; returns how many.
int run_directory(Target target, const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir))
    return 0;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().filename().string()[0] != '.')
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const std::vector<std::uint8_t> bytes = read_bytes(file);
    EXPECT_NO_THROW(target(bytes.data(), bytes.size()));
  }
  return static_cast<int>(files.size());
}

class FuzzCorpus : public ::testing::Test {
 protected:
  void SetUp() override { set_throw_on_violation(true); }
  void TearDown() override { set_throw_on_violation(false); }
};

const std::filesystem::path kCorpus = HITASK_FUZZ_CORPUS_DIR;
const std::filesystem::path kRegressions = HITASK_ROBUSTNESS_DATA_DIR;

TEST_F(FuzzCorpus, QpSolverSeedsAndRegressions) {
  EXPECT_GE(run_directory(qp_solver_one_input, kCorpus / "qp_solver"), 8);
  run_directory(qp_solver_one_input, kRegressions / "qp_solver");
}

/// The deterministic pseudo-random solver input number k (random lengths and bytes, biased
/// towards the special-value codes).
std::vector<std::uint8_t> pseudo_random_qp_input(int k) {
  std::mt19937 rng(20261213u + static_cast<unsigned>(k));
  std::uniform_int_distribution<int> length(3, 400);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> special(200, 209);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(length(rng)));
  for (auto& b : bytes)
    b = static_cast<std::uint8_t>(byte(rng) < 20 ? special(rng) : byte(rng) % 200);
  bytes[2] = static_cast<std::uint8_t>(byte(rng));  // mode bits
  return bytes;
}

TEST_F(FuzzCorpus, QpSolverPseudoRandomInputs) {
  // A deterministic sweep so every CI build exercises the solver target beyond the seeds.
  std::vector<int> violations;
  for (int k = 0; k < 3000; ++k) {
    const std::vector<std::uint8_t> bytes = pseudo_random_qp_input(k);
    try {
      qp_solver_one_input(bytes.data(), bytes.size());
    } catch (const PropertyViolation& e) {
      violations.push_back(k);
      if (const char* dump = std::getenv("HITASK_FUZZ_DUMP_DIR")) {  // to keep them as files
        std::ofstream out(std::filesystem::path(dump) / ("sweep_" + std::to_string(k)),
                          std::ios::binary);
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
      }
      ADD_FAILURE() << "pseudo-random input " << k << ": " << e.what();
    }
  }
  EXPECT_TRUE(violations.empty()) << violations.size() << " of 3000 inputs violate a property";
}

TEST_F(FuzzCorpus, DISABLED_OpenFindings) {
  // Inputs that still violate a property (docs/robustness.md, open findings). Run with
  // --gtest_also_run_disabled_tests to reproduce; move a file to data/<target>/ once fixed.
  run_directory(qp_solver_one_input, kRegressions / "open" / "qp_solver");
  run_directory(task_stack_one_input, kRegressions / "open" / "task_stack");
#ifdef HITASK_HAVE_QP_REPLAY
  run_directory(qp_replay_one_input, kRegressions / "open" / "qp_replay");
#endif
}

TEST_F(FuzzCorpus, TaskStackSeedsAndRegressions) {
  EXPECT_GE(run_directory(task_stack_one_input, kCorpus / "task_stack"), 5);
  run_directory(task_stack_one_input, kRegressions / "task_stack");
}

TEST_F(FuzzCorpus, TaskStackTruncations) {
  // Every prefix of a shipped scenario (at line granularity) loads or fails with a FileError.
  const std::vector<std::uint8_t> full =
      read_bytes(kCorpus / "task_stack" / "table2_point_to_point.yaml");
  ASSERT_FALSE(full.empty());
  for (std::size_t end = 0; end <= full.size(); ++end) {
    if (end != full.size() && full[end] != '\n' && end % 7 != 0)
      continue;
    SCOPED_TRACE("prefix of " + std::to_string(end) + " bytes");
    ASSERT_NO_THROW(task_stack_one_input(full.data(), end));
  }
}

#ifdef HITASK_HAVE_QP_REPLAY
TEST_F(FuzzCorpus, QpReplaySeedsAndRegressions) {
  EXPECT_GE(run_directory(qp_replay_one_input, kCorpus / "qp_replay"), 4);
  run_directory(qp_replay_one_input, kRegressions / "qp_replay");
}

TEST_F(FuzzCorpus, QpReplayTruncations) {
  const std::vector<std::uint8_t> full = read_bytes(kCorpus / "qp_replay" / "small.jsonl");
  ASSERT_FALSE(full.empty());
  for (std::size_t end = 0; end <= full.size(); ++end) {
    SCOPED_TRACE("prefix of " + std::to_string(end) + " bytes");
    ASSERT_NO_THROW(qp_replay_one_input(full.data(), end));
  }
}
#endif

}  // namespace
}  // namespace hitask::fuzz
