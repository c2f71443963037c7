#include "qp_recording.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"
#include "hitask/core/qp_check.hpp"

namespace hitask::app {

namespace {

using json = nlohmann::json;

class LineError {
 public:
  LineError(std::string_view source, int line) : source_(source), line_(line) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidArgument(std::string(source_) + ":" + std::to_string(line_) + ": " + what);
  }
  [[noreturn]] void field(std::string_view name, const std::string& what) const {
    fail("field '" + std::string(name) + "': " + what);
  }

 private:
  std::string_view source_;
  int line_;
};

std::string type_name(const json& j) {
  if (j.is_null())
    return "null";
  if (j.is_boolean())
    return "a boolean";
  if (j.is_number())
    return "a number";
  if (j.is_string())
    return "a string";
  if (j.is_array())
    return "an array";
  return "an object";
}

const json& require(const json& obj, std::string_view name, const LineError& err) {
  const auto it = obj.find(name);
  if (it == obj.end())
    err.fail("missing field '" + std::string(name) + "'");
  return *it;
}

long integer_field(const json& value, std::string_view name, long min, const LineError& err) {
  if (!value.is_number_integer())
    err.field(name, "expected an integer, got " + type_name(value) + " " + value.dump());
  long v = 0;
  if (value.is_number_unsigned()) {
    const auto u = value.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<long>::max()))
      err.field(name, "value " + value.dump() + " is too large");
    v = static_cast<long>(u);
  } else {
    v = value.get<long>();
  }
  if (v < min)
    err.field(name, "expected an integer >= " + std::to_string(min) + ", got " + value.dump());
  return v;
}

// Reads a numeric array of exactly `expected` entries. `null_value` is what null stands for;
// nullopt means null is not allowed.
void number_array(const json& obj, std::string_view name, long expected,
                  const std::string& size_text, std::optional<double> null_value,
                  const LineError& err, double* out) {
  const json& a = require(obj, name, err);
  if (!a.is_array())
    err.field(name, "expected an array, got " + type_name(a));
  if (static_cast<long>(a.size()) != expected) {
    err.field(name, "expected " + std::to_string(expected) + " entries (" + size_text + "), got " +
                        std::to_string(a.size()));
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    const json& e = a[i];
    if (e.is_number()) {
      out[i] = e.get<double>();
    } else if (e.is_null() && null_value) {
      out[i] = *null_value;
    } else {
      err.field(name, "entry " + std::to_string(i) + " is " + type_name(e) + ", expected a number" +
                          (null_value ? " or null" : ""));
    }
  }
}

std::optional<QpStatus> status_from_name(std::string_view name) {
  for (int s = 0; s < kStatusCount; ++s) {
    if (to_string(static_cast<QpStatus>(s)) == name)
      return static_cast<QpStatus>(s);
  }
  return std::nullopt;
}

std::string_view defect_fields(DefectKind kind) {
  switch (kind) {
    case DefectKind::nonfinite_H:
    case DefectKind::asymmetric_H:
    case DefectKind::out_of_range_H:
      return "H";
    case DefectKind::nonfinite_g:
    case DefectKind::out_of_range_g:
      return "g";
    case DefectKind::nonfinite_C:
    case DefectKind::out_of_range_C:
      return "C";
    case DefectKind::invalid_row_bound:
    case DefectKind::crossed_row_bounds:
    case DefectKind::out_of_range_row_bound:
      return "lbC/ubC";
    case DefectKind::invalid_bound:
    case DefectKind::crossed_bounds:
    case DefectKind::out_of_range_bound:
      return "lb/ub";
    case DefectKind::form_not_taken:
      return "H/C";
    default:
      return "?";
  }
}

const json& array_field(const json& obj, std::string_view name, long size, const LineError& err) {
  const json& a = require(obj, name, err);
  if (!a.is_array())
    err.field(name, "expected an array, got " + type_name(a));
  if (size >= 0 && static_cast<long>(a.size()) != size) {
    err.field(name,
              "expected " + std::to_string(size) + " entries, got " + std::to_string(a.size()));
  }
  return a;
}

std::vector<std::string> string_list(const json& a, std::string_view name, const LineError& err) {
  std::vector<std::string> out;
  for (const json& e : a) {
    if (!e.is_string())
      err.field(name, "expected strings, got " + type_name(e));
    out.push_back(e.get<std::string>());
  }
  return out;
}

