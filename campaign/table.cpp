#include "campaign/table.hpp"

#include "problems/errors.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace symdock {

CsvTable::CsvTable(const std::string& header, const std::vector<std::string>& lines) {
  const std::vector<std::string> names = splitCsv(header);
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string name = names[i];
    const auto space = name.find(" [");  // "time [s]" -> "time"
    if (space != std::string::npos) name = name.substr(0, space);
    columns_[name] = i;
  }
  for (const std::string& line : lines) {
    rows_.push_back(splitCsv(line));
    if (rows_.back().size() != names.size()) {
      throw CorruptError(fmt::format("CSV row with {} cells, the header has {}: {}", rows_.back().size(), names.size(), line));
    }
  }
}

const std::string& CsvTable::text(std::size_t row, const std::string& column) const {
  const auto it = columns_.find(column);
  if (it == columns_.end()) throw std::invalid_argument("CsvTable: no column " + column);
  return rows_.at(row).at(it->second);
}

}  // namespace symdock
