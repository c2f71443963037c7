// Copyright (c) hitask contributors. BSD-3-Clause.
#include "hitask/tasks/task_stack.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <utility>

#include "hitask/core/error.hpp"
#include "hitask/tasks/rotation.hpp"

namespace hitask {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string format_number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

template <class Names>
std::string join(const Names& names) {
  std::string out;
  for (const auto& n : names) {
    if (!out.empty())
      out += ", ";
    out += n;
  }
  return out;
}

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  SourceLocation at(const YAML::Node& node) const {
    const YAML::Mark mark = node.Mark();
    return SourceLocation{source_, mark.line >= 0 ? mark.line + 1 : 0,
                          mark.column >= 0 ? mark.column + 1 : 0};
  }
  SourceLocation at(const YAML::Mark& mark) const {
    return SourceLocation{source_, mark.line >= 0 ? mark.line + 1 : 0,
                          mark.column >= 0 ? mark.column + 1 : 0};
  }

  // Where a value was written; an empty value (null) is reported at its key (`fallback`), since
  // the parser places it at the next token.
  SourceLocation at(const YAML::Node& node, const SourceLocation& fallback) const {
    if (node.IsNull())
      return fallback;
    const SourceLocation where = at(node);
    return where.line > 0 ? where : fallback;
  }

  [[noreturn]] void fail(const SourceLocation& where, const std::string& field,
                         const std::string& message) const {
    throw FileError(where, field.empty() ? message : "field '" + field + "': " + message);
  }

  static std::string kind_of(const YAML::Node& node) {
    switch (node.Type()) {
      case YAML::NodeType::Null:
        return "nothing (an empty value)";
      case YAML::NodeType::Scalar:
        return "'" + node.Scalar() + "'";
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Map:
        return "a mapping";
      default:
        return "an undefined value";
    }
  }

  // A scalar as a number, if it is one.
  static bool as_number(const YAML::Node& node, double& out) {
    if (!node.IsScalar())
      return false;
    return YAML::convert<double>::decode(node, out);
  }

