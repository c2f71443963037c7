// Copyright (c) hitask contributors. BSD-3-Clause.
#include "hitask/tasks/parameters.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>
#include <sstream>
#include <utility>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"
#include "hitask/core/task.hpp"

namespace hitask {

namespace {

std::string format_number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

std::string SourceLocation::str() const {
  std::ostringstream out;
  out << (file.empty() ? std::string_view("<input>") : std::string_view(file));
  if (line > 0) {
    out << ':' << line;
    if (column > 0)
      out << ':' << column;
  }
  return out.str();
}

ParameterValue ParameterValue::number(double v, SourceLocation at) {
  ParameterValue p;
  p.kind = Kind::numbers;
  p.scalar = true;
  p.numbers = {v};
  p.location = std::move(at);
  return p;
}

ParameterValue ParameterValue::list(std::vector<double> v, SourceLocation at) {
  ParameterValue p;
  p.kind = Kind::numbers;
  p.numbers = std::move(v);
  p.location = std::move(at);
  return p;
}

ParameterValue ParameterValue::word(std::string w, SourceLocation at) {
  ParameterValue p;
  p.kind = Kind::words;
  p.scalar = true;
  p.words = {std::move(w)};
  p.location = std::move(at);
  return p;
}

ParameterValue ParameterValue::word_list(std::vector<std::string> w, SourceLocation at) {
  ParameterValue p;
  p.kind = Kind::words;
  p.words = std::move(w);
  p.location = std::move(at);
  return p;
}

ParameterValue ParameterValue::matrix(const Eigen::MatrixXd& m, SourceLocation at) {
  ParameterValue p;
  p.kind = Kind::matrix;
  p.rows = static_cast<int>(m.rows());
  p.cols = static_cast<int>(m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      p.numbers.push_back(m(i, j));
  }
  p.location = std::move(at);
  return p;
}

std::string ParameterValue::describe() const {
  switch (kind) {
    case Kind::numbers:
      if (scalar)
        return "the number " + format_number(numbers.front());
      return "a list of " + std::to_string(numbers.size()) + " numbers";
    case Kind::words: {
      // YAML reads inf and nan as words: its infinity is .inf.
      std::string hint;
      for (const std::string& w : words) {
        std::string lower;
        for (char c : w)
          lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (lower == "inf" || lower == "+inf" || lower == "-inf" || lower == "infinity" ||
            lower == "-infinity" || lower == "nan") {
          hint = " (YAML writes infinity as .inf or -.inf; NaN is never valid)";
        }
      }
      if (scalar)
        return "the word '" + words.front() + "'" + hint;
      return "a list of " + std::to_string(words.size()) + " words" + hint;
    }
    case Kind::matrix:
      return "a " + std::to_string(rows) + " x " + std::to_string(cols) + " matrix";
  }
  return "a value";
}

TaskParameters::TaskParameters(std::string type, std::string name, int index, SourceLocation at)
    : type_(std::move(type)), name_(std::move(name)), index_(index), location_(std::move(at)) {}

void TaskParameters::set(std::string key, ParameterValue value) {
  values_.insert_or_assign(std::move(key), std::move(value));
}

bool TaskParameters::has(std::string_view key) const {
  return values_.find(key) != values_.end();
}

const ParameterValue& TaskParameters::value(std::string_view key) const {
  const auto it = values_.find(key);
  if (it == values_.end())
    fail("missing required field '" + std::string(key) + "'");
  used_.emplace(key);
  return it->second;
}

std::string TaskParameters::describe() const {
  return "task " + std::to_string(index_) + " '" + name_ + "' (" + type_ + ")";
}

void TaskParameters::fail(std::string_view key, const std::string& message) const {
  const auto it = values_.find(key);
  const SourceLocation& at = it != values_.end() ? it->second.location : location_;
  throw FileError(at, describe() + ": field '" + std::string(key) + "': " + message);
}

void TaskParameters::fail(const std::string& message) const {
  throw FileError(location_, describe() + ": " + message);
}

double TaskParameters::number(std::string_view key) const {
  const ParameterValue& v = value(key);
  if (v.kind != ParameterValue::Kind::numbers || !v.scalar) {
    fail(key, "expected a number, got " + v.describe());
  }
  if (!std::isfinite(v.numbers.front()))
    fail(key, "expected a finite number, got " + v.describe());
  return v.numbers.front();
}

Eigen::VectorXd TaskParameters::vector(std::string_view key, int size, bool allow_infinite) const {
  const ParameterValue& v = value(key);
  const std::string expected =
      size >= 0
          ? (size == 1 ? std::string("a number")
                       : "a list of " + std::to_string(size) + " numbers (or one number for all)")
          : std::string("a number or a list of numbers");
  if (v.kind != ParameterValue::Kind::numbers || v.numbers.empty()) {
    fail(key, "expected " + expected + ", got " + v.describe());
  }
  Eigen::VectorXd out;
  if (v.scalar && size >= 0) {
    out = Eigen::VectorXd::Constant(size, v.numbers.front());
  } else {
    if (size >= 0 && static_cast<int>(v.numbers.size()) != size) {
      fail(key, "expected " + expected + ", got " + v.describe());
    }
    out = Eigen::Map<const Eigen::VectorXd>(v.numbers.data(),
                                            static_cast<Eigen::Index>(v.numbers.size()));
  }
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    if (std::isnan(out(i)))
      fail(key, "entry " + std::to_string(i + 1) + " is NaN");
    if (!allow_infinite && std::isinf(out(i))) {
      fail(key, "entry " + std::to_string(i + 1) + " must be finite, got " + format_number(out(i)));
    }
  }
  return out;
}

Eigen::MatrixXd TaskParameters::matrix(std::string_view key, int rows, int cols) const {
  const ParameterValue& v = value(key);
  Eigen::MatrixXd out;
  if (v.kind == ParameterValue::Kind::matrix) {
    out.resize(v.rows, v.cols);
    for (int i = 0; i < v.rows; ++i) {
      for (int j = 0; j < v.cols; ++j)
        out(i, j) = v.numbers[static_cast<std::size_t>(i * v.cols + j)];
    }
  } else if (v.kind == ParameterValue::Kind::numbers && !v.scalar && !v.numbers.empty()) {
    out = Eigen::Map<const Eigen::MatrixXd>(v.numbers.data(), 1,
                                            static_cast<Eigen::Index>(v.numbers.size()));
  } else {
    fail(key, "expected a matrix (a list of rows, each a list of numbers), got " + v.describe());
  }
  const bool rows_ok = rows < 0 || out.rows() == rows;
  const bool cols_ok = cols < 0 || out.cols() == cols;
  if (!rows_ok || !cols_ok) {
    fail(key, "expected a " + (rows < 0 ? std::string("m") : std::to_string(rows)) + " x " +
                  (cols < 0 ? std::string("n") : std::to_string(cols)) + " matrix, got a " +
                  std::to_string(out.rows()) + " x " + std::to_string(out.cols()) + " matrix");
  }
  if (!out.allFinite())
    fail(key, "matrix entries must be finite numbers (no NaN or inf)");
  return out;
}

std::string TaskParameters::word(std::string_view key) const {
  const ParameterValue& v = value(key);
  if (v.kind != ParameterValue::Kind::words || !v.scalar) {
    fail(key, "expected a word, got " + v.describe());
  }
  return v.words.front();
}

std::vector<std::string> TaskParameters::words(std::string_view key) const {
  const ParameterValue& v = value(key);
  if (v.kind != ParameterValue::Kind::words || v.words.empty()) {
    fail(key, "expected a word or a list of words, got " + v.describe());
  }
  return v.words;
}

std::vector<std::string> TaskParameters::unused() const {
  std::vector<std::string> out;
  for (const auto& [key, value] : values_) {
    if (!used_.contains(key))
      out.push_back(key);
  }
  return out;
}

void TaskParameters::mark_used(std::string_view key) const {
  used_.emplace(key);
}

std::vector<std::string> TaskParameters::keys() const {
  std::vector<std::string> out;
  for (const auto& [key, value] : values_)
    out.push_back(key);
  return out;
}

std::span<const std::string_view> cartesian_axis_names() {
  static constexpr std::array<std::string_view, 6> kNames{"x", "y", "z", "rx", "ry", "rz"};
  return kNames;
}

namespace {

std::string join(std::span<const std::string_view> names) {
  std::string out;
  for (std::string_view n : names) {
    if (!out.empty())
      out += ", ";
    out += n;
  }
  return out;
}

Eigen::MatrixXd read_subspace(const Task& task, const TaskParameters& p,
                              std::span<const std::string_view> axis_names,
                              std::span<const std::string> joint_names) {
  const int full = task.full_dimension();
  const bool joint_space = axis_names.empty();
  const char* select_key = joint_space ? "joints" : "axes";
  const int given = static_cast<int>(p.has(select_key)) + static_cast<int>(p.has("subspace"));
  if (!joint_space && p.has("joints")) {
    p.fail("joints", "this task type selects rows with 'axes' (" + join(axis_names) + ")");
  }
  if (joint_space && p.has("axes")) {
    p.fail("axes",
           "this task type is in joint space: select rows with 'joints' (1-based joint "
           "indices or joint names)");
  }
  if (given > 1) {
    p.fail("subspace", std::string("give either '") + select_key + "' or 'subspace', not both");
  }
  if (p.has("subspace"))
    return p.matrix("subspace", -1, full);
  if (!p.has(select_key))
    return Eigen::MatrixXd::Identity(full, full);

  std::vector<int> rows;
  if (joint_space && p.value("joints").kind == ParameterValue::Kind::words) {
    std::string known;
    for (const std::string& name : joint_names)
      known += (known.empty() ? "" : ", ") + name;
    for (const std::string& w : p.words("joints")) {
      const auto it = std::find(joint_names.begin(), joint_names.end(), w);
      if (it == joint_names.end()) {
        p.fail("joints", joint_names.empty()
                             ? "joint names need the robot model; give 1-based joint indices"
                             : "unknown joint '" + w + "', expected one of " + known);
      }
      rows.push_back(static_cast<int>(it - joint_names.begin()));
    }
  } else if (joint_space) {
    const Eigen::VectorXd j = p.vector("joints");
    for (Eigen::Index i = 0; i < j.size(); ++i) {
      const double v = j(i);
      if (v != std::floor(v) || v < 1 || v > full) {
        p.fail("joints", "expected joint indices between 1 and " + std::to_string(full) + ", got " +
                             format_number(v));
      }
      rows.push_back(static_cast<int>(v) - 1);
    }
  } else {
    for (const std::string& w : p.words("axes")) {
      const auto it = std::find(axis_names.begin(), axis_names.end(), w);
      if (it == axis_names.end()) {
        p.fail("axes", "unknown axis '" + w + "', expected one of " + join(axis_names));
      }
      rows.push_back(static_cast<int>(it - axis_names.begin()));
    }
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (rows[i] == rows[k])
        p.fail(select_key, "row " + std::to_string(rows[i] + 1) + " selected twice");
    }
  }
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), full);
  for (std::size_t i = 0; i < rows.size(); ++i)
    S(static_cast<Eigen::Index>(i), rows[i]) = 1.0;
  return S;
}

}  // namespace

