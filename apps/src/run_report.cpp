#include "run_report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "csv_table.hpp"
#include "hitask/core/error.hpp"
#include "plots.hpp"
#include "summary_json.hpp"

namespace hitask::app {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Share of the torque limit from which a cycle counts as near the limit in the summary.
constexpr double kNearTorqueLimit = 0.95;

// Largest change between consecutive samples; the first sample is the step from rest.
double max_step(const std::vector<double>& v) {
  double m = v.empty() ? 0.0 : std::abs(v.front());
  for (std::size_t i = 1; i < v.size(); ++i)
    m = std::max(m, std::abs(v[i] - v[i - 1]));
  return m;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v)
    m = std::max(m, std::abs(x));
  return m;
}

// The share of cycles from `first_row` on in which the level's rows first .. first + count - 1
// are all in band (a level's rows may come from several tasks).
double share_in_band_rows(const RunLog& log, int level, int first, int count,
                          std::size_t first_row) {
  const LevelInfo& info = log.levels.at(static_cast<std::size_t>(level));
  std::vector<int> columns;
  for (int k = first + 1; k <= first + count; ++k) {
    columns.push_back(log.column(sigma_column(info, k - 1)));
  }
  std::size_t inside = 0;
  std::size_t total = 0;
  for (std::size_t r = first_row; r < log.rows.size(); ++r) {
    bool ok = true;
    for (int i = 0; i < count; ++i) {
      const double lo = info.sigma_min(first + i);
      const double hi = info.sigma_max(first + i);
      const double width = std::isfinite(hi - lo) ? hi - lo : 0.0;
      const double tol = 1e-3 + 0.01 * width;
      const double v = log.rows[r][static_cast<std::size_t>(columns[static_cast<std::size_t>(i)])];
      ok = ok && v >= lo - tol && v <= hi + tol;
    }
    inside += ok ? 1 : 0;
    ++total;
  }
  return total > 0 ? static_cast<double>(inside) / static_cast<double>(total) : 0.0;
}

// The task table: a line per task row with its final sigma and bounds in the row's unit, the
// task's share in band on its first row. Columns are as wide as their widest cell, so a long
// name never runs into the next column and no value is cut.
std::string task_table(const RunLog& log) {
  std::vector<std::array<std::string, 7>> lines{
      {"level", "task", "type", "row", "final sigma", "min .. max", "in band"}};
  const auto number = [](double v) {
    std::ostringstream out;
    // A value that rounds to zero reads 0.000, not -0.000.
    out << std::setprecision(3) << std::fixed << (std::abs(v) < 5e-4 ? 0.0 : v);
    return out.str();
  };
  for (std::size_t l = 0; l < log.levels.size(); ++l) {
    const LevelInfo& info = log.levels[l];
    for (const LevelTaskInfo& task : info.tasks) {
      for (int k = 0; k < task.rows; ++k) {
        const int row = task.first_row + k;
        std::string unit(1, ' ');
        unit += row_units(log, task, k);
        const double lo = info.sigma_min(row);
        const double hi = info.sigma_max(row);
        std::array<std::string, 7> line;
        if (k == 0) {
          std::ostringstream in_band;
          in_band << std::setprecision(1) << std::fixed
                  << 100.0 *
                         share_in_band_rows(log, static_cast<int>(l), task.first_row, task.rows, 0)
                  << " %";
          line = {std::to_string(l + 1), task.name, task.type, "", "", "", in_band.str()};
        }
        line[3] = task.axes[static_cast<std::size_t>(k)];
        if (!log.rows.empty())
          line[4] =
              number(
                  log.rows.back()[static_cast<std::size_t>(log.column(sigma_column(info, row)))]) +
              unit;
        line[5] = (lo == hi ? number(lo) : number(lo) + " .. " + number(hi)) + unit;
        lines.push_back(std::move(line));
      }
    }
  }
  std::array<std::size_t, 7> width{};
  for (const auto& line : lines) {
    for (std::size_t c = 0; c < width.size(); ++c)
      width[c] = std::max(width[c], line[c].size());
  }
  width[0] = std::max<std::size_t>(width[0], 5);  // "level" and a space
  std::ostringstream out;
  for (const auto& line : lines) {
    std::string text;
    for (std::size_t c = 0; c < width.size(); ++c) {
      text += line[c];
      if (c + 1 < width.size())
        text += std::string(width[c] - line[c].size() + (c == 0 ? 1 : 2), ' ');
    }
    while (!text.empty() && text.back() == ' ')
      text.pop_back();
    out << text << "\n";
  }
  return out.str();
}

