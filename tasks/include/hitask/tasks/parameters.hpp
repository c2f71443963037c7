// Copyright (c) hitask contributors. BSD-3-Clause.
// A third-party-free view of one task's parameters as written in a task-stack file, for task
// factories (built-in and user-registered). Every accessor reports errors as
//   <file>:<line>:<column>: task <k> '<name>' (<type>): field '<key>': expected ..., got ...
#pragma once

#include <Eigen/Core>
#include <map>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hitask/core/error.hpp"

namespace hitask {

class Task;

/// Where something was written: file (or a name for in-memory text), 1-based line and column
/// (0 = unknown).
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  /// "file:line:column" (parts that are unknown are left out).
  std::string str() const;
};

/// An error in a task-stack file or in task parameters; what() starts with "file:line:column: ".
class FileError : public InvalidArgument {
 public:
  FileError(SourceLocation where, const std::string& message)
      : InvalidArgument(where.str() + ": " + message), location_(std::move(where)) {}
  const SourceLocation& location() const { return location_; }

 private:
  SourceLocation location_;
};

/// One value: a number or a list of numbers, a word or a list of words, or a matrix (a list of
/// equally long lists of numbers). `.inf`/`-.inf` are numbers; NaN is rejected when the file is
/// read.
struct ParameterValue {
  enum class Kind { numbers, words, matrix };
  Kind kind = Kind::numbers;
  bool scalar = false;             ///< written as one value, not as a list
  std::vector<double> numbers;     ///< Kind::numbers: the values; Kind::matrix: row-major
  std::vector<std::string> words;  ///< Kind::words
  int rows = 0;                    ///< Kind::matrix
  int cols = 0;                    ///< Kind::matrix
  SourceLocation location;

  static ParameterValue number(double v, SourceLocation at = {});
  static ParameterValue list(std::vector<double> v, SourceLocation at = {});
  static ParameterValue word(std::string w, SourceLocation at = {});
  static ParameterValue word_list(std::vector<std::string> w, SourceLocation at = {});
  static ParameterValue matrix(const Eigen::MatrixXd& m, SourceLocation at = {});
  /// "a number", "a list of 3 numbers", "the word 'initial'", "a 3 x 6 matrix", ...
  std::string describe() const;
};

/// The parameters of one task entry: its type and name and the remaining fields by key. The
/// typed accessors mark a key as used; the loader reports keys no factory used as errors.
class TaskParameters {
 public:
  TaskParameters() = default;
  /// `index` is the 1-based position in the stack (the priority), `at` the entry's location.
  TaskParameters(std::string type, std::string name, int index, SourceLocation at);

  const std::string& type() const { return type_; }
  const std::string& name() const { return name_; }
  int index() const { return index_; }
  const SourceLocation& location() const { return location_; }

  /// Adds or replaces a field (used by the loader and by code that builds parameters by hand).
  void set(std::string key, ParameterValue value);

  bool has(std::string_view key) const;
  /// The raw value; throws InvalidArgument if the key is missing.
  const ParameterValue& value(std::string_view key) const;

  /// A single finite number.
  double number(std::string_view key) const;
  /// A list of `size` numbers; a single number is repeated `size` times. size < 0: any length
  /// >= 1. Entries may be infinite only if allow_infinite.
  Eigen::VectorXd vector(std::string_view key, int size = -1, bool allow_infinite = false) const;
  /// A matrix of rows x cols (negative: any). A list of numbers is a 1-row matrix.
  Eigen::MatrixXd matrix(std::string_view key, int rows = -1, int cols = -1) const;
  /// A single word.
  std::string word(std::string_view key) const;
  /// A word or a list of words.
  std::vector<std::string> words(std::string_view key) const;

  /// Throws FileError "<location of key>: <prefix> field '<key>': <message>".
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;
  /// Throws FileError at the entry itself (for errors not tied to one field).
  [[noreturn]] void fail(const std::string& message) const;
  /// "task <k> '<name>' (<type>)".
  std::string describe() const;

  /// Keys no accessor has read so far, sorted.
  std::vector<std::string> unused() const;
  /// Marks a key as read without reading it.
  void mark_used(std::string_view key) const;
  /// All keys, sorted.
  std::vector<std::string> keys() const;

 private:
  std::string type_;
  std::string name_;
  int index_ = 0;
  SourceLocation location_;
  std::map<std::string, ParameterValue, std::less<>> values_;
  mutable std::set<std::string, std::less<>> used_;
};

/// Axis names of 6-row tasks (Cartesian pose and wrench), in row order: x, y, z, rx, ry, rz.
/// For a wrench, x/y/z are the force rows and rx/ry/rz the torque rows.
std::span<const std::string_view> cartesian_axis_names();

/// Reads the fields every task has and applies them to `task` (whose full dimension is fixed):
///  - subspace: `axes` (words from `axis_names`, e.g. [x, y, z]) or `joints` (1-based joint
///    indices, or joint names from `joint_names`, when axis_names is empty, i.e. joint-space
///    tasks) or `subspace` (an explicit
///    m x full matrix with orthonormal rows). At most one of them; default: all rows.
///  - bounds (in the subspace, m entries; a single number applies to every row):
///    `target` (sigma_min = sigma_max), or `min` and/or `max` (an omitted side is unbounded,
///    -inf/+inf). If allow_degrees, `target_deg`, `min_deg`, `max_deg` are accepted instead
///    (degrees, converted to rad). One of them is required.
///  - gain: `gain`, Lambda's diagonal in 1/s (m entries or one number), required, > 0.
/// Errors (InvalidArgument) name the file, line and field.
void apply_common_parameters(Task& task, const TaskParameters& parameters,
                             std::span<const std::string_view> axis_names,
                             bool allow_degrees = false,
                             std::span<const std::string> joint_names = {});

}  // namespace hitask