  // What is wrong with a scalar that YAML does not read as a number but is meant as one: "nan"
  // (YAML spells NaN .nan) or a number beyond the range of a double ("1e400"). "" for a word,
  // which would otherwise be reported as a word where a number belongs.
  static std::string number_problem(const YAML::Node& node) {
    if (!node.IsScalar() || node.Scalar().empty())
      return "";
    const std::string& text = node.Scalar();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size())
      return "";
    if (std::isnan(v))
      return "NaN is not allowed (got '" + text + "'), expected a number";
    if (errno == ERANGE && std::isinf(v))
      return "number out of range: '" + text + "' overflows a double";
    return "";
  }

  // Any value a task field or a limit may hold.
  ParameterValue value(const YAML::Node& node, const std::string& field,
                       const SourceLocation& fallback) const {
    SourceLocation where = at(node);
    if (where.line == 0)
      where = fallback;
    if (node.IsScalar()) {
      double v;
      if (as_number(node, v)) {
        if (std::isnan(v))
          fail(where, field, "NaN is not allowed, expected a number");
        return ParameterValue::number(v, where);
      }
      if (const std::string problem = number_problem(node); !problem.empty())
        fail(where, field, problem);
      return ParameterValue::word(node.Scalar(), where);
    }
    if (node.IsSequence()) {
      if (node.size() == 0)
        fail(where, field, "expected a value, got an empty list");
      if (node[0].IsSequence()) {  // matrix
        Eigen::MatrixXd m;
        const std::size_t rows = node.size();
        const std::size_t cols = node[0].size();
        if (cols == 0)
          fail(where, field, "matrix row 1 is empty");
        m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
        for (std::size_t i = 0; i < rows; ++i) {
          const YAML::Node row = node[i];
          if (!row.IsSequence() || row.size() != cols) {
            fail(at(row).line > 0 ? at(row) : where, field,
                 "expected a matrix with rows of " + std::to_string(cols) + " numbers; row " +
                     std::to_string(i + 1) + " is " +
                     (row.IsSequence() ? "a list of " + std::to_string(row.size()) : kind_of(row)));
          }
          for (std::size_t j = 0; j < cols; ++j) {
            double v;
            const std::string entry =
                "matrix entry (" + std::to_string(i + 1) + ", " + std::to_string(j + 1) + ")";
            const SourceLocation entry_at = at(row[j]).line > 0 ? at(row[j]) : where;
            if (!as_number(row[j], v)) {
              const std::string problem = number_problem(row[j]);
              fail(entry_at, field,
                   entry + (problem.empty() ? " must be a number, got " + kind_of(row[j])
                                            : ": " + problem));
            }
            if (std::isnan(v))
              fail(entry_at, field, entry + ": NaN is not allowed");
            m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v;
          }
        }
        return ParameterValue::matrix(m, where);
      }
      std::vector<double> numbers;
      std::vector<std::string> words;
      for (std::size_t i = 0; i < node.size(); ++i) {
        const YAML::Node item = node[i];
        const SourceLocation item_at = at(item).line > 0 ? at(item) : where;
        if (!item.IsScalar()) {
          fail(item_at, field,
               "entry " + std::to_string(i + 1) + " must be a number or a word, got " +
                   kind_of(item));
        }
        double v;
        if (as_number(item, v)) {
          if (std::isnan(v))
            fail(item_at, field, "entry " + std::to_string(i + 1) + ": NaN is not allowed");
          numbers.push_back(v);
        } else if (const std::string problem = number_problem(item); !problem.empty()) {
          fail(item_at, field, "entry " + std::to_string(i + 1) + ": " + problem);
        } else {
          words.push_back(item.Scalar());
        }
        if (!numbers.empty() && !words.empty()) {
          fail(item_at, field, "a list must hold only numbers or only words");
        }
      }
      if (!words.empty())
        return ParameterValue::word_list(std::move(words), where);
      return ParameterValue::list(std::move(numbers), where);
    }
    fail(where, field, "expected a number, a word, a list or a matrix, got " + kind_of(node));
  }

  double number(const YAML::Node& node, const std::string& field,
                const SourceLocation& fallback) const {
    double v;
    const SourceLocation where = at(node, fallback);
    if (!as_number(node, v)) {
      const std::string problem = number_problem(node);
      fail(where, field, problem.empty() ? "expected a number, got " + kind_of(node) : problem);
    }
    if (!std::isfinite(v))
      fail(where, field, "expected a finite number, got " + node.Scalar());
    return v;
  }

  std::string word(const YAML::Node& node, const std::string& field,
                   const SourceLocation& fallback) const {
    const SourceLocation where = at(node, fallback);
    if (!node.IsScalar() || node.Scalar().empty()) {
      fail(where, field, "expected a word (a string), got " + kind_of(node));
    }
    return node.Scalar();
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

// Iterates a mapping; rejects non-string and duplicate keys.
template <class F>
void for_each_field(const Reader& r, const YAML::Node& map, const std::string& where_name, F&& f) {
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const SourceLocation key_at = r.at(it->first.Mark());
    if (!it->first.IsScalar())
      r.fail(key_at, "", where_name + ": keys must be plain names");
    const std::string key = it->first.Scalar();
    if (!seen.insert(key).second)
      r.fail(key_at, key, "given twice in " + where_name);
    f(key, it->second, key_at);
  }
}

ParameterValue scaled(ParameterValue v, double scale) {
  for (double& x : v.numbers)
    x *= scale;
  return v;
}

// The index of the word at `node` among `names` (an enum's values in order); an unknown word is
// an error at the value listing the names.
int choice(const Reader& r, const YAML::Node& node, const std::string& field,
           const SourceLocation& key_at, const std::string& unknown,
           std::span<const std::string_view> names) {
  const std::string w = r.word(node, field, key_at);
  const auto found = std::find(names.begin(), names.end(), w);
  if (found == names.end())
    r.fail(r.at(node), field, unknown + w + "', expected one of: " + join(names));
  return static_cast<int>(found - names.begin());
}

