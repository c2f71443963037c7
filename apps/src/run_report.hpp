// What `hitask run` prints and writes: the summary table, the CSV time series and the plots.
#pragma once

#include <string>

#include "experiment.hpp"

namespace hitask::app {

/// One joint's peaks over a run against its limits (SI units: rad, rad/s, rad/s^2, Nm).
struct JointPeaks {
  double position = 0.0;           ///< max |q|
  double velocity = 0.0;           ///< max |qd_v|
  double acceleration = 0.0;       ///< max |qd_v step| / T (the first step from rest included)
  double torque = 0.0;             ///< max |tau|
  double near_torque_limit = 0.0;  ///< share of cycles with |tau| >= 95 % of the limit
  int acceleration_overrides = 0;
};
std::vector<JointPeaks> joint_peaks(const RunLog& log);

/// Median, p99 and max of a per-cycle time, us.
struct LatencyFigures {
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};
LatencyFigures cycle_latency(const RunLog& log);  ///< whole resolve()
LatencyFigures qp_latency(const RunLog& log);     ///< its QP part
/// Cycles whose resolve() took longer than the control period.
long cycles_over_period(const RunLog& log);

/// Share of cycles in which all rows of one task are within its bounds (see share_in_band).
double task_share_in_band(const RunLog& log, int level, const LevelTaskInfo& task);

/// Per task: final sigma, bounds, share of time in band; per joint: peaks against the limits;
/// solver latency. Several lines of text.
std::string summary_table(const RunLog& log);

/// Creates DIR if needed and checks that a file can be written there, before a run: throws
/// InvalidArgument "--out: ..." naming the directory and the reason.
void prepare_output_directory(const std::string& directory);

/// Writes DIR/run.csv, DIR/summary.json (docs/summary-json.md), DIR/fig4.png (the paper's Fig. 4
/// layout) and DIR/positions.png; creates DIR if needed. The plots' gnuplot scripts stay beside
/// them (fig4.png.gp, ...) only with `keep_plot_scripts`. Throws InvalidArgument if a file cannot
/// be written or gnuplot fails.
void write_run_outputs(const RunLog& log, const std::string& directory,
                       bool keep_plot_scripts = false);

/// Share of cycles in which every row of level `level` lies within its bounds up to the
/// tolerance 1e-3 + 0.01 (max - min), in the level's units.
double share_in_band(const RunLog& log, int level, std::size_t first_row = 0);

/// Percentile (0..100) of a sample, nearest-rank.
double percentile(std::vector<double> values, double p);

}  // namespace hitask::app
