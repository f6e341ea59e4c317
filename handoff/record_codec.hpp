// symdock handoff — typed records as CSV rows and as typed columns (runs.csv, results.csv, and the
// campaign journal's lines: docs/file-formats.md).
//
// A record type lists its fields once, in column order, in a function template
//   template <class R, class V> void visitFields(R& record, V& visitor)   (R: the record, const or not)
// calling, per field, one of the visitor's members:
//   number(name, unit, double&)                 a number cell: %.10g, "" for NaN, "inf" / "-inf"
//   optional(name, unit, std::optional<double>&)  "" when absent
//   fixed(name, unit, digits, double&)          a number with `digits` decimals, "" for NaN (wall clocks)
//   integer(name, unit, std::uint64_t& | std::size_t&)  decimal digits
//   flag(name, bool&)                           "1" / "0"
//   text(name, std::string&)                    text without commas, quotes or line breaks
// The visitors below render a record's CSV line (CsvLineWriter), read one back (CsvLineReader, the
// exact inverse: a record read back renders the same line), name the header (CsvHeaderWriter), and
// gather the records' columns for a front end (ColumnCollector). The names of a record's fields
// may depend on its sizes (mass_1 .. mass_n): a record is read into one of the right sizes.
#pragma once

#include "problems/errors.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace symdock {

/// A number as a CSV cell: %.10g, "" for NaN (not applicable), "inf" / "-inf".
std::string cell(double v);
/// An optional number: "" when absent.
std::string cell(const std::optional<double>& v);
/// A cell as a number, the inverse of cell(): NaN for "", +-infinity for "inf" / "-inf", otherwise
/// the whole text as a decimal number. Throws CorruptError for any other text.
double cellNumber(const std::string& c);
/// The cells joined by commas (no line break).
std::string joinCsv(const std::vector<std::string>& cells);
/// Splits one CSV line at its commas; a trailing comma gives a last empty cell.
std::vector<std::string> splitCsv(const std::string& line);

/// An optional number as a double: NaN when absent (what its empty cell reads back as).
inline double valueOrNan(const std::optional<double>& v) { return v ? *v : std::nan(""); }

/// The header cell of a field: "name [unit]", or "name" without a unit.
std::string headerCell(std::string_view name, std::string_view unit);

/// Writes a record's cells (see the file comment).
class CsvLineWriter {
 public:
  void number(std::string_view, std::string_view, double v) { cells_.push_back(cell(v)); }
  void optional(std::string_view, std::string_view, const std::optional<double>& v) { cells_.push_back(cell(v)); }
  void fixed(std::string_view, std::string_view, int digits, double v);
  template <class I>
  void integer(std::string_view, std::string_view, I v) {
    static_assert(std::is_unsigned_v<I>);
    cells_.push_back(std::to_string(v));
  }
  void flag(std::string_view, bool v) { cells_.emplace_back(v ? "1" : "0"); }
  void text(std::string_view name, const std::string& v);
  std::string line() const { return joinCsv(cells_); }

 private:
  std::vector<std::string> cells_;
};

/// The header line of a record's fields.
class CsvHeaderWriter {
 public:
  template <class T>
  void number(std::string_view n, std::string_view u, const T&) { add(n, u); }
  template <class T>
  void optional(std::string_view n, std::string_view u, const T&) { add(n, u); }
  template <class T>
  void fixed(std::string_view n, std::string_view u, int, const T&) { add(n, u); }
  template <class T>
  void integer(std::string_view n, std::string_view u, const T&) { add(n, u); }
  template <class T>
  void flag(std::string_view n, const T&) { add(n, ""); }
  template <class T>
  void text(std::string_view n, const T&) { add(n, ""); }
  std::string line() const { return joinCsv(cells_); }

 private:
  void add(std::string_view n, std::string_view u) { cells_.push_back(headerCell(n, u)); }
  std::vector<std::string> cells_;
};

