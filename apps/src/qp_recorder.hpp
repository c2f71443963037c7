// QP recording: a backend decorator that hands every problem and its solution to a sink, and a
// JSON Lines writer for the format of docs/qp-recording.md. Recording allocates and does I/O, so
// it is for analysis runs only, never for a real-time loop.
#pragma once

#include <cstdint>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "hitask/core/qp_backend.hpp"
#include "level_origins.hpp"

namespace hitask::app {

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

/// Forwards to `inner` and reports each solve to `sink`, numbering levels within a cycle. A
/// failed warm-started solve followed by a cold one of the same size is the resolver's retry of
/// the same level: only the retry is reported, marked warm_retry.
class RecordingBackend final : public QpBackend {
 public:
  using Sink = std::function<void(const RecordedQp&)>;
  RecordingBackend(std::unique_ptr<QpBackend> inner, Sink sink);
  ~RecordingBackend() override { flush_pending(); }
  RecordingBackend(const RecordingBackend&) = delete;
  RecordingBackend& operator=(const RecordingBackend&) = delete;

  /// Starts a new control cycle: the next solve is level 0 of `cycle`.
  void begin_cycle(long cycle) {
    flush_pending();
    cycle_ = cycle;
    level_ = 0;
  }

  std::string_view name() const noexcept override { return inner_->name(); }
  void setup(QpDims capacity, const QpOptions& options) override {
    inner_->setup(capacity, options);
  }
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start = nullptr) noexcept override;
  QpDims capacity() const noexcept override { return inner_->capacity(); }

 private:
  void emit(const RecordedQp& record) noexcept;
  void flush_pending() noexcept;

  std::unique_ptr<QpBackend> inner_;
  Sink sink_;
  long cycle_ = 0;
  int level_ = 0;
  // A failed warm-started solve, kept until we know whether a retry follows.
  bool pending_ = false;
  QpProblem pending_problem_;
  QpSolution pending_solution_;
  std::int64_t pending_ns_ = 0;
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

}  // namespace hitask::app