void read_limits(const Reader& r, const YAML::Node& node, const SourceLocation& at,
                 TaskStackFile::Limits& limits) {
  if (!node.IsMap())
    r.fail(at, "limits", "expected a mapping of limits, got " + Reader::kind_of(node));
  static constexpr std::array<std::string_view, 12> kKnown{
      "position",     "position_deg",     "position_min", "position_min_deg",
      "position_max", "position_max_deg", "velocity",     "velocity_deg",
      "acceleration", "acceleration_deg", "torque",       "acceleration_step"};
  std::set<std::string> given;
  for_each_field(
      r, node, "limits",
      [&](const std::string& key, const YAML::Node& value, const SourceLocation& key_at) {
        const std::string field = "limits." + key;
        if (std::find(kKnown.begin(), kKnown.end(), key) == kKnown.end()) {
          r.fail(key_at, field, "unknown limit, expected one of: " + join(kKnown));
        }
        if (key == "acceleration_step") {
          bool on = true;
          if (!value.IsScalar() || !YAML::convert<bool>::decode(value, on)) {
            r.fail(r.at(value, key_at), field,
                   "expected true or false (bound |qd_v - qd_v_prev| <= a_max T), got " +
                       Reader::kind_of(value));
          }
          limits.acceleration_step = {on, r.at(value, key_at)};
          return;
        }
        const bool deg = key.ends_with("_deg");
        const std::string base = deg ? key.substr(0, key.size() - 4) : key;
        if (!given.insert(base).second) {
          r.fail(key_at, field, "'" + base + "' is given twice (with and without _deg)");
        }
        ParameterValue v = r.value(value, field, key_at);
        if (v.kind != ParameterValue::Kind::numbers) {
          r.fail(v.location, field,
                 "expected a number or a per-joint list of numbers, got " + v.describe());
        }
        if (deg)
          v = scaled(std::move(v), kDeg);
        if (base == "position") {
          for (double x : v.numbers) {
            if (!(x >= 0.0)) {
              r.fail(v.location, field,
                     "a symmetric position limit |q| <= v needs v >= 0, got " +
                         format_number(deg ? x / kDeg : x));
            }
          }
          limits.position_max = TaskStackFile::Limit{v, key, deg};
          limits.position_min = TaskStackFile::Limit{scaled(std::move(v), -1.0), key, deg};
        } else if (base == "position_min") {
          limits.position_min = TaskStackFile::Limit{std::move(v), key, deg};
        } else if (base == "position_max") {
          limits.position_max = TaskStackFile::Limit{std::move(v), key, deg};
        } else {
          for (double x : v.numbers) {
            if (!(x > 0.0)) {
              r.fail(v.location, field,
                     "expected positive limits (use .inf for none), got " +
                         format_number(deg ? x / kDeg : x));
            }
          }
          TaskStackFile::Limit limit{std::move(v), key, deg};
          if (base == "velocity")
            limits.velocity = std::move(limit);
          if (base == "acceleration")
            limits.acceleration = std::move(limit);
          if (base == "torque")
            limits.torque = std::move(limit);
        }
      });
  if (given.contains("position") &&
      (given.contains("position_min") || given.contains("position_max"))) {
    r.fail(at, "limits", "give either 'position' (symmetric) or 'position_min'/'position_max'");
  }
}

// One task mapping. `index` is its 1-based position among all the file's tasks (for its default
// name and messages), `what` the field path it was written at (e.g. "tasks[2].level[1]").
TaskParameters read_task(const Reader& r, const YAML::Node& node, int index,
                         const std::string& what) {
  const SourceLocation at = r.at(node);
  if (!node.IsMap()) {
    r.fail(at, what,
           "expected a mapping with 'type', 'name' and the task's fields, got " +
               Reader::kind_of(node));
  }
  if (!node["type"])
    r.fail(at, what, "missing required field 'type'");
  const std::string type = r.word(node["type"], what + ".type", at);
  std::string name = "task" + std::to_string(index);
  if (node["name"])
    name = r.word(node["name"], what + ".name", at);
  TaskParameters p(type, name, index, at);
  for_each_field(
      r, node, what,
      [&](const std::string& key, const YAML::Node& value, const SourceLocation& key_at) {
        if (key == "type" || key == "name")
          return;
        // No task field holds a list of mappings, so this is a level entry written inside a task.
        if (key == "level" && value.IsSequence() && value.size() > 0 && value[0].IsMap()) {
          throw FileError(key_at, p.describe() +
                                      ": field 'level': an entry with 'type' is one task; to put "
                                      "several tasks at one priority, list them under an entry "
                                      "of their own, '- level: [...]'");
        }
        try {
          p.set(key, r.value(value, key, key_at));
        } catch (const FileError& e) {
          // Re-throw with the task named.
          std::string msg = e.what();
          const std::string prefix = e.location().str() + ": ";
          if (msg.rfind(prefix, 0) == 0)
            msg = msg.substr(prefix.size());
          throw FileError(e.location(), p.describe() + ": " + msg);
        }
      });
  return p;
}

