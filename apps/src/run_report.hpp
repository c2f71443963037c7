// What `hitask run` prints and writes: the summary table, the CSV time series and the plots.
#pragma once

#include <string>

#include "experiment.hpp"

namespace hitask::app {

/// Per task: final sigma, bounds, share of time in band; per joint: peaks against the limits;
/// solver latency. Several lines of text.
std::string summary_table(const RunLog& log);

/// Writes DIR/run.csv, DIR/fig4.png (the paper's Fig. 4 layout) and DIR/positions.png; creates
/// DIR if needed. Throws InvalidArgument if a file cannot be written or gnuplot fails.
void write_run_outputs(const RunLog& log, const std::string& directory);

/// Share of cycles in which every row of level `level` lies within its bounds up to the
/// tolerance 1e-3 + 0.01 (max - min), in the level's units.
double share_in_band(const RunLog& log, int level, std::size_t first_row = 0);

/// Percentile (0..100) of a sample, nearest-rank.
double percentile(std::vector<double> values, double p);

}  // namespace hitask::app
