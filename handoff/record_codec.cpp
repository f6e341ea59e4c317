#include "handoff/record_codec.hpp"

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

std::string headerCell(std::string_view name, std::string_view unit) {
  return unit.empty() ? std::string(name) : fmt::format("{} [{}]", name, unit);
}

void CsvLineWriter::fixed(std::string_view, std::string_view, int digits, double v) {
  cells_.push_back(std::isnan(v) ? std::string() : fmt::format("{:.{}f}", v, digits));
}

void CsvLineWriter::text(std::string_view name, const std::string& v) {
  if (v.find_first_of(",\"\r\n") != std::string::npos) {
    throw std::invalid_argument(fmt::format("CSV column {}: the text '{}' has a comma, quote or line break", name, v));
  }
  cells_.push_back(v);
}

const std::string& CsvLineReader::next(std::string_view name) {
  if (at_ >= cells_.size()) {
    throw CorruptError(fmt::format("CSV row with {} cells ends before column {}: {}", cells_.size(), name, line_));
  }
  return cells_[at_++];
}

double CsvLineReader::numberCell(std::string_view name) {
  const std::string& c = next(name);
  try {
    return cellNumber(c);
  } catch (const CorruptError&) {
    throw CorruptError(fmt::format("CSV column {}: '{}' is not a number", name, c));
  }
}

std::uint64_t CsvLineReader::integerCell(std::string_view name) {
  const std::string& c = next(name);
  std::uint64_t v = 0;
  bool ok = !c.empty() && c.size() <= 20;
  for (const char ch : c) {
    if (ch < '0' || ch > '9') {
      ok = false;
      break;
    }
    const std::uint64_t digit = static_cast<std::uint64_t>(ch - '0');
    if (v > (std::numeric_limits<std::uint64_t>::max() - digit) / 10) {
      ok = false;
      break;
    }
    v = 10 * v + digit;
  }
  if (!ok) throw CorruptError(fmt::format("CSV column {}: '{}' is not an unsigned integer", name, c));
  return v;
}

void CsvLineReader::optional(std::string_view name, std::string_view, std::optional<double>& v) {
  const double x = numberCell(name);
  v = std::isnan(x) ? std::nullopt : std::optional<double>(x);
}

void CsvLineReader::flag(std::string_view name, bool& v) {
  const std::string& c = next(name);
  if (c != "0" && c != "1") throw CorruptError(fmt::format("CSV column {}: '{}' is not 0 or 1", name, c));
  v = c == "1";
}

void CsvLineReader::finish() const {
  if (at_ != cells_.size()) {
    throw CorruptError(fmt::format("CSV row with {} cells, the header has {}: {}", cells_.size(), at_, line_));
  }
}

void ColumnCollector::optional(std::string_view n, std::string_view u, const std::optional<double>& v) {
  at(n, u, false).numbers.push_back(valueOrNan(v));
}

void ColumnCollector::clearValues() {
  for (RecordColumn& c : columns_) {
    c.numbers.clear();
    c.texts.clear();
  }
}

RecordColumn& ColumnCollector::at(std::string_view n, std::string_view u, bool text) {
  if (field_ == columns_.size()) columns_.push_back(RecordColumn{std::string(n), std::string(u), text, {}, {}});
  RecordColumn& c = columns_.at(field_++);
  if (c.name != n || c.is_text != text) {
    throw std::invalid_argument(fmt::format("recordColumns: field {} where the first record had {}", n, c.name));
  }
  return c;
}

}  // namespace symdock