// A `tasks:` entry that groups several tasks at one priority: it has 'level' and no 'type' (a
// mapping with 'type' is always a task, so no existing file changes meaning).
bool is_level_entry(const YAML::Node& node) {
  return node.IsMap() && node["level"] && !node["type"];
}

// What a `level:` value that is not a non-empty list was, with a hint for the likely mistake.
std::string describe_level_value(const YAML::Node& node) {
  if (node.IsSequence())
    return "an empty list";
  if (node.IsMap())
    return "a mapping (write each task as a list item starting with '- type:')";
  if (node.IsScalar()) {
    return Reader::kind_of(node) +
           " (a level's priority is its place in 'tasks', it is not written as a number)";
  }
  return Reader::kind_of(node);
}

// Reads the `level:` entry `entry` (written at `what`, e.g. "tasks[2]"): only the key 'level',
// whose value is a non-empty list of task mappings. `next_index` numbers the tasks file-wide.
std::vector<TaskParameters> read_level_entry(const Reader& r, const YAML::Node& entry,
                                             const std::string& what, int& next_index) {
  const std::string field = what + ".level";
  SourceLocation level_at;
  for_each_field(
      r, entry, what, [&](const std::string& key, const YAML::Node&, const SourceLocation& key_at) {
        if (key != "level") {
          r.fail(key_at, what + "." + key,
                 "unknown field in a level entry; it holds only 'level' (the list of tasks that "
                 "share this priority)");
        }
        level_at = key_at;
      });
  const YAML::Node list = entry["level"];
  if (!list.IsSequence() || list.size() == 0) {
    r.fail(r.at(list, level_at), field,
           "expected a non-empty list of task mappings (the tasks that share this priority), "
           "got " +
               describe_level_value(list));
  }
  std::vector<TaskParameters> tasks;
  for (std::size_t j = 0; j < list.size(); ++j) {
    const std::string item = field + "[" + std::to_string(j + 1) + "]";
    if (is_level_entry(list[j])) {
      r.fail(r.at(list[j]), item,
             "levels cannot be nested; list this level's tasks directly (each with 'type')");
    }
    tasks.push_back(read_task(r, list[j], next_index++, item));
  }
  return tasks;
}

// One `tasks:` entry: a single task (a level of its own) or a `level:` entry.
std::vector<TaskParameters> read_tasks_entry(const Reader& r, const YAML::Node& entry,
                                             const std::string& what, int& next_index) {
  if (is_level_entry(entry))
    return read_level_entry(r, entry, what, next_index);
  if (entry.IsMap() && !entry["type"]) {
    r.fail(r.at(entry), what,
           "missing required field 'type' (a task) or 'level' (a list of tasks that share one "
           "priority)");
  }
  std::vector<TaskParameters> one;
  one.push_back(read_task(r, entry, next_index++, what));
  return one;
}

