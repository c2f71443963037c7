#include "qp_replay.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "hitask/core/error.hpp"
#include "hitask/core/level_backends.hpp"
#include "hitask/core/numeric.hpp"
#include "hitask/core/qp_backend.hpp"
#include "hitask/core/qp_check.hpp"
#include "hitask/solvers/registry.hpp"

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
      return "H";
    case DefectKind::nonfinite_g:
      return "g";
    case DefectKind::nonfinite_C:
      return "C";
    case DefectKind::invalid_row_bound:
    case DefectKind::crossed_row_bounds:
      return "lbC/ubC";
    case DefectKind::invalid_bound:
    case DefectKind::crossed_bounds:
      return "lb/ub";
    default:
      return "?";
  }
}

std::int64_t now_ns(ReplayClock clock) {
  if (clock == ReplayClock::thread_cpu) {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string_view clock_name(ReplayClock clock) {
  return clock == ReplayClock::thread_cpu ? "thread_cpu" : "wall";
}

json distribution_json(const Distribution& d) {
  return {{"count", d.count}, {"mean", d.mean},  {"median", d.median}, {"p90", d.p90},
          {"p99", d.p99},     {"p99.9", d.p999}, {"max", d.max}};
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

Distribution distribution(std::vector<double> values) {
  Distribution d;
  d.count = static_cast<long>(values.size());
  if (values.empty())
    return d;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values)
    sum += v;
  d.mean = sum / static_cast<double>(values.size());
  const auto rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
    return values[std::clamp<std::size_t>(k, 1, values.size()) - 1];
  };
  d.median = rank(0.5);
  d.p90 = rank(0.9);
  d.p99 = rank(0.99);
  d.p999 = rank(0.999);
  d.max = values.back();
  return d;
}

double max_violation(const QpProblem& p, const Eigen::Ref<const Eigen::VectorXd>& x) {
  double worst = 0.0;
  for (int i = 0; i < p.rows(); ++i) {
    const double cx = p.C().row(i).dot(x);
    worst = std::max({worst, p.lbC()(i) - cx, cx - p.ubC()(i)});
  }
  for (int j = 0; j < p.variables(); ++j)
    worst = std::max({worst, p.lb()(j) - x(j), x(j) - p.ub()(j)});
  return worst;
}

BackendReplay replay_backend(const QpRecording& recording, std::string_view name,
                             const ReplayOptions& options,
                             const std::function<void(const ReplayedQp&)>& observer) {
  const QpDims capacity{std::max(recording.max_dims.variables, 1), recording.max_dims.rows};
  const auto levels = static_cast<std::size_t>(recording.max_level + 1);
  // As in the resolver: one backend instance and one problem workspace per level when the
  // backend can be duplicated, else one of each for every level.
  // Unlike the resolver, every backend is sized for the recording's largest QP.
  const std::unique_ptr<QpBackend> first = make_backend(name);
  LevelBackends backends(*first, levels);
  backends.setup(capacity, options.qp);
  std::vector<QpProblem> workspaces(backends.distinct());
  for (QpProblem& work : workspaces)
    work.reserve(capacity);

  BackendReplay out;
  out.solver = std::string(name);
  out.budget_ns = options.budget_ns;
  std::vector<ActiveSet> previous(levels);
  std::vector<std::uint8_t> has_previous(levels, 0);
  for (ActiveSet& a : previous)
    a.reserve(capacity);
  QpSolution solution(capacity);
  std::vector<double> qp_ns;
  std::vector<double> iterations;
  qp_ns.reserve(recording.records.size());
  iterations.reserve(recording.records.size());

  long current_cycle = 0;
  std::int64_t cycle_sum = 0;
  const auto close_cycle = [&] {
    out.cycle_times.push_back(cycle_sum);
    out.cycle_ids.push_back(current_cycle);
    if (cycle_sum > options.budget_ns)
      ++out.cycles_over_budget;
    cycle_sum = 0;
  };

  for (const QpRecord& r : recording.records) {
    if (out.qps == 0 || r.cycle != current_cycle) {
      if (out.qps > 0)
        close_cycle();
      if (options.max_cycles >= 0 && out.cycles >= options.max_cycles)
        break;
      current_cycle = r.cycle;
      ++out.cycles;
    }
    const auto level = static_cast<std::size_t>(r.level);
    QpBackend& backend = backends.backend(level);
    QpProblem& work = workspaces[backends.slot(level)];
    const QpDims dims = r.problem.dims();
    work.resize(dims);
    work.H() = r.problem.H();
    work.g() = r.problem.g();
    work.C() = r.problem.C();
    work.lbC() = r.problem.lbC();
    work.ubC() = r.problem.ubC();
    work.lb() = r.problem.lb();
    work.ub() = r.problem.ub();
    solution.resize(dims);

    const ActiveSet* warm = nullptr;
    if (options.warm_start == ReplayWarmStart::previous_cycle && has_previous[level] != 0 &&
        previous[level].dims() == dims) {
      warm = &previous[level];
    }
    const std::int64_t start = now_ns(options.clock);
    const QpStatus status = backend.solve(work, solution, warm);
    const std::int64_t ns = now_ns(options.clock) - start;

    if (is_usable(status)) {
      previous[level].resize(solution.active.dims());
      previous[level] = solution.active;
      has_previous[level] = 1;
    } else {
      has_previous[level] = 0;
    }
    ++out.qps;
    cycle_sum += ns;
    qp_ns.push_back(static_cast<double>(ns));
    iterations.push_back(static_cast<double>(solution.iterations));
    ++out.status_counts[static_cast<std::size_t>(status)];
    if (r.status && *r.status != status)
      ++out.status_differs;
    if (is_usable(status)) {
      out.max_violation = std::max(out.max_violation, max_violation(work, solution.x()));
      const bool recorded_usable = r.x && (!r.status || is_usable(*r.status));
      if (recorded_usable) {
        ++out.compared;
        out.max_dx = std::max(out.max_dx, (solution.x() - *r.x).lpNorm<Eigen::Infinity>());
        out.max_objective_gap = std::max(
            out.max_objective_gap, std::abs(work.objective(solution.x()) - work.objective(*r.x)));
      }
    }
    if (observer)
      observer({&r, &solution, ns});
  }
  if (out.qps > 0 && (out.cycle_ids.empty() || out.cycle_ids.back() != current_cycle))
    close_cycle();

  out.qp_ns = distribution(std::move(qp_ns));
  out.iterations = distribution(std::move(iterations));
  std::vector<double> cycles(out.cycle_times.begin(), out.cycle_times.end());
  out.cycle_ns = distribution(std::move(cycles));
  return out;
}

std::string solution_json_line(const ReplayedQp& replayed, std::string_view solver) {
  const QpSolution& s = *replayed.solution;
  json x = json::array();
  for (Eigen::Index i = 0; i < s.x().size(); ++i)
    x.push_back(s.x()(i));  // finite by the QpStatus contract
  json line;
  line["cycle"] = replayed.record->cycle;
  line["level"] = replayed.record->level;
  line["solver"] = std::string(solver);
  line["x"] = std::move(x);
  line["status"] = std::string(to_string(s.status));
  line["iterations"] = s.iterations;
  line["solve_ns"] = replayed.solve_ns;
  return line.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string summary_json(const QpRecording& recording, const ReplayOptions& options,
                         const std::vector<BackendReplay>& results) {
  json doc;
  doc["file"] = recording.source;
  doc["records"] = recording.records.size();
  doc["cycles"] = recording.cycles;
  doc["max_n"] = recording.max_dims.variables;
  doc["max_m"] = recording.max_dims.rows;
  doc["warm_start"] =
      options.warm_start == ReplayWarmStart::previous_cycle ? "previous_cycle" : "none";
  doc["max_cycles"] = options.max_cycles;
  doc["clock"] = std::string(clock_name(options.clock));
  doc["budget_ns"] = options.budget_ns;
  json solvers = json::array();
  for (const BackendReplay& r : results) {
    json statuses = json::object();
    for (int s = 0; s < kStatusCount; ++s) {
      if (const long c = r.status_counts[static_cast<std::size_t>(s)]; c > 0)
        statuses[std::string(to_string(static_cast<QpStatus>(s)))] = c;
    }
    solvers.push_back({
        {"solver", r.solver},
        {"qps", r.qps},
        {"cycles", r.cycles},
        {"status", statuses},
        {"qp_ns", distribution_json(r.qp_ns)},
        {"cycle_ns", distribution_json(r.cycle_ns)},
        {"iterations", distribution_json(r.iterations)},
        {"cycles_over_budget", r.cycles_over_budget},
        {"budget_share_p99",
         r.budget_ns > 0 ? r.cycle_ns.p99 / static_cast<double>(r.budget_ns) : 0.0},
        {"agreement",
         {{"compared", r.compared},
          {"max_dx", r.max_dx},
          {"max_objective_gap", r.max_objective_gap},
          {"max_violation", r.max_violation},
          {"status_differs", r.status_differs}}},
    });
  }
  doc["solvers"] = std::move(solvers);
  return doc.dump(2);
}

void print_summary(std::ostream& out, const QpRecording& recording, const ReplayOptions& options,
                   const std::vector<BackendReplay>& results) {
  out << "replay of " << recording.source << ": " << recording.records.size() << " QPs in "
      << recording.cycles << " cycles (levels 0-" << recording.max_level
      << ", n <= " << recording.max_dims.variables << ", m <= " << recording.max_dims.rows
      << "), warm start: "
      << (options.warm_start == ReplayWarmStart::previous_cycle ? "previous cycle" : "none");
  if (options.max_cycles >= 0)
    out << ", first " << options.max_cycles << " cycles";
  out << ", clock: " << clock_name(options.clock);
  out << "\n\n";
  const std::ios::fmtflags flags = out.flags();
  const auto us = [&](double ns) -> std::ostream& {
    return out << std::setw(10) << std::fixed << std::setprecision(1) << ns / 1000.0;
  };

  out << "statuses (QPs)\n" << std::left << std::setw(14) << "solver" << std::right;
  for (int s = 1; s < kStatusCount; ++s)
    out << std::setw(18) << to_string(static_cast<QpStatus>(s));
  out << "\n";
  for (const BackendReplay& r : results) {
    out << std::left << std::setw(14) << r.solver << std::right;
    for (int s = 1; s < kStatusCount; ++s)
      out << std::setw(18) << r.status_counts[static_cast<std::size_t>(s)];
    out << "\n";
  }

  out << "\nper QP solve time (us)\n"
      << std::left << std::setw(14) << "solver" << std::right << std::setw(8) << "QPs"
      << std::setw(10) << "median" << std::setw(10) << "p90" << std::setw(10) << "p99"
      << std::setw(10) << "p99.9" << std::setw(10) << "max" << std::setw(10) << "iter med"
      << std::setw(10) << "iter max"
      << "\n";
  for (const BackendReplay& r : results) {
    out << std::left << std::setw(14) << r.solver << std::right << std::setw(8) << r.qps;
    us(r.qp_ns.median);
    us(r.qp_ns.p90);
    us(r.qp_ns.p99);
    us(r.qp_ns.p999);
    us(r.qp_ns.max);
    out << std::setw(10) << std::setprecision(0) << r.iterations.median << std::setw(10)
        << r.iterations.max << "\n";
  }

  out << "\nper cycle QP time (us), budget " << std::fixed << std::setprecision(1)
      << static_cast<double>(options.budget_ns) / 1000.0 << " us\n"
      << std::left << std::setw(14) << "solver" << std::right << std::setw(8) << "cycles"
      << std::setw(10) << "median" << std::setw(10) << "p90" << std::setw(10) << "p99"
      << std::setw(10) << "p99.9" << std::setw(10) << "max" << std::setw(12) << "p99/budget"
      << std::setw(8) << "over"
      << "\n";
  for (const BackendReplay& r : results) {
    out << std::left << std::setw(14) << r.solver << std::right << std::setw(8) << r.cycles;
    us(r.cycle_ns.median);
    us(r.cycle_ns.p90);
    us(r.cycle_ns.p99);
    us(r.cycle_ns.p999);
    us(r.cycle_ns.max);
    out << std::setw(11) << std::setprecision(2)
        << 100.0 * r.cycle_ns.p99 / static_cast<double>(std::max<std::int64_t>(r.budget_ns, 1))
        << "%" << std::setw(8) << r.cycles_over_budget << "\n";
  }

  out << "\nagreement with the recorded solution (QPs where both statuses are usable)\n"
      << std::left << std::setw(14) << "solver" << std::right << std::setw(10) << "compared"
      << std::setw(14) << "max |dx|" << std::setw(14) << "max |df|" << std::setw(14) << "max viol"
      << std::setw(16) << "status differs"
      << "\n";
  for (const BackendReplay& r : results) {
    out << std::left << std::setw(14) << r.solver << std::right << std::setw(10) << r.compared
        << std::scientific << std::setprecision(2) << std::setw(14) << r.max_dx << std::setw(14)
        << r.max_objective_gap << std::setw(14) << r.max_violation << std::setw(16)
        << r.status_differs << "\n";
  }
  out.flags(flags);
}

}  // namespace hitask::app
