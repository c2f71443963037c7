// view.html: one self-contained page that shows a run in 3D (the robot drawn from its model, its
// environment, the task bounds, the virtual robot as a ghost) with a time slider and plots of
// every task and joint against its bounds. three.js and the page's code are inlined.
#pragma once

#include <string>

#include "experiment.hpp"

namespace hitask::app {

struct ViewOptions {
  double frame_rate = 50.0;  ///< Hz, the animation's sample rate (at most the control rate)
  int plot_buckets = 1200;   ///< plot samples per series; each keeps its bucket's min and max
};

/// Whether this build can write the page (three.js was found at configure time).
bool view_available();

/// The page's data as JSON: links with their parents, visuals, the environment, the task
/// boxes, the animation frames (link poses of q and q_v) and the plot series.
std::string view_data_json(const RunLog& log, const ViewOptions& options = {});

/// The whole page. Throws InvalidArgument if the build has no viewer (view_available()) or the
/// log has no robot model.
std::string view_page(const RunLog& log, const ViewOptions& options = {});

/// Writes view_page() to `path`. Throws InvalidArgument naming the file if it cannot be written.
void write_view_page(const RunLog& log, const std::string& path, const ViewOptions& options = {});

}  // namespace hitask::app