// The `tasks:` list: one priority level per entry, highest first. Task names are unique across
// all levels (they name the CSV columns, the summary and the user's lookups).
std::vector<std::vector<TaskParameters>> read_levels(const Reader& r, const YAML::Node& value,
                                                     const SourceLocation& key_at) {
  if ((value.IsSequence() && value.size() == 0) || value.IsNull())
    r.fail(key_at, "tasks", "empty stack: at least one task is needed (highest priority first)");
  if (!value.IsSequence()) {
    r.fail(key_at, "tasks",
           "expected a non-empty list of tasks (highest priority first), got " +
               Reader::kind_of(value));
  }
  std::vector<std::vector<TaskParameters>> levels;
  std::map<std::string, int> first_line;  // task name -> line of the task that uses it first
  int next_index = 1;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string what = "tasks[" + std::to_string(i + 1) + "]";
    levels.push_back(read_tasks_entry(r, value[i], what, next_index));
    for (const TaskParameters& p : levels.back()) {
      const auto [it, fresh] = first_line.emplace(p.name(), p.location().line);
      if (!fresh) {
        r.fail(p.location(), "name",
               "task name '" + p.name() + "' is used twice (first by the task at line " +
                   std::to_string(it->second) + ")");
      }
    }
  }
  return levels;
}

// `robot:` as a name or path, or as a mapping with the model's base, tip and frames.
void read_robot(const Reader& r, const YAML::Node& value, const SourceLocation& key_at,
                TaskStackFile& file) {
  if (value.IsScalar()) {
    if (value.Scalar().empty())
      r.fail(key_at, "robot", "expected a robot name (e.g. lbr4, iiwa14) or a URDF path");
    file.robot = {value.Scalar(), r.at(value)};
    return;
  }
  if (!value.IsMap()) {
    r.fail(key_at, "robot",
           "expected a robot name (e.g. lbr4, iiwa14), a URDF path or a mapping with 'name' or "
           "'urdf', got " +
               Reader::kind_of(value));
  }
  static constexpr std::array<std::string_view, 5> kKnown{"name", "urdf", "base", "tip", "frames"};
  for_each_field(
      r, value, "'robot'",
      [&](const std::string& key, const YAML::Node& v, const SourceLocation& at) {
        const std::string field = "robot." + key;
        if (key == "name" || key == "urdf") {
          if (file.robot.given())
            r.fail(at, field, "give only one of 'robot.name' and 'robot.urdf'");
          file.robot = {r.word(v, field, at), r.at(v, at)};
          file.robot_is_urdf = key == "urdf";
        } else if (key == "base") {
          file.robot_base = {r.word(v, field, at), r.at(v, at)};
        } else if (key == "tip") {
          file.robot_tip = {r.word(v, field, at), r.at(v, at)};
        } else if (key == "frames") {
          if (!v.IsMap())
            r.fail(at, field,
                   "expected a mapping of frame names to links, got " + Reader::kind_of(v));
          for_each_field(
              r, v, "'robot.frames'",
              [&](const std::string& name, const YAML::Node& f, const SourceLocation& name_at) {
                const std::string where = field + "." + name;
                TaskStackFile::Frame frame;
                frame.name = {name, name_at};
                if (f.IsScalar()) {
                  frame.link = r.word(f, where, name_at);
                } else if (f.IsMap()) {
                  bool have_rpy = false;
                  for_each_field(
                      r, f, "'" + where + "'",
                      [&](const std::string& k, const YAML::Node& x, const SourceLocation& k_at) {
                        const std::string sub = where + "." + k;
                        if (k == "link") {
                          frame.link = r.word(x, sub, k_at);
                          return;
                        }
                        if (k != "xyz" && k != "rpy" && k != "rpy_deg") {
                          r.fail(k_at, sub,
                                 "unknown field, expected one of: link, xyz, rpy, rpy_deg");
                        }
                        const ParameterValue numbers = r.value(x, sub, k_at);
                        if (numbers.kind != ParameterValue::Kind::numbers || numbers.scalar ||
                            numbers.numbers.size() != 3) {
                          r.fail(numbers.location, sub,
                                 "expected a list of 3 numbers, got " + numbers.describe());
                        }
                        const Eigen::Vector3d v3(numbers.numbers[0], numbers.numbers[1],
                                                 numbers.numbers[2]);
                        if (!v3.allFinite())
                          r.fail(numbers.location, sub, "expected finite numbers");
                        if (k == "xyz") {
                          frame.offset.position = v3;
                        } else {
                          if (have_rpy)
                            r.fail(k_at, sub, "give only one of 'rpy' and 'rpy_deg'");
                          have_rpy = true;
                          const Eigen::Vector3d rpy =
                              k == "rpy" ? v3 : Eigen::Vector3d(v3 * std::numbers::pi / 180.0);
                          frame.offset.rotation = rotation_from_rpy(rpy(0), rpy(1), rpy(2));
                        }
                      });
                  if (frame.link.empty())
                    r.fail(name_at, where, "missing field 'link' (the link the frame is fixed to)");
                } else {
                  r.fail(name_at, where,
                         "expected a link name or a mapping {link, xyz, rpy}, got " +
                             Reader::kind_of(f));
                }
                file.robot_frames.push_back(std::move(frame));
              });
        } else {
          r.fail(at, field, "unknown field, expected one of: " + join(kKnown));
        }
      });
  if (!file.robot.given())
    r.fail(key_at, "robot", "missing 'name' (a built-in robot) or 'urdf' (a URDF path)");
}

