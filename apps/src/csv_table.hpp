// A time-series table written as CSV: named columns fixed up front, one row per control cycle.
#pragma once

#include <fstream>
#include <string>
#include <vector>

namespace hitask::app {

class CsvTable {
 public:
  /// Opens `path` for writing and writes the header. Throws InvalidArgument if it cannot.
  CsvTable(const std::string& path, std::vector<std::string> columns);

  int column(const std::string& name) const;  ///< index; throws if unknown
  const std::vector<std::string>& columns() const { return columns_; }

  /// Values for the current row, by column index; unset values are written as empty fields.
  void set(int column, double value) { row_[static_cast<std::size_t>(column)] = value; }
  /// A text value for the current row, written instead of the number (quoted if it must be).
  void set_text(int column, const std::string& text) {
    text_[static_cast<std::size_t>(column)] = text;
  }
  /// Writes the current row and starts a new one.
  void end_row();

 private:
  std::ofstream out_;
  std::vector<std::string> columns_;
  std::vector<double> row_;
  std::vector<std::string> text_;
};

}  // namespace hitask::app
