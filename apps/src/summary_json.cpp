#include "summary_json.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "hitask/core/error.hpp"
#include "run_report.hpp"

namespace hitask::app {

namespace {

// Keys in the order written, as docs/summary-json.md lists them.
using json = nlohmann::ordered_json;

// JSON has no infinity: an absent limit or bound is null.
json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json numbers(const Eigen::Ref<const Eigen::VectorXd>& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    out.push_back(number(v(i)));
  return out;
}

json blockers_of(const TaskConflictLog& task) {
  json out = json::array();
  if (task.unmet_cycles == 0)
    return out;
  const double cycles = static_cast<double>(task.unmet_cycles);
  for (const BlockerTotal& blocker : task.ranked()) {
    json b{{"name", blocker.name},
           {"kind", std::string(to_string(blocker.kind))},
           {"level", blocker.level + 1},  // 0: the joint limits, the hard top level
           {"share", blocker.share_sum / cycles}};
    if (blocker.kind == BlockerKind::higher_task && blocker.side != ActiveSide::inactive)
      b["side"] = std::string(side_name(blocker.side));
    out.push_back(std::move(b));
  }
  return out;
}

json latency(const LatencyFigures& figures) {
  return {{"median", figures.median}, {"p99", figures.p99}, {"max", figures.max}};
}

}  // namespace

std::string summary_json(const RunLog& log) {
  json doc;
  doc["format"] = kSummaryFormat;
  doc["stack"] = log.stack_path;
  doc["robot"] = log.robot;
  doc["solver"] = log.solver;
  doc["rho"] = log.rho;
  doc["period"] = log.period;
  doc["cycles"] = log.rows.size();
  doc["duration"] = static_cast<double>(log.rows.size()) * log.period;
  doc["diagnosis"] = log.diagnosed;

  json tasks = json::array();
  std::size_t flat = 0;
  for (std::size_t l = 0; l < log.levels.size(); ++l) {
    const LevelInfo& info = log.levels[l];
    for (const LevelTaskInfo& task : info.tasks) {
      json t;
      t["name"] = task.name;
      t["level"] = l + 1;
      t["type"] = task.type;
      t["axes"] = task.axes;
      json sigma = json::array();
      for (int k = 1; k <= task.rows && !log.rows.empty(); ++k) {
        const std::string column = sigma_column(log.levels[l], task.first_row + k - 1);
        sigma.push_back(number(log.rows.back()[static_cast<std::size_t>(log.column(column))]));
      }
      t["final_sigma"] = sigma;
      t["sigma_min"] = numbers(info.sigma_min.segment(task.first_row, task.rows));
      t["sigma_max"] = numbers(info.sigma_max.segment(task.first_row, task.rows));
      t["in_band"] = task_share_in_band(log, static_cast<int>(l), task);
      if (flat < log.conflicts.size()) {
        const TaskConflictLog& conflict = log.conflicts[flat];
        const double cycles = std::max(conflict.unmet_cycles, 1);
        t["unmet_cycles"] = conflict.unmet_cycles;
        t["unreachable"] = conflict.unmet_cycles > 0 ? conflict.unreachable_sum / cycles : 0.0;
        t["regularization"] =
            conflict.unmet_cycles > 0 ? conflict.regularization_sum / cycles : 0.0;
        t["blockers"] = blockers_of(conflict);
      }
      ++flat;
      tasks.push_back(std::move(t));
    }
  }
  doc["tasks"] = tasks;

  json joints = json::array();
  const std::vector<JointPeaks> peaks = joint_peaks(log);
  for (int j = 0; j < log.dof; ++j) {
    const JointPeaks& p = peaks[static_cast<std::size_t>(j)];
    joints.push_back({
        {"name", log.joint_names.at(static_cast<std::size_t>(j))},
        {"position_unit", joint_units(log, j).position},
        {"max_abs_position", p.position},
        {"position_min", number(log.limits.position_min(j))},
        {"position_max", number(log.limits.position_max(j))},
        {"max_abs_velocity", p.velocity},
        {"velocity_max", number(log.limits.velocity_max(j))},
        {"max_abs_acceleration", p.acceleration},
        {"acceleration_max", number(log.limits.acceleration_max(j))},
        {"max_abs_torque", p.torque},
        {"torque_max", number(log.limits.torque_max(j))},
        {"near_torque_limit", p.near_torque_limit},
        {"acceleration_overrides", p.acceleration_overrides},
    });
  }
  doc["joints"] = joints;

  doc["latency_us"] = {{"cycle", latency(cycle_latency(log))},
                       {"qp", latency(qp_latency(log))},
                       {"cycles_over_period", cycles_over_period(log)}};
  doc["failed_cycles"] = log.failed_cycles;
  doc["warnings"] = log.warnings;
  return doc.dump(2) + "\n";
}

void write_summary_json(const RunLog& log, const std::string& path) {
  std::ofstream out(path);
  if (!out)
    throw InvalidArgument("cannot write the summary file '" + path + "'");
  out << summary_json(log);
  if (!out)
    throw InvalidArgument("cannot write the summary file '" + path + "'");
}

}  // namespace hitask::app
