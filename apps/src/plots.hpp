// PNG plots of a run's CSV time series, drawn by gnuplot: a grid of panels sharing the time
// axis, bounds as dotted lines (the layout of the paper's Fig. 4).
#pragma once

#include <string>
#include <vector>

namespace hitask::app {

struct PlotSeries {
  std::string column;  ///< CSV column name; empty: a horizontal line at `constant`
  std::string title;   ///< legend entry ("" for none)
  double constant = 0.0;
  bool bound = false;  ///< drawn dotted
  int color = 0;       ///< gnuplot line type index, reused for a series and its bounds
  /// Draw `constant - column` instead of the column: an error against a target.
  bool error_from_constant = false;
  /// Draw the column only in rows where the text column `label_column` equals `label`.
  std::string label_column{};
  std::string label{};
  /// On the right-hand axis, 0..1 (a share).
  bool share_axis = false;
};

struct PlotPanel {
  std::string title;
  std::string ylabel;
  std::vector<PlotSeries> series;
};

/// Writes the gnuplot script `<png>.gp` next to the PNG and runs gnuplot on it, its messages
/// going to `<png>.gp.log`. Both files are removed after a successful plot unless
/// `keep_script`; after a failure they stay, and the InvalidArgument thrown names them.
void plot_panels(const std::string& csv_path, const std::string& png_path, const std::string& title,
                 const std::vector<PlotPanel>& panels, bool keep_script = false);

}  // namespace hitask::app