// The format 2 fields: row origins and bound sources against the record's n and m, names.
LevelOrigins parse_origins(const json& obj, long n, long m, const LineError& err) {
  LevelOrigins o;
  o.dof = static_cast<int>(integer_field(require(obj, "dof", err), "dof", 1, err));
  if (o.dof > n)
    err.field("dof", "value " + std::to_string(o.dof) + " is larger than n = " + std::to_string(n));
  o.own_rows = static_cast<int>(integer_field(require(obj, "own_rows", err), "own_rows", 0, err));
  const int level = static_cast<int>(obj.at("level").get<long>());
  for (const json& t : array_field(obj, "tasks", -1, err)) {
    if (!t.is_array())
      err.field("tasks", "expected one array of task names per level, got " + type_name(t));
    o.tasks.push_back(string_list(t, "tasks", err));
  }
  if (level >= static_cast<int>(o.tasks.size())) {
    err.field("tasks", "names " + std::to_string(o.tasks.size()) + " levels, the record is level " +
                           std::to_string(level));
  }
  o.joints = string_list(array_field(obj, "joints", o.dof, err), "joints", err);
  long index = 0;
  for (const json& e : array_field(obj, "row_origin", m, err)) {
    const std::string where = "entry " + std::to_string(index++);
    if (!e.is_array() || e.size() != 2 || !e[0].is_number_integer() || !e[1].is_number_integer())
      err.field("row_origin", where + ": expected [level, task] or [-1, joint]");
    const int l = e[0].get<int>();
    const int i = e[1].get<int>();
    if (l == -1) {
      if (i < 0 || i >= o.dof)
        err.field("row_origin", where + ": joint " + std::to_string(i) + " out of range");
      o.rows.push_back({BlockerKind::joint_torque, -1, i});
      continue;
    }
    if (l < 0 || l > level || i < 0 ||
        i >= static_cast<int>(o.tasks[static_cast<std::size_t>(l)].size())) {
      err.field("row_origin", where + ": [" + std::to_string(l) + ", " + std::to_string(i) +
                                  "] names no task of this or a higher level");
    }
    o.rows.push_back({l == level ? BlockerKind::same_level_task : BlockerKind::higher_task, l, i});
  }
  for (const auto& [name, out] :
       {std::pair{"lower_source", &o.lower_source}, std::pair{"upper_source", &o.upper_source}}) {
    for (const std::string& s : string_list(array_field(obj, name, o.dof, err), name, err)) {
      BoundSource source{};
      if (!bound_source_from_name(s, source)) {
        err.field(name, "unknown limit \"" + s +
                            "\", expected position, velocity, acceleration, torque or none");
      }
      out->push_back(source);
    }
  }
  return o;
}

}  // namespace