// A task's panel in fig4.png: its rows (colours and labels counted within the task) and bounds.
PlotPanel task_panel(const RunLog& log, int level, const LevelTaskInfo& task) {
  const LevelInfo& info = log.levels[static_cast<std::size_t>(level)];
  PlotPanel panel{
      "priority " + std::to_string(level + 1) + ": " + task.name + " (" + task.type + ")",
      task_units(log, task),
      {}};
  for (int k = 1; k <= task.rows; ++k) {
    const int row = task.first_row + k;  // 1-based within the level
    const int color = k - 1;
    panel.series.push_back(
        {sigma_column(info, row - 1), row_legend(log, task, k - 1), 0.0, false, color});
    const double lo = info.sigma_min(row - 1);
    const double hi = info.sigma_max(row - 1);
    if (std::isfinite(lo))
      panel.series.push_back({"", "", lo, true, color});
    if (std::isfinite(hi) && hi != lo)
      panel.series.push_back({"", "", hi, true, color});
  }
  // Where the task was blocked and by what: the top cause's share, one colour per cause, for
  // the three causes with the largest mean share over the run.
  for (const TaskConflictLog& conflict : log.conflicts) {
    if (conflict.level != level || conflict.name != task.name || conflict.unmet_cycles == 0)
      continue;
    std::vector<std::pair<double, std::string>> causes;
    for (const BlockerTotal& blocker : conflict.blockers)
      causes.emplace_back(blocker.share_sum, blocker.label);
    causes.emplace_back(conflict.unreachable_sum, kUnreachableLabel);
    causes.emplace_back(conflict.regularization_sum, kRegularizationLabel);
    std::stable_sort(causes.begin(), causes.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (std::size_t c = 0; c < causes.size() && c < 3; ++c) {
      if (!(causes[c].first > 0.0))
        break;
      PlotSeries blocked{task.name + ".blocker_share", "blocked: " + causes[c].second, 0.0, false,
                         5 + static_cast<int>(c)};
      blocked.label_column = task.name + ".blocker";
      blocked.label = causes[c].second;
      blocked.share_axis = true;
      panel.series.push_back(blocked);
    }
  }
  return panel;
}

// "position (level 3), unmet in 412 of 6000 cycles: 61.0 % orientation (level 2), ..." for each
// task that was not always in band and had unmet cycles, causes of at least 0.5 % by share.
std::string blockers_section(const RunLog& log) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1);
  bool any = false;
  for (const TaskConflictLog& task : log.conflicts) {
    const LevelInfo& info = log.levels[static_cast<std::size_t>(task.level)];
    const LevelTaskInfo& rows = info.tasks[static_cast<std::size_t>(task.task)];
    const double in_band = share_in_band_rows(log, task.level, rows.first_row, rows.rows, 0);
    if (task.unmet_cycles == 0 || in_band >= 0.9995)
      continue;
    if (!any) {
      out << "\nwhy tasks are not met (mean share of each cause over the cycles the task missed "
             "its rate; docs/resolver.md)\n";
      any = true;
    }
    std::vector<std::pair<double, std::string>> causes;
    const double cycles = static_cast<double>(task.unmet_cycles);
    for (const BlockerTotal& blocker : task.blockers) {
      std::string what = blocker.label;
      if (blocker.level >= 0)
        what += " (level " + std::to_string(blocker.level + 1) + ")";
      causes.emplace_back(blocker.share_sum / cycles, what);
    }
    causes.emplace_back(task.unreachable_sum / cycles, kUnreachableLabel);
    causes.emplace_back(task.regularization_sum / cycles, kRegularizationLabel);
    std::stable_sort(causes.begin(), causes.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    std::string line = "  " + task.name + " (level " + std::to_string(task.level + 1) +
                       "), unmet in " + std::to_string(task.unmet_cycles) + " of " +
                       std::to_string(log.rows.size()) + " cycles:";
    std::size_t width = line.size();
    bool first = true;
    for (const auto& [share, what] : causes) {
      if (share < 0.005)
        continue;
      std::ostringstream item;
      item << std::fixed << std::setprecision(1) << 100.0 * share << " % " << what;
      const std::string text = item.str();
      if (!first)
        line += ",";
      if (width + text.size() + 2 > 100) {  // wrap, indented under the task's name
        line += "\n    ";
        width = 4;
      }
      line += " " + text;
      width += text.size() + 2;
      first = false;
    }
    out << line << "\n";
  }
  return out.str();
}

}  // namespace