TaskStackFile parse_document(const YAML::Node& root, const std::string& source) {
  const Reader r(source);
  TaskStackFile file;
  file.source = source;
  const SourceLocation top{source, 1, 1};
  if (!root.IsMap()) {
    r.fail(root.IsNull() ? top : r.at(root), "",
           "a task-stack file must be a mapping with 'robot', 'stiffness', 'tasks', ...; got " +
               Reader::kind_of(root));
  }
  static constexpr std::array<std::string_view, 10> kKnown{
      "robot",    "control_rate", "stiffness", "limits", "rho",
      "freezing", "split_blocks", "backend",   "tasks",  "simulation"};
  bool have_tasks = false;
  for_each_field(
      r, root, "the file",
      [&](const std::string& key, const YAML::Node& value, const SourceLocation& key_at) {
        if (key == "robot") {
          read_robot(r, value, key_at, file);
        } else if (key == "control_rate") {
          const double v = r.number(value, key, key_at);
          if (!(v > 0.0))
            r.fail(r.at(value), key, "expected a positive rate in Hz, got " + format_number(v));
          file.control_rate = {v, r.at(value)};
        } else if (key == "stiffness") {
          ParameterValue v = r.value(value, key, key_at);
          if (v.kind == ParameterValue::Kind::words) {
            r.fail(
                v.location, key,
                "expected a number (K = k I), a per-joint list (diagonal) or an n x n matrix, in "
                "Nm/rad; got " +
                    v.describe());
          }
          file.stiffness = std::move(v);
        } else if (key == "limits") {
          read_limits(r, value, key_at, file.limits);
        } else if (key == "rho") {
          const double v = r.number(value, key, key_at);
          if (!(v >= 0.0))
            r.fail(r.at(value), key, "expected rho >= 0, got " + format_number(v));
          file.rho = {v, r.at(value)};
        } else if (key == "freezing") {
          const int mode =
              choice(r, value, key, key_at, "unknown freezing mode '", freezing_mode_names());
          file.freezing = {static_cast<FreezeMode>(mode), r.at(value)};
        } else if (key == "split_blocks") {
          bool on = false;
          if (!value.IsScalar() || !YAML::convert<bool>::decode(value, on)) {
            r.fail(r.at(value, key_at), key,
                   "expected true or false (solve each level as its independent blocks), got " +
                       Reader::kind_of(value));
          }
          file.split_blocks = {on, r.at(value, key_at)};
        } else if (key == "equality_slacks") {
          r.fail(key_at, key,
                 "this field was removed: the in-house solver eliminates the slacks of "
                 "equality rows itself (docs/solvers.md); delete the line");
        } else if (key == "backend") {
          file.backend = {r.word(value, key, key_at), r.at(value)};
        } else if (key == "tasks") {
          file.levels = read_levels(r, value, key_at);
          have_tasks = true;
        } else if (key == "simulation") {
          YAML::Emitter out;
          out << value;
          file.simulation = {out.c_str(), key_at};
        } else {
          r.fail(key_at, key, "unknown top-level field, expected one of: " + join(kKnown));
        }
      });
  if (!file.robot.given())
    r.fail(top, "robot", "missing required field (a robot name or URDF path)");
  if (!file.stiffness)
    r.fail(top, "stiffness", "missing required field (K in Nm/rad)");
  if (!have_tasks)
    r.fail(top, "tasks", "missing required field (the list of tasks)");
  return file;
}

