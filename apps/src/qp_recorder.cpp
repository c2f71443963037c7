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

namespace {

template <class Vector>
nlohmann::json vector_json(const Vector& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (std::isfinite(v(i))) {
      out.push_back(v(i));
    } else {
      out.push_back(nullptr);  // JSON has no infinity; null means unbounded
    }
  }
  return out;
}

template <class Matrix>
nlohmann::json matrix_json(const Matrix& m) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      out.push_back(m(i, j));
  }
  return out;
}

}  // namespace

QpJsonlWriter::QpJsonlWriter(const std::string& path) : path_(path), out_(path) {
  if (!out_)
    throw InvalidArgument("cannot write the QP recording file '" + path + "'");
}

void QpJsonlWriter::write(const RecordedQp& r, const LevelOrigins* origins) {
  const QpProblem& p = *r.problem;
  nlohmann::json line;
  line["cycle"] = r.cycle;
  line["level"] = r.level;
  line["n"] = p.variables();
  line["m"] = p.rows();
  line["H"] = matrix_json(p.H());
  line["g"] = vector_json(p.g());
  line["C"] = matrix_json(p.C());
  line["lbC"] = vector_json(p.lbC());
  line["ubC"] = vector_json(p.ubC());
  line["lb"] = vector_json(p.lb());
  line["ub"] = vector_json(p.ub());
  line["x"] = vector_json(r.solution->x());
  line["status"] = std::string(to_string(r.solution->status));
  line["solver"] = std::string(r.solver);
  line["iterations"] = r.solution->iterations;
  line["solve_ns"] = r.solve_ns;
  if (r.warm_retry)
    line["warm_retry"] = true;
  if (origins != nullptr) {
    line["format"] = kRecordingFormat;
    line["dof"] = origins->dof;
    line["own_rows"] = origins->own_rows;
    nlohmann::json rows = nlohmann::json::array();
    for (const ConstraintOrigin& o : origins->rows) {
      const bool task =
          o.kind == BlockerKind::higher_task || o.kind == BlockerKind::same_level_task;
      rows.push_back({task ? o.level : -1, o.index});
    }
    line["row_origin"] = rows;
    for (const auto& [name, sources] : {std::pair{"lower_source", &origins->lower_source},
                                        std::pair{"upper_source", &origins->upper_source}}) {
      nlohmann::json list = nlohmann::json::array();
      for (BoundSource source : *sources)
        list.push_back(std::string(to_string(source)));
      line[name] = list;
    }
    line["tasks"] = origins->tasks;
    line["joints"] = origins->joints;
  }
  out_ << line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  if (!out_) {
    failed_ = true;
    throw InvalidArgument("writing the QP recording '" + path_ + "' failed after " +
                          std::to_string(records_) + " records");
  }
  ++records_;
}

QpJsonlWriter::~QpJsonlWriter() {
  out_.flush();
  if (failed_ || !out_) {
    std::cerr << "hitask: warning: the QP recording '" << path_
              << "' is incomplete: writing failed after " << records_ << " records\n";
  }
}

}  // namespace hitask::app