double percentile(std::vector<double> values, double p) {
  if (values.empty())
    return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank =
      static_cast<std::size_t>(std::clamp(std::ceil(p / 100.0 * static_cast<double>(values.size())),
                                          1.0, static_cast<double>(values.size())));
  return values[rank - 1];
}

std::vector<JointPeaks> joint_peaks(const RunLog& log) {
  std::vector<JointPeaks> peaks(static_cast<std::size_t>(log.dof));
  for (int j = 0; j < log.dof; ++j) {
    const std::string idx = std::to_string(j + 1);
    JointPeaks& p = peaks[static_cast<std::size_t>(j)];
    p.position = max_abs(log.series("q_" + idx));
    const std::vector<double> qd = log.series("qd_v_" + idx);
    p.velocity = max_abs(qd);
    p.acceleration = max_step(qd) / log.period;
    const std::vector<double> tau = log.series("tau_" + idx);
    p.torque = max_abs(tau);
    const double limit = log.limits.torque_max(j);
    const auto near = std::count_if(
        tau.begin(), tau.end(), [&](double t) { return std::abs(t) >= kNearTorqueLimit * limit; });
    p.near_torque_limit =
        tau.empty() ? 0.0 : static_cast<double>(near) / static_cast<double>(tau.size());
    const auto jj = static_cast<std::size_t>(j);
    p.acceleration_overrides =
        jj < log.acceleration_overrides.size() ? log.acceleration_overrides[jj] : 0;
  }
  return peaks;
}

namespace {
LatencyFigures latency_of(const std::vector<std::int64_t>& ns) {
  std::vector<double> us;
  us.reserve(ns.size());
  for (auto t : ns)
    us.push_back(1e-3 * static_cast<double>(t));
  return {percentile(us, 50), percentile(us, 99), percentile(us, 100)};
}
}  // namespace

LatencyFigures cycle_latency(const RunLog& log) {
  return latency_of(log.cycle_ns);
}

LatencyFigures qp_latency(const RunLog& log) {
  return latency_of(log.qp_ns);
}

long cycles_over_period(const RunLog& log) {
  return std::count_if(log.cycle_ns.begin(), log.cycle_ns.end(), [&](std::int64_t ns) {
    return 1e-9 * static_cast<double>(ns) > log.period;
  });
}

double task_share_in_band(const RunLog& log, int level, const LevelTaskInfo& task) {
  return share_in_band_rows(log, level, task.first_row, task.rows, 0);
}

double share_in_band(const RunLog& log, int level, std::size_t first_row) {
  const LevelInfo& info = log.levels.at(static_cast<std::size_t>(level));
  return share_in_band_rows(log, level, 0, info.rows, first_row);
}