void apply_common_parameters(Task& task, const TaskParameters& p,
                             std::span<const std::string_view> axis_names, bool allow_degrees,
                             std::span<const std::string> joint_names) {
  const Eigen::MatrixXd S = read_subspace(task, p, axis_names, joint_names);
  try {
    task.set_subspace(S);
  } catch (const InvalidArgument& e) {
    const char* key = p.has("subspace") ? "subspace" : (axis_names.empty() ? "joints" : "axes");
    std::string what = e.what();
    const std::string own = "task '" + task.name() + "': ";
    if (what.rfind(own, 0) == 0)
      what = what.substr(own.size());
    p.fail(key, what);
  }
  const int m = task.rows();

  // Bounds: target | min/max, each optionally in degrees.
  const auto pick = [&](const char* base, std::string& key, double& scale) {
    const std::string deg = std::string(base) + "_deg";
    const bool rad_given = p.has(base);
    const bool deg_given = p.has(deg);
    if (deg_given && !allow_degrees) {
      p.fail(deg, "degrees are accepted only by joint_position tasks; give '" + std::string(base) +
                      "' in SI units");
    }
    if (rad_given && deg_given)
      p.fail(deg, "give either '" + std::string(base) + "' or '" + deg + "'");
    key = deg_given ? deg : std::string(base);
    scale = deg_given ? std::numbers::pi / 180.0 : 1.0;
    return rad_given || deg_given;
  };
  std::string target_key, min_key, max_key;
  double target_scale = 1, min_scale = 1, max_scale = 1;
  const bool has_target = pick("target", target_key, target_scale);
  const bool has_min = pick("min", min_key, min_scale);
  const bool has_max = pick("max", max_key, max_scale);
  Eigen::VectorXd lo, hi;
  if (has_target) {
    if (has_min || has_max) {
      p.fail(has_min ? min_key : max_key, "give either 'target' or 'min'/'max', not both");
    }
    lo = target_scale * p.vector(target_key, m);
    hi = lo;
  } else if (has_min || has_max) {
    lo = has_min ? Eigen::VectorXd(min_scale * p.vector(min_key, m, true))
                 : Eigen::VectorXd::Constant(m, -kInfinity);
    hi = has_max ? Eigen::VectorXd(max_scale * p.vector(max_key, m, true))
                 : Eigen::VectorXd::Constant(m, kInfinity);
    for (int i = 0; i < m; ++i) {
      if (lo(i) == kInfinity)
        p.fail(min_key, "row " + std::to_string(i + 1) + ": min must not be +inf");
      if (hi(i) == -kInfinity)
        p.fail(max_key, "row " + std::to_string(i + 1) + ": max must not be -inf");
      if (lo(i) > hi(i)) {
        p.fail(min_key, "row " + std::to_string(i + 1) + ": min (" + format_number(lo(i)) +
                            ") is greater than max (" + format_number(hi(i)) + ")");
      }
    }
  } else {
    p.fail("missing bounds: expected 'target' or 'min'/'max'");
  }
  task.set_bounds(lo, hi);

  if (!p.has("gain"))
    p.fail("missing required field 'gain' (Lambda, 1/s)");
  const Eigen::VectorXd gain = p.vector("gain", m);
  for (int i = 0; i < m; ++i) {
    if (!(gain(i) > 0.0)) {
      p.fail("gain", "row " + std::to_string(i + 1) + ": expected a positive gain (1/s), got " +
                         format_number(gain(i)));
    }
  }
  task.set_gain(gain);
}

}  // namespace hitask
