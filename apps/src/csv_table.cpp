#include "csv_table.hpp"

#include <cmath>
#include <limits>

#include "hitask/core/error.hpp"

namespace hitask::app {

CsvTable::CsvTable(const std::string& path, std::vector<std::string> columns)
    : out_(path),
      columns_(std::move(columns)),
      row_(columns_.size(), std::numeric_limits<double>::quiet_NaN()) {
  if (!out_)
    throw InvalidArgument("cannot write the CSV file '" + path + "'");
  out_.precision(10);
  for (std::size_t i = 0; i < columns_.size(); ++i)
    out_ << (i ? "," : "") << columns_[i];
  out_ << "\n";
}

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i] == name)
      return static_cast<int>(i);
  }
  throw InvalidArgument("internal: no CSV column '" + name + "'");
}

void CsvTable::end_row() {
  for (std::size_t i = 0; i < row_.size(); ++i) {
    if (i)
      out_ << ",";
    // Infinite bounds are written as inf/-inf, which gnuplot skips; NaN marks "no value".
    if (!std::isnan(row_[i]))
      out_ << row_[i];
    row_[i] = std::numeric_limits<double>::quiet_NaN();
  }
  out_ << "\n";
}

}  // namespace hitask::app
