#include "csv_table.hpp"

#include <cmath>
#include <limits>

#include "hitask/core/error.hpp"

namespace hitask::app {

namespace {
// RFC 4180: a field holding a comma, a quote or a line break is quoted, quotes doubled.
std::string field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos)
    return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"')
      out += '"';
    out += c;
  }
  return out + "\"";
}
}  // namespace

CsvTable::CsvTable(const std::string& path, std::vector<std::string> columns)
    : out_(path),
      columns_(std::move(columns)),
      row_(columns_.size(), std::numeric_limits<double>::quiet_NaN()),
      text_(columns_.size()) {
  if (!out_)
    throw InvalidArgument("cannot write the CSV file '" + path + "'");
  out_.precision(10);
  for (std::size_t i = 0; i < columns_.size(); ++i)
    out_ << (i ? "," : "") << field(columns_[i]);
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
    if (!text_[i].empty())
      out_ << field(text_[i]);
    else if (!std::isnan(row_[i]))
      out_ << row_[i];
    row_[i] = std::numeric_limits<double>::quiet_NaN();
    text_[i].clear();
  }
  out_ << "\n";
}

}  // namespace hitask::app