std::string summary_table(const RunLog& log) {
  std::ostringstream out;
  out << std::fixed;
  const double duration = log.rows.empty() ? 0.0 : log.rows.back()[0] + log.period;
  out << "run: " << log.stack_path << "  robot " << log.robot << "  solver " << log.solver
      << "  rho " << std::setprecision(4) << log.rho << "  " << std::setprecision(2) << duration
      << " s, " << log.rows.size() << " cycles\n\n";

  out << "tasks (final sigma and bounds of each row; in band: share of cycles with all the "
         "task's rows within bounds + tol)\n";
  out << task_table(log);
  out << blockers_section(log);

  out << "\njoints (peaks over the run against the limits; near torque limit: share of cycles "
         "with |tau| >= "
      << std::setprecision(0) << 100.0 * kNearTorqueLimit
      << " % of the limit; accel. overrides: cycles in which position or torque safety "
         "overrode the acceleration bound)\n";
  // Columns as wide as their widest cell (joint names of URDFs run long), right-aligned.
  std::vector<std::array<std::string, 7>> cells{{"joint", "max |q|", "max |qd_v|", "max |qdd_v|",
                                                 "max |tau|", "near torque limit",
                                                 "accel. overrides"}};
  const std::vector<JointPeaks> peaks = joint_peaks(log);
  for (int j = 0; j < log.dof; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    const JointPeaks& p = peaks[jj];
    const double q_limit =
        std::max(std::abs(log.limits.position_min(j)), std::abs(log.limits.position_max(j)));
    // Angles read best in degrees; lengths stay in metres, with the digits a millimetre needs.
    const JointUnits units = joint_units(log, j);
    const double scale = units.linear ? 1.0 : kDeg;
    const auto peak = [&](double value, double limit, int digits, const char* unit) {
      std::ostringstream cell;
      cell << std::setprecision(digits) << std::fixed << value * scale << " / " << limit * scale
           << " " << unit;
      return cell.str();
    };
    const std::string a =
        units.linear ? peak(p.position, q_limit, 3, "m") : peak(p.position, q_limit, 1, "deg");
    const std::string b = units.linear ? peak(p.velocity, log.limits.velocity_max(j), 3, "m/s")
                                       : peak(p.velocity, log.limits.velocity_max(j), 1, "deg/s");
    const std::string c = units.linear
                              ? peak(p.acceleration, log.limits.acceleration_max(j), 2, "m/s^2")
                              : peak(p.acceleration, log.limits.acceleration_max(j), 0, "deg/s^2");
    std::ostringstream d, e;
    d << std::setprecision(2) << std::fixed << p.torque << " / " << log.limits.torque_max(j) << " "
      << units.effort;
    e << std::setprecision(1) << std::fixed << 100.0 * p.near_torque_limit << " %";
    cells.push_back(
        {j < static_cast<int>(log.joint_names.size()) ? log.joint_names[jj] : std::to_string(j + 1),
         a, b, c, d.str(), e.str(), std::to_string(p.acceleration_overrides)});
  }
  std::array<std::size_t, 7> width{};
  for (const auto& line : cells) {
    for (std::size_t k = 0; k < width.size(); ++k)
      width[k] = std::max(width[k], line[k].size());
  }
  for (const auto& line : cells) {
    for (std::size_t k = 0; k < width.size(); ++k)
      out << std::string(width[k] - line[k].size() + (k == 0 ? 3 : 4), ' ') << line[k];
    out << "\n";
  }
  if (!log.acceleration_step_bound)
    out << "  (the acceleration step bound is off: limits.acceleration_step is false)\n";

  const LatencyFigures cycle = cycle_latency(log);
  const LatencyFigures qp = qp_latency(log);
  out << "\nsolver latency per cycle (resolve(): kinematics, task rows, shaping, all levels"
      << (log.diagnosed ? ", conflict attribution" : "") << ")\n";
  out << std::setprecision(1) << "  whole cycle: median " << cycle.median << " us, p99 "
      << cycle.p99 << " us, max " << cycle.max << " us\n";
  out << "  QP part:     median " << qp.median << " us, p99 " << qp.p99 << " us, max " << qp.max
      << " us\n";
  out << "  cycles over the " << 1e3 * log.period << " ms period: " << cycles_over_period(log)
      << " of " << log.cycle_ns.size() << "; cycles with a failed level: " << log.failed_cycles
      << "\n";
  return out.str();
}

void prepare_output_directory(const std::string& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) {
    throw InvalidArgument("--out: cannot create the output directory '" + directory +
                          "': " + ec.message());
  }
  // A directory that exists but cannot take files (read-only, another user's) fails here, not
  // after a simulation of minutes.
  const std::filesystem::path probe = std::filesystem::path(directory) / ".hitask-write-test";
  const bool writable = static_cast<bool>(std::ofstream(probe));
  std::filesystem::remove(probe, ec);
  if (!writable)
    throw InvalidArgument("--out: cannot write files into the output directory '" + directory +
                          "'");
}