QpRecord parse_qp_record(std::string_view text, int line, std::string_view source) {
  const LineError err(source, line);
  json obj;
  try {
    obj = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    err.fail(std::string("not valid JSON: ") + e.what());
  } catch (const json::exception& e) {  // e.g. out_of_range for a number beyond double (1e400)
    err.fail(std::string("not valid JSON (a number out of the range of double?): ") + e.what());
  }
  if (!obj.is_object())
    err.fail("expected a JSON object, got " + type_name(obj));

  QpRecord r;
  r.line = line;
  r.cycle = integer_field(require(obj, "cycle", err), "cycle", 0, err);
  r.level = static_cast<int>(integer_field(require(obj, "level", err), "level", 0, err));
  // Sizes are capped so that a wrong n or m cannot ask for absurd storage; the arrays must
  // have the matching lengths anyway.
  constexpr long kMaxSize = 100000;
  const long n = integer_field(require(obj, "n", err), "n", 1, err);
  const long m = integer_field(require(obj, "m", err), "m", 0, err);
  if (n > kMaxSize)
    err.field("n", "value " + std::to_string(n) + " is larger than " + std::to_string(kMaxSize));
  if (m > kMaxSize)
    err.field("m", "value " + std::to_string(m) + " is larger than " + std::to_string(kMaxSize));
  for (std::string_view name : {"H", "C"}) {
    const json& a = require(obj, name, err);
    const long expected = name == "H" ? n * n : m * n;
    if (a.is_array() && static_cast<long>(a.size()) != expected) {
      err.field(name, "expected " + std::to_string(expected) + " entries (" +
                          (name == "H" ? "n x n" : "m x n") + " with n = " + std::to_string(n) +
                          ", m = " + std::to_string(m) + "), got " + std::to_string(a.size()));
    }
  }

  const QpDims dims{static_cast<int>(n), static_cast<int>(m)};
  r.problem.reserve(dims);
  QpProblem& p = r.problem;
  const std::string ns = "n = " + std::to_string(n);
  const std::string ms = "m = " + std::to_string(m);
  // Row-major in the file: read into a row-major buffer, then copy.
  std::vector<double> buffer(static_cast<std::size_t>(std::max(n * n, m * n)));
  number_array(obj, "H", n * n, "n x n with " + ns, std::nullopt, err, buffer.data());
  p.H() = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      buffer.data(), n, n);
  number_array(obj, "g", n, ns, std::nullopt, err, p.g().data());
  if (m > 0) {
    number_array(obj, "C", m * n, "m x n with " + ms + ", " + ns, std::nullopt, err, buffer.data());
    p.C() =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            buffer.data(), m, n);
  } else {
    number_array(obj, "C", 0, "m x n with " + ms, std::nullopt, err, buffer.data());
  }
  number_array(obj, "lbC", m, ms, -kInfinity, err, p.lbC().data());
  number_array(obj, "ubC", m, ms, kInfinity, err, p.ubC().data());
  number_array(obj, "lb", n, ns, -kInfinity, err, p.lb().data());
  number_array(obj, "ub", n, ns, kInfinity, err, p.ub().data());

  const ProblemDefect defect = find_defect(p);
  if (defect)
    err.field(defect_fields(defect.kind), defect.describe(p));

  if (obj.contains("x")) {
    Eigen::VectorXd x(n);
    number_array(obj, "x", n, ns, std::nullopt, err, x.data());
    r.x = std::move(x);
  }
  if (const auto it = obj.find("status"); it != obj.end()) {
    if (!it->is_string())
      err.field("status", "expected a string, got " + type_name(*it));
    r.status = status_from_name(it->get<std::string>());
    if (!r.status)
      err.field("status", "unknown status \"" + it->get<std::string>() + "\"");
  }
  if (const auto it = obj.find("solver"); it != obj.end()) {
    if (!it->is_string())
      err.field("solver", "expected a string, got " + type_name(*it));
    r.solver = it->get<std::string>();
  }
  if (const auto it = obj.find("iterations"); it != obj.end())
    r.iterations = static_cast<int>(integer_field(*it, "iterations", 0, err));
  if (const auto it = obj.find("solve_ns"); it != obj.end())
    r.solve_ns = integer_field(*it, "solve_ns", 0, err);
  if (const auto it = obj.find("format"); it != obj.end()) {
    const long format = integer_field(*it, "format", 1, err);
    if (format >= 2)
      r.origins = parse_origins(obj, n, m, err);
  }
  return r;
}

QpRecording read_qp_recording(std::istream& in, const std::string& source) {
  QpRecording rec;
  rec.source = source;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r')
      text.pop_back();
    if (text.find_first_not_of(" \t") == std::string::npos)
      continue;
    QpRecord r = parse_qp_record(text, line, source);
    if (!rec.records.empty()) {
      const QpRecord& last = rec.records.back();
      if (r.cycle < last.cycle || (r.cycle == last.cycle && r.level <= last.level)) {
        LineError(source, line)
            .fail("(cycle " + std::to_string(r.cycle) + ", level " + std::to_string(r.level) +
                  ") comes after (cycle " + std::to_string(last.cycle) + ", level " +
                  std::to_string(last.level) + ") on line " + std::to_string(last.line) +
                  "; records must be in increasing (cycle, level) order");
      }
    }
    if (rec.records.empty() || r.cycle != rec.records.back().cycle)
      ++rec.cycles;
    rec.max_dims.variables = std::max(rec.max_dims.variables, r.problem.variables());
    rec.max_dims.rows = std::max(rec.max_dims.rows, r.problem.rows());
    rec.max_level = std::max(rec.max_level, r.level);
    rec.records.push_back(std::move(r));
  }
  if (in.bad())
    throw InvalidArgument("cannot read the QP recording '" + source + "'");
  // Nothing to replay would print a summary of zero QPs with levels 0--1 and n <= 0.
  if (rec.records.empty()) {
    throw InvalidArgument(source + ": no QP records (the file is empty or holds only blank " +
                          "lines; hitask run --record-qps writes one)");
  }
  return rec;
}

QpRecording read_qp_recording(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw InvalidArgument("cannot open the QP recording '" + path + "'");
  return read_qp_recording(in, path);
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
  // The recording's format is dense: a sparse level's QP is written as its dense copy.
  QpProblem dense;
  if (r.problem->is_sparse())
    dense = r.problem->to_dense();
  const QpProblem& p = r.problem->is_sparse() ? dense : *r.problem;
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
