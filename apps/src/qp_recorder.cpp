#include "qp_recorder.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "hitask/core/error.hpp"

namespace hitask::app {

RecordingBackend::RecordingBackend(std::unique_ptr<QpBackend> inner, Sink sink)
    : inner_(std::move(inner)), sink_(std::move(sink)) {}

QpStatus RecordingBackend::solve(const QpProblem& problem, QpSolution& solution,
                                 const ActiveSet* warm_start) noexcept {
  const auto start = std::chrono::steady_clock::now();
  const QpStatus status = inner_->solve(problem, solution, warm_start);
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start)
          .count();
  const bool retry = pending_ && warm_start == nullptr && pending_problem_.dims() == problem.dims();
  if (pending_ && !retry)
    flush_pending();
  pending_ = false;
  if (warm_start != nullptr && !is_usable(status)) {
    pending_problem_ = problem;
    pending_solution_ = solution;
    pending_ns_ = ns;
    pending_ = true;
    return status;
  }
  emit({cycle_, level_, &problem, &solution, inner_->name(), ns, retry});
  ++level_;
  return status;
}

void RecordingBackend::emit(const RecordedQp& record) noexcept {
  try {
    sink_(record);
  } catch (...) {
    // A failing sink must not change the control result; the writer reports its own errors.
  }
}

void RecordingBackend::flush_pending() noexcept {
  if (!pending_)
    return;
  pending_ = false;
  emit({cycle_, level_, &pending_problem_, &pending_solution_, inner_->name(), pending_ns_, false});
  ++level_;
}

}  // namespace hitask::app