// Expands a number or per-joint list to n entries.
Eigen::VectorXd per_joint(const ParameterValue& v, int n, const std::string& field) {
  if (v.scalar)
    return Eigen::VectorXd::Constant(n, v.numbers.front());
  if (static_cast<int>(v.numbers.size()) != n) {
    throw FileError(v.location, "field '" + field + "': expected one number or a list of " +
                                    std::to_string(n) + " (one per joint), got " + v.describe());
  }
  return Eigen::Map<const Eigen::VectorXd>(v.numbers.data(), n);
}

Eigen::MatrixXd build_stiffness(const ParameterValue& v, int n) {
  const auto fail = [&](const std::string& message) -> void {
    throw FileError(v.location, "field 'stiffness': " + message);
  };
  Eigen::MatrixXd K;
  if (v.kind == ParameterValue::Kind::numbers) {
    K = per_joint(v, n, "stiffness").asDiagonal();
  } else {
    if (v.rows != n || v.cols != n) {
      fail("expected an " + std::to_string(n) + " x " + std::to_string(n) + " matrix, got " +
           v.describe());
    }
    K = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        v.numbers.data(), n, n);
  }
  if (!K.allFinite())
    fail("entries must be finite");
  const double scale = std::max(1.0, K.cwiseAbs().maxCoeff());
  if ((K - K.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    fail("K must be symmetric");
  Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success || (K.diagonal().array() <= 0.0).any()) {
    fail("K must be positive definite (every diagonal entry > 0 for a number or a list)");
  }
  return K;
}

// "a" for one task, "a+b" for several: a level's name in the resolver's messages.
std::string level_name(const std::vector<Task*>& tasks) {
  std::string name;
  for (const Task* t : tasks)
    name += (name.empty() ? "" : "+") + t->name();
  return name;
}

// Makes every task through the registry and groups them as the file's levels.
void build_levels(const TaskStackFile& file, const TaskRegistry& registry, const TaskSetup& setup,
                  TaskStack& stack) {
  for (std::size_t i = 0; i < file.levels.size(); ++i) {
    // The parser never yields an empty level; a hand-built TaskStackFile might.
    if (file.levels[i].empty()) {
      throw FileError(SourceLocation{file.source, 0, 0},
                      "field 'tasks': level " + std::to_string(i + 1) + " has no tasks");
    }
    TaskLevel level;
    for (const TaskParameters& p : file.levels[i]) {
      stack.tasks.push_back(registry.make(p, setup));
      level.tasks.push_back(stack.tasks.back().get());
    }
    level.name = level_name(level.tasks);
    stack.levels.push_back(std::move(level));
  }
}

}  // namespace

std::span<const std::string_view> freezing_mode_names() {
  static constexpr std::array<std::string_view, 2> kNames{"shifted_band", "relax_violated"};
  return kNames;
}

TaskStackFile parse_task_stack(std::string_view yaml_text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::ParserException& e) {
    throw FileError(SourceLocation{source_name, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                                   e.mark.column >= 0 ? e.mark.column + 1 : 0},
                    "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw FileError(SourceLocation{source_name, e.mark.line >= 0 ? e.mark.line + 1 : 0, 0},
                    std::string("cannot read YAML: ") + e.what());
  }
  try {
    return parse_document(root, source_name);
  } catch (const YAML::Exception& e) {  // should not happen; keep the location if it does
    throw FileError(SourceLocation{source_name, e.mark.line >= 0 ? e.mark.line + 1 : 0, 0},
                    std::string("cannot read YAML: ") + e.what());
  }
}

TaskStackFile read_task_stack_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw FileError(SourceLocation{path, 0, 0},
                    std::string("cannot open task-stack file: ") + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw FileError(SourceLocation{path, 0, 0}, "cannot read task-stack file");
  TaskStackFile file = parse_task_stack(text.str(), path);
  // A `robot.urdf` path is relative to the file's folder.
  const std::filesystem::path urdf(file.robot.value);
  if (file.robot_is_urdf && urdf.is_relative())
    file.robot.value =
        (std::filesystem::path(path).parent_path() / urdf).lexically_normal().string();
  return file;
}

