// symdock campaign — the CSV rows of a campaign: number cells, lines, and a table of rows read back
// by column name. The files: results.csv (bench) and runs.csv (montecarlo), docs/file-formats.md.
//
// The cells never contain commas or quotes, so a line is its cells joined by commas.
#pragma once

#include "handoff/record_codec.hpp"

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

// cell, cellNumber, joinCsv, splitCsv: handoff/record_codec.hpp.

/// The rows of a CSV text read back by column name. A column's name is its header cell without the
/// unit ("time [s]" is column "time").
class CsvTable {
 public:
  /// `header`: the header line; `lines`: the data lines (no line breaks). Throws CorruptError for a
  /// line whose cell count differs from the header's.
  CsvTable(const std::string& header, const std::vector<std::string>& lines);
  std::size_t rows() const { return rows_.size(); }
  bool hasColumn(const std::string& column) const { return columns_.count(column) > 0; }
  /// The cell of `row` (< rows()) in `column`. Throws std::invalid_argument for an unknown column,
  /// std::out_of_range for a row past the end.
  const std::string& text(std::size_t row, const std::string& column) const;
  /// cellNumber(text(row, column)).
  double number(std::size_t row, const std::string& column) const { return cellNumber(text(row, column)); }

 private:
  std::map<std::string, std::size_t> columns_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace symdock
