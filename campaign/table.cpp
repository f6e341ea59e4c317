#include "campaign/table.hpp"

#include "problems/errors.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace symdock {

std::string cell(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.10g}", v);
}

std::string cell(const std::optional<double>& v) { return v ? cell(*v) : std::string(); }

std::string joinCsv(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + cells[i];
  return line;
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream ss(line);
  while (std::getline(ss, item, ',')) out.push_back(item);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double cellNumber(const std::string& c) {
  if (c.empty()) return std::nan("");
  if (c == "inf") return std::numeric_limits<double>::infinity();
  if (c == "-inf") return -std::numeric_limits<double>::infinity();
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(c, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != c.size()) throw CorruptError(fmt::format("CSV cell '{}' is not a number", c));
  return v;
}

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