void write_run_outputs(const RunLog& log, const std::string& directory, bool keep_plot_scripts) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec)
    throw InvalidArgument("cannot create the output directory '" + directory +
                          "': " + ec.message());
  const std::string csv_path = directory + "/run.csv";
  {
    CsvTable table(csv_path, log.columns);
    for (const auto& row : log.rows) {
      for (std::size_t c = 0; c < row.size(); ++c)
        table.set(static_cast<int>(c), row[c]);
      // A task's top cause is written by name.
      for (int c : log.label_columns) {
        const double index = row[static_cast<std::size_t>(c)];
        if (index >= 0 && index < static_cast<double>(log.blocker_labels.size()))
          table.set_text(c, log.blocker_labels[static_cast<std::size_t>(index)]);
      }
      table.end_row();
    }
  }

  std::vector<PlotPanel> panels;
  for (std::size_t l = 0; l < log.levels.size(); ++l) {
    for (const LevelTaskInfo& task : log.levels[l].tasks)
      panels.push_back(task_panel(log, static_cast<int>(l), task));
  }
  PlotPanel q_norm{"normalized joint positions q_norm in [-1, 1]", "-", {}};
  PlotPanel qd{"joint velocity commands qd_v", joint_units_label(log, &JointUnits::velocity), {}};
  PlotPanel tau{"joint torques tau = K (q_v - q)", joint_units_label(log, &JointUnits::effort), {}};
  for (int j = 0; j < log.dof; ++j) {
    const std::string idx = std::to_string(j + 1);
    const std::string name = j < static_cast<int>(log.joint_names.size())
                                 ? log.joint_names[static_cast<std::size_t>(j)]
                                 : idx;
    q_norm.series.push_back({"q_norm_" + idx, name, 0.0, false, j});
    qd.series.push_back({"qd_v_" + idx, name, 0.0, false, j});
    tau.series.push_back({"tau_" + idx, name, 0.0, false, j});
  }
  q_norm.series.push_back({"", "", 1.0, true, 8});
  q_norm.series.push_back({"", "", -1.0, true, 8});
  // The limits of the first joint stand for all where they are equal (the paper's setting).
  qd.series.push_back({"", "limit", log.limits.velocity_max(0), true, 8});
  qd.series.push_back({"", "", -log.limits.velocity_max(0), true, 8});
  tau.series.push_back({"", "limit", log.limits.torque_max(0), true, 8});
  tau.series.push_back({"", "", -log.limits.torque_max(0), true, 8});
  panels.push_back(q_norm);
  panels.push_back(qd);
  panels.push_back(tau);
  write_summary_json(log, directory + "/summary.json");
  plot_panels(csv_path, directory + "/fig4.png",
              "hitask run " + log.stack_path + " (solver " + log.solver + ")", panels,
              keep_plot_scripts);

  PlotPanel position{"tool position: physical p (solid) and virtual p_v (dotted)", "m", {}};
  PlotPanel force{"wrench estimate h and simulated contact force (dotted)", "N", {}};
  const char* axes[] = {"x", "y", "z"};
  const char* forces[] = {"fx", "fy", "fz"};
  for (int a = 0; a < 3; ++a) {
    position.series.push_back(
        {std::string("p_") + axes[a], std::string("p_") + axes[a], 0.0, false, a});
    position.series.push_back({std::string("p_v_") + axes[a], "", 0.0, true, a});
    force.series.push_back(
        {std::string("h_") + forces[a], std::string("h_") + forces[a], 0.0, false, a});
    force.series.push_back({std::string("h_true_") + forces[a], "", 0.0, true, a});
  }
  std::vector<PlotPanel> tool_panels{position, force};
  // The paper's Fig. 4 shows the position error p_v_d - p_v: one panel per position task with a
  // target (equal bounds), its rows against zero.
  for (std::size_t l = 0; l < log.levels.size(); ++l) {
    const LevelInfo& info = log.levels[l];
    for (const LevelTaskInfo& task : info.tasks) {
      bool target = task.position_only;
      for (int k = 0; target && k < task.rows; ++k)
        target = info.sigma_min(task.first_row + k) == info.sigma_max(task.first_row + k);
      if (!target)
        continue;
      PlotPanel error{"position error p_v_d - p_v of " + task.name + " (priority " +
                          std::to_string(l + 1) + ")",
                      "m",
                      {}};
      for (int k = 1; k <= task.rows; ++k) {
        const int row = task.first_row + k;
        PlotSeries s{sigma_column(info, row - 1), task.axes[static_cast<std::size_t>(k - 1)],
                     info.sigma_max(row - 1), false, k - 1};
        s.error_from_constant = true;
        error.series.push_back(s);
      }
      error.series.push_back({"", "", 0.0, true, 8});
      tool_panels.push_back(error);
    }
  }
  plot_panels(csv_path, directory + "/positions.png", "tool position and contact force",
              tool_panels, keep_plot_scripts);
}

}  // namespace hitask::app
