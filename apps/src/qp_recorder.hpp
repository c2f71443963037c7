// QP recording: a backend decorator that hands every problem and its solution to a sink (e.g. the
// QpJsonlWriter of qp_recording.hpp). Recording allocates and does I/O, so it is for analysis
// runs only, never for a real-time loop.
#pragma once

#include <cstdint>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "hitask/core/qp_backend.hpp"
#include "qp_recording.hpp"

namespace hitask::app {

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
  bool takes_sparse() const noexcept override { return inner_->takes_sparse(); }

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

}  // namespace hitask::app