TaskStack build_task_stack(const TaskStackFile& file, const JointLimits& robot_limits,
                           const TaskRegistry& registry,
                           std::span<const std::string_view> known_backends) {
  return build_task_stack(file, robot_limits, nullptr, registry, known_backends);
}

TaskStack build_task_stack(const TaskStackFile& file, const RobotModel& robot,
                           const TaskRegistry& registry,
                           std::span<const std::string_view> known_backends) {
  return build_task_stack(file, robot.limits(), &robot, registry, known_backends);
}

TaskStack build_task_stack(const TaskStackFile& file, const JointLimits& robot_limits,
                           const RobotModel* robot, const TaskRegistry& registry,
                           std::span<const std::string_view> known_backends) {
  const int n = robot_limits.size();
  const SourceLocation top{file.source, 0, 0};
  if (n < 1)
    throw FileError(file.robot.location, "field 'robot': the robot has no joints");
  if (!file.stiffness)
    throw FileError(top, "field 'stiffness': missing");

  TaskStack stack;
  stack.robot = file.robot.value;
  stack.control_rate = file.control_rate.value;
  stack.period = 1.0 / file.control_rate.value;
  stack.rho = file.rho.value;
  stack.freeze_mode = file.freezing.value;
  stack.split_blocks = file.split_blocks.value;
  stack.backend = file.backend.value;
  if (!known_backends.empty() && std::find(known_backends.begin(), known_backends.end(),
                                           stack.backend) == known_backends.end()) {
    throw FileError(file.backend.given() ? file.backend.location : top,
                    "field 'backend': unknown backend '" + stack.backend +
                        "', expected one of: " + join(known_backends));
  }
  stack.stiffness = build_stiffness(*file.stiffness, n);

  // Limits: the file may tighten the robot's, never loosen them.
  stack.limits = robot_limits;
  JointLimits& L = stack.limits;
  const auto apply = [&](const std::optional<TaskStackFile::Limit>& limit, Eigen::VectorXd& target,
                         bool is_lower, const char* unit, const char* degree_unit) {
    if (!limit)
      return;
    const std::string field = "limits." + limit->key;
    const double shown = limit->degrees ? 1.0 / kDeg : 1.0;
    const std::string shown_unit = limit->degrees ? degree_unit : unit;
    Eigen::VectorXd values = per_joint(limit->value, n, field);
    for (int j = 0; j < n; ++j) {
      const bool looser = is_lower ? values(j) < target(j) : values(j) > target(j);
      if (looser) {
        throw FileError(limit->value.location,
                        "field '" + field + "': joint " + std::to_string(j + 1) + ": " +
                            format_number(values(j) * shown) + " " + shown_unit +
                            " is outside the robot's own limit " +
                            format_number(target(j) * shown) + " " + shown_unit +
                            " (the file may only tighten limits)");
      }
    }
    target = values;
  };
  apply(file.limits.position_min, L.position_min, true, "rad", "deg");
  apply(file.limits.position_max, L.position_max, false, "rad", "deg");
  apply(file.limits.velocity, L.velocity_max, false, "rad/s", "deg/s");
  apply(file.limits.acceleration, L.acceleration_max, false, "rad/s^2", "deg/s^2");
  apply(file.limits.torque, L.torque_max, false, "Nm", "Nm");
  stack.acceleration_step_bound = file.limits.acceleration_step.value;
  try {
    L.validate(n, "limits");
  } catch (const InvalidArgument& e) {
    const SourceLocation where =
        file.limits.position_min ? file.limits.position_min->value.location : top;
    throw FileError(where, e.what());
  }

  build_levels(file, registry, TaskSetup{n, robot}, stack);
  return stack;
}

ResolverOptions resolver_options(const TaskStack& stack) {
  ResolverOptions options;
  options.period = stack.period;
  options.rho = stack.rho;
  options.acceleration_step_bound = stack.acceleration_step_bound;
  options.freeze_mode = stack.freeze_mode;
  options.split_blocks = stack.split_blocks;
  return options;
}

}  // namespace hitask