/// Reads a record's cells back from one CSV line. Throws CorruptError naming the column for a cell
/// that is not of its field's kind, or for a line with another cell count (finish()).
class CsvLineReader {
 public:
  explicit CsvLineReader(const std::string& line) : cells_(splitCsv(line)), line_(line) {}
  void number(std::string_view name, std::string_view, double& v) { v = numberCell(name); }
  void optional(std::string_view name, std::string_view, std::optional<double>& v);
  void fixed(std::string_view name, std::string_view, int, double& v) { v = numberCell(name); }
  template <class I>
  void integer(std::string_view name, std::string_view, I& v) {
    static_assert(std::is_unsigned_v<I> && sizeof(I) == sizeof(std::uint64_t));
    v = static_cast<I>(integerCell(name));
  }
  void flag(std::string_view name, bool& v);
  void text(std::string_view name, std::string& v) { v = next(name); }
  /// Throws CorruptError when the line has cells left over.
  void finish() const;

 private:
  const std::string& next(std::string_view name);
  double numberCell(std::string_view name);
  std::uint64_t integerCell(std::string_view name);
  std::vector<std::string> cells_;
  std::size_t at_ = 0;
  const std::string& line_;
};

/// One column of records for a front end: numbers (NaN where a cell is empty; flags 1 / 0,
/// integers as doubles) or texts.
struct RecordColumn {
  std::string name;  ///< the header cell without its unit ("time [s]" is "time")
  std::string unit;  ///< "" without one
  bool is_text = false;
  std::vector<double> numbers;     ///< !is_text
  std::vector<std::string> texts;  ///< is_text
};

/// Gathers records' fields into columns: visit every record in order with one collector.
class ColumnCollector {
 public:
  void number(std::string_view n, std::string_view u, double v) { at(n, u, false).numbers.push_back(v); }
  void optional(std::string_view n, std::string_view u, const std::optional<double>& v);
  void fixed(std::string_view n, std::string_view u, int, double v) { at(n, u, false).numbers.push_back(v); }
  template <class I>
  void integer(std::string_view n, std::string_view u, I v) {
    at(n, u, false).numbers.push_back(static_cast<double>(v));
  }
  void flag(std::string_view n, bool v) { at(n, "", false).numbers.push_back(v ? 1.0 : 0.0); }
  void text(std::string_view n, const std::string& v) { at(n, "", true).texts.push_back(v); }
  /// Starts the next record (call before visiting each one).
  void nextRecord() { field_ = 0; }
  /// Empties every column, keeping the names (after visiting a shape).
  void clearValues();
  const std::vector<RecordColumn>& columns() const { return columns_; }
  std::vector<RecordColumn> take() { return std::move(columns_); }

 private:
  RecordColumn& at(std::string_view n, std::string_view u, bool text);
  std::vector<RecordColumn> columns_;
  std::size_t field_ = 0;
};

/// The CSV line of `record` (visitFields with a CsvLineWriter).
template <class R>
std::string csvLine(const R& record) {
  CsvLineWriter w;
  visitFields(record, w);
  return w.line();
}

/// The header line of records shaped like `shape`.
template <class R>
std::string csvHeader(const R& shape) {
  CsvHeaderWriter w;
  visitFields(shape, w);
  return w.line();
}

/// Reads `line` into `record` (which has the right sizes). Throws CorruptError (CsvLineReader).
template <class R>
void readCsvLine(const std::string& line, R& record) {
  CsvLineReader r(line);
  visitFields(record, r);
  r.finish();
}

/// The columns of `records`, named after `shape` (a record of their sizes: the columns of no record
/// are empty, not absent).
template <class R>
std::vector<RecordColumn> recordColumns(const std::vector<R>& records, const R& shape) {
  ColumnCollector c;
  visitFields(shape, c);
  c.clearValues();
  for (const R& r : records) {
    c.nextRecord();
    visitFields(r, c);
  }
  return c.take();
}

}  // namespace symdock
