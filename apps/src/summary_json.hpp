// DIR/summary.json of `hitask run`: the run's figures for programs (schema in
// docs/summary-json.md).
#pragma once

#include <string>

#include "experiment.hpp"

namespace hitask::app {

/// The schema version written as "format"; later additions extend the document.
inline constexpr int kSummaryFormat = 1;

/// The summary as JSON text (pretty-printed, two-space indent).
std::string summary_json(const RunLog& log);

/// Writes summary_json(log) to `path`. Throws InvalidArgument if the file cannot be written.
void write_summary_json(const RunLog& log, const std::string& path);

}  // namespace hitask::app
