#include "handoff/export_format_detail.hpp"

#include "handoff/export_metadata.hpp"
#include "problems/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <string>
#include <vector>

namespace symdock::export_detail {

// ---------------------------------------------------------------------------------------------- csv
std::string renderCsv(const Json& meta, const SampleTable& tab) {
  std::string s;
  for (const auto& [key, value] : meta.items()) s += fmt::format("# {}: {}\n", key, value.dump());
  for (int c = 0; c < tab.cols(); ++c) {
    s += fmt::format("{}{} [{}]", c ? "," : "", tab.columns[c].name, tab.columns[c].unit);
  }
  s += '\n';
  for (int r = 0; r < tab.rows(); ++r) {
    for (int c = 0; c < tab.cols(); ++c) {
      if (c) s += ',';
      s += g17(tab.at(r, c));
    }
    s += '\n';
  }
  return s;
}

ExportFile readCsv(const std::string& path, const std::string& bytes) {
  ExportFile f;
  f.format = "csv";
  Json meta = Json::object();
  std::size_t i = 0;
  const std::vector<std::string> ls = lines(bytes);
  for (; i < ls.size() && ls[i].rfind("# ", 0) == 0; ++i) {
    const auto colon = ls[i].find(": ");
    if (colon == std::string::npos) corrupt(path, fmt::format("line {}: metadata line without ': '", i + 1));
    try {
      meta[ls[i].substr(2, colon - 2)] = Json::parse(ls[i].substr(colon + 2));
    } catch (const Json::parse_error&) {
      corrupt(path, fmt::format("line {}: metadata value is not JSON", i + 1));
    }
  }
  const auto [J, rows] = metaSizes(path, meta);
  f.table = emptyTable(J);
  if (i >= ls.size()) corrupt(path, "no header row");
  std::string header;
  for (int c = 0; c < f.table.cols(); ++c) {
    header += fmt::format("{}{} [{}]", c ? "," : "", f.table.columns[c].name, f.table.columns[c].unit);
  }
  if (ls[i] != header) corrupt(path, fmt::format("line {}: header row is not the expected columns", i + 1));
  ++i;
  for (; i < ls.size(); ++i) {
    const std::vector<std::string> cells = split(ls[i], ',');
    if (static_cast<int>(cells.size()) != f.table.cols()) {
      corrupt(path, fmt::format("line {}: {} values, expected {}", i + 1, cells.size(), f.table.cols()));
    }
    std::string canonical;
    for (const std::string& c : cells) {
      const auto v = parseDouble(c);
      if (!v) corrupt(path, fmt::format("line {}: \"{}\" is not a finite number", i + 1, c));
      f.table.data.push_back(*v);
      if (!canonical.empty()) canonical += ',';
      canonical += g17(*v);
    }
    if (canonical != ls[i] && !f.text_mismatch) {
      f.text_mismatch = fmt::format("line {}: the row is not the %.17g text of the values it reads as", i + 1);
    }
  }
  f.meta = std::move(meta);
  f.full_table = true;
  return f;
}

// --------------------------------------------------------------------------------------------- json
std::string renderJson(const Json& meta, const SampleTable& tab) {
  Json j;
  j["metadata"] = meta;
  Json cols = Json::array();
  for (const Column& c : tab.columns) cols.push_back({{"name", c.name}, {"unit", c.unit}});
  j["columns"] = cols;
  Json data = Json::object();
  for (int c = 0; c < tab.cols(); ++c) {
    std::vector<double> v(static_cast<std::size_t>(tab.rows()));
    for (int r = 0; r < tab.rows(); ++r) v[static_cast<std::size_t>(r)] = tab.at(r, c);
    data[tab.columns[c].name] = v;
  }
  j["data"] = data;
  return j.dump(1) + "\n";
}

ExportFile readJson(const std::string& path, const std::string& bytes) {
  ExportFile f;
  f.format = "json";
  Json j;
  try {
    j = Json::parse(bytes);
  } catch (const Json::parse_error& e) {
    corrupt(path, fmt::format("not JSON ({})", e.what()));
  }
  if (!j.is_object() || !j.contains("metadata") || !j["metadata"].is_object()) corrupt(path, "no metadata object");
  f.meta = j["metadata"];
  const auto [J, rows] = metaSizes(path, f.meta);
  f.table = emptyTable(J);
  if (!j.contains("data") || !j["data"].is_object()) corrupt(path, "no data object");
  const Json& data = j["data"];
  std::vector<std::vector<double>> cols;
  for (const Column& c : f.table.columns) {
    if (!data.contains(c.name) || !data[c.name].is_array()) corrupt(path, fmt::format("data.{}: missing", c.name));
    std::vector<double> v;
    for (const Json& x : data[c.name]) {
      if (!x.is_number()) corrupt(path, fmt::format("data.{}: not a number", c.name));
      v.push_back(x.get<double>());
    }
    if (!cols.empty() && v.size() != cols.front().size()) corrupt(path, fmt::format("data.{}: wrong length", c.name));
    cols.push_back(std::move(v));
  }
  for (std::size_t r = 0; r < cols.front().size(); ++r) {
    for (const auto& c : cols) f.table.data.push_back(c[r]);
  }
  f.full_table = true;
  return f;
}

// ----------------------------------------------------------------------------------------- c-header
namespace {

constexpr const char* kCTableDecl = "symdock_plan_table[SYMDOCK_PLAN_ROWS][SYMDOCK_PLAN_COLS] = {";

/// The rows of symdock_plan_table as written after its declaration's "{", up to its "};".
std::string cTableRows(const SampleTable& tab) {
  std::string s = "\n";
  for (int r = 0; r < tab.rows(); ++r) {
    s += "  {";
    for (int c = 0; c < tab.cols(); ++c) s += fmt::format("{}{}", c ? ", " : "", g17(tab.at(r, c)));
    s += r + 1 < tab.rows() ? "},\n" : "}\n";
  }
  return s;
}

std::optional<long long> defineValue(const std::string& bytes, const std::string& name) {
  const std::string key = "#define " + name + " ";
  const auto p = bytes.find(key);
  if (p == std::string::npos) return std::nullopt;
  const std::size_t a = p + key.size();
  const std::string tok = bytes.substr(a, bytes.find_first_of(" \n", a) - a);
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(tok.c_str(), &end, 0);
  std::string rest(end);
  if (end == tok.c_str() || errno == ERANGE || (!rest.empty() && rest != "UL")) return std::nullopt;
  return v;
}

}  // namespace

std::string renderCHeader(const Json& meta, const SampleTable& tab) {
  std::string s = fmt::format("/* symdock export (c-header), schema {} version {}: the sampled docking plan of {}.\n",
                              kExportSchema, kExportVersion, meta["problem"]["name"].get<std::string>());
  s += " * Self-contained C99 (and C++) header: include it in ONE translation unit and use both arrays.\n";
  s += " * Rows: samples; columns: symdock_plan_columns (units in brackets). SYMDOCK_PLAN_CRC32 is the\n";
  s += " * CRC-32/ISO-HDLC of symdock_plan_table as little-endian IEEE-754 float64, row-major. */\n";
  s += kCMetaBegin;
  s += dumpJsonForComment(meta);
  s += "\n*/\n#ifndef SYMDOCK_PLAN_H\n#define SYMDOCK_PLAN_H\n\n";
  s += fmt::format("#define SYMDOCK_PLAN_SCHEMA_VERSION {}\n", kExportVersion);
  s += fmt::format("#define SYMDOCK_PLAN_ROWS {}\n", tab.rows());
  s += fmt::format("#define SYMDOCK_PLAN_COLS {}\n", tab.cols());
  s += fmt::format("#define SYMDOCK_PLAN_JOINTS {}\n", tab.joints);
  s += fmt::format("#define SYMDOCK_PLAN_PERIOD {} /* s */\n", g17(meta["sample_period"].get<double>()));
  s += fmt::format("#define SYMDOCK_PLAN_DURATION {} /* s */\n", g17(meta["duration"].get<double>()));
  s += fmt::format("#define SYMDOCK_PLAN_CRC32 {}UL\n\n", crcHex(tab.crc()));
  s += "static const char *const symdock_plan_columns[SYMDOCK_PLAN_COLS] = {\n";
  for (int c = 0; c < tab.cols(); ++c) {
    s += fmt::format("  \"{} [{}]\"{}\n", tab.columns[c].name, tab.columns[c].unit, c + 1 < tab.cols() ? "," : "");
  }
  s += "};\n\nstatic const double ";
  s += kCTableDecl;
  s += cTableRows(tab);
  s += "};\n\n#endif /* SYMDOCK_PLAN_H */\n";
  return s;
}

ExportFile readCHeader(const std::string& path, const std::string& bytes) {
  ExportFile f;
  f.format = "c-header";
  const auto mb = bytes.find(kCMetaBegin);
  const auto me = bytes.find("\n*/", mb == std::string::npos ? 0 : mb);
  if (mb == std::string::npos || me == std::string::npos) corrupt(path, "no symdock-metadata comment");
  const std::size_t a = mb + std::string(kCMetaBegin).size();
  f.meta = parseMetaJson(path, bytes.substr(a, me - a));
  const auto [J, rows] = metaSizes(path, f.meta);
  f.table = emptyTable(J);
  const auto drows = defineValue(bytes, "SYMDOCK_PLAN_ROWS"), dcols = defineValue(bytes, "SYMDOCK_PLAN_COLS");
  const auto dcrc = defineValue(bytes, "SYMDOCK_PLAN_CRC32");
  if (!drows || !dcols || !dcrc) corrupt(path, "a #define SYMDOCK_PLAN_ROWS / _COLS / _CRC32 is missing or malformed");
  if (*dcols != f.table.cols()) corrupt(path, fmt::format("SYMDOCK_PLAN_COLS {} != {} columns", *dcols, f.table.cols()));
  if (crcHex(static_cast<std::uint32_t>(*dcrc)) != metaString(f.meta, "crc32")) {
    corrupt(path, fmt::format("SYMDOCK_PLAN_CRC32 {} != metadata crc32 {}", crcHex(static_cast<std::uint32_t>(*dcrc)),
                              metaString(f.meta, "crc32")));
  }
  const std::string decl = kCTableDecl;
  const auto tp = bytes.find(decl);
  if (tp == std::string::npos) corrupt(path, "no symdock_plan_table");
  std::size_t p = tp + decl.size();
  const auto end = bytes.find("};", p);
  if (end == std::string::npos) corrupt(path, "symdock_plan_table is not terminated");
  int row = 0;
  while (true) {
    const auto open = bytes.find('{', p);
    if (open == std::string::npos || open > end) break;
    const auto close = bytes.find('}', open);
    if (close == std::string::npos || close > end) corrupt(path, fmt::format("table row {} is not terminated", row + 1));
    const std::vector<std::string> cells = split(bytes.substr(open + 1, close - open - 1), ',');
    if (static_cast<int>(cells.size()) != f.table.cols()) corrupt(path, fmt::format("table row {}: {} values", row + 1, cells.size()));
    for (const std::string& c : cells) {
      const auto v = parseDouble(trim(c));
      if (!v) corrupt(path, fmt::format("table row {}: \"{}\" is not a number", row + 1, trim(c)));
      f.table.data.push_back(*v);
    }
    ++row;
    p = close + 1;
  }
  if (row != *drows) corrupt(path, fmt::format("SYMDOCK_PLAN_ROWS {} != {} table rows", *drows, row));
  const std::string text = bytes.substr(tp + decl.size(), end - tp - decl.size());
  const std::string canonical = cTableRows(f.table);
  if (text != canonical) {
    const auto at = std::mismatch(text.begin(), text.end(), canonical.begin(), canonical.end()).first - text.begin();
    f.text_mismatch = fmt::format("symdock_plan_table row {}: not the %.17g text of the values it reads as",
                                  std::max<std::ptrdiff_t>(1, std::count(text.begin(), text.begin() + at, '\n')));
  }
  f.full_table = true;
  return f;
}
}  // namespace symdock::export_detail
