// The QP recording format (JSON Lines, docs/qp-recording.md) in one place: what a line holds,
// writing it and reading it back. Recording and reading allocate and do I/O; they are for
// analysis runs, never for a real-time loop.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <fstream>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"
#include "hitask/core/qp_status.hpp"
#include "level_origins.hpp"

namespace hitask::app {

/// The format this build writes: 2 carries LevelOrigins (format 1 lines have none).
inline constexpr int kRecordingFormat = 2;

/// Number of QpStatus values; status_counts is indexed by static_cast<int>(status).
inline constexpr int kStatusCount = static_cast<int>(QpStatus::invalid_problem) + 1;

/// One recorded solve.
struct RecordedQp {
  long cycle = 0;
  int level = 0;
  const QpProblem* problem = nullptr;
  const QpSolution* solution = nullptr;
  std::string_view solver;
  std::int64_t solve_ns = 0;
  /// The resolver repeated this level cold after its warm-started solve failed; this is the
  /// repeat (the failed attempt is not recorded).
  bool warm_retry = false;
};

/// Writes one JSON object per line: cycle, level, n, m, H, g, C (row-major), lbC, ubC, lb, ub
/// (infinite bounds as null), x, status, solver, iterations, solve_ns; with origins, also the
/// format 2 fields (format, dof, own_rows, row_origin, lower_source, upper_source, tasks,
/// joints).
class QpJsonlWriter {
 public:
  explicit QpJsonlWriter(const std::string& path);  ///< throws InvalidArgument if not writable
  /// Writes one line; throws InvalidArgument if the stream has failed (e.g. disk full).
  void write(const RecordedQp& record, const LevelOrigins* origins = nullptr);
  /// Flushes; if any write failed, prints a warning naming the file to stderr, because the
  /// recording backend must swallow write errors to keep the control result unchanged.
  ~QpJsonlWriter();
  QpJsonlWriter(const QpJsonlWriter&) = delete;
  QpJsonlWriter& operator=(const QpJsonlWriter&) = delete;

  long records() const { return records_; }  ///< lines written successfully
  bool failed() const { return failed_; }

 private:
  std::string path_;
  std::ofstream out_;
  long records_ = 0;
  bool failed_ = false;
};

/// One QP of a recording, sized exactly (problem.capacity() == problem.dims()).
struct QpRecord {
  int line = 0;  ///< 1-based line number in the file
  long cycle = 0;
  int level = 0;
  QpProblem problem;
  /// The recorded solution, if the line has one ("x" present; "status" etc. may still be absent).
  std::optional<Eigen::VectorXd> x;
  std::optional<QpStatus> status;
  std::string solver;          ///< "" if absent
  int iterations = -1;         ///< -1 if absent
  std::int64_t solve_ns = -1;  ///< -1 if absent
  /// The format 2 fields (row origins, bound sources, names), if the line has "format" >= 2.
  std::optional<LevelOrigins> origins;
};

/// Parses one line of a recording. Throws InvalidArgument "<source>:<line>: ..." naming the field
/// and what is wrong (missing, not a number, wrong length for n or m, H not symmetric, a lower
/// bound above its upper bound, ...). Unknown fields are ignored.
QpRecord parse_qp_record(std::string_view text, int line, std::string_view source = "line");

/// A whole recording in file order.
struct QpRecording {
  std::string source;
  std::vector<QpRecord> records;
  QpDims max_dims;     ///< the largest n and m of any record
  long cycles = 0;     ///< number of distinct cycles
  int max_level = -1;  ///< highest level number
};

/// Reads every line (blank lines are allowed and skipped; every other line must be a valid
/// record). Records must come in increasing (cycle, level) order. Throws InvalidArgument with
/// the file name and line number on the first bad line, if the file cannot be read, or, naming
/// the file, if it holds no record at all.
QpRecording read_qp_recording(const std::string& path);
QpRecording read_qp_recording(std::istream& in, const std::string& source);

}  // namespace hitask::app
