#include "export_formats.hpp"

#include <fmt/format.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <numbers>
#include <sstream>

namespace symdock::cli {

namespace {

constexpr const char* kRos2MetaPrefix = "# symdock-metadata: ";
constexpr const char* kAemMetaPrefix = "COMMENT symdock-metadata ";
constexpr const char* kCMetaBegin = "/* symdock-metadata\n";
constexpr std::size_t kAemChunk = 180;  // JSON characters per COMMENT line (KVN lines stay short)

[[noreturn]] void corrupt(const std::string& path, const std::string& why) {
  throw CorruptError(fmt::format("{}: corrupt export: {}", path, why));
}

std::string g17(double v) { return fmt::format("{:.17g}", v); }

/// The whole of `text` as a double (strtod: the %.17g text parses back to the same double).
std::optional<double> parseDouble(const std::string& text) {
  if (text.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::size_t a = 0;
  while (a < text.size()) {
    const std::size_t b = text.find('\n', a);
    if (b == std::string::npos) {
      v.push_back(text.substr(a));
      break;
    }
    v.push_back(text.substr(a, b - a));
    a = b + 1;
  }
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> v;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) v.push_back(cur);
  if (!s.empty() && s.back() == sep) v.emplace_back();
  return v;
}

Json parseMetaJson(const std::string& path, const std::string& text) {
  try {
    Json m = Json::parse(text);
    if (!m.is_object()) corrupt(path, "the metadata is not a JSON object");
    return m;
  } catch (const Json::parse_error& e) {
    corrupt(path, fmt::format("the metadata is not JSON ({})", e.what()));
  }
}

/// metadata["joint_count"] and ["sample_count"], checked.
std::pair<int, int> metaSizes(const std::string& path, const Json& m) {
  if (!m.contains("joint_count") || !m["joint_count"].is_number_integer() || m["joint_count"].get<int>() < 1 ||
      !m.contains("sample_count") || !m["sample_count"].is_number_integer() || m["sample_count"].get<int>() < 1) {
    corrupt(path, "metadata.joint_count / sample_count missing or not positive integers");
  }
  return {m["joint_count"].get<int>(), m["sample_count"].get<int>()};
}

SampleTable emptyTable(int J) {
  SampleTable t;
  t.joints = J;
  t.columns = tableColumns(J);
  return t;
}

std::string dumpJsonForComment(const Json& m) {
  std::string s = m.dump();
  // Inside a C comment "*/" would end it; "\/" is JSON's escape of '/', read back as '/'.
  for (std::size_t p = s.find("*/"); p != std::string::npos; p = s.find("*/", p + 3)) s.replace(p, 2, "*\\/");
  return s;
}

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
    for (const std::string& c : cells) {
      const auto v = parseDouble(c);
      if (!v) corrupt(path, fmt::format("line {}: \"{}\" is not a finite number", i + 1, c));
      f.table.data.push_back(*v);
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
  s += "};\n\nstatic const double symdock_plan_table[SYMDOCK_PLAN_ROWS][SYMDOCK_PLAN_COLS] = {\n";
  for (int r = 0; r < tab.rows(); ++r) {
    s += "  {";
    for (int c = 0; c < tab.cols(); ++c) s += fmt::format("{}{}", c ? ", " : "", g17(tab.at(r, c)));
    s += r + 1 < tab.rows() ? "},\n" : "}\n";
  }
  s += "};\n\n#endif /* SYMDOCK_PLAN_H */\n";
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
  if (crcHex(static_cast<std::uint32_t>(*dcrc)) != f.meta.value("crc32", "")) {
    corrupt(path, fmt::format("SYMDOCK_PLAN_CRC32 {} != metadata crc32 {}", crcHex(static_cast<std::uint32_t>(*dcrc)),
                              f.meta.value("crc32", "")));
  }
  const std::string decl = "symdock_plan_table[SYMDOCK_PLAN_ROWS][SYMDOCK_PLAN_COLS] = {";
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
  f.full_table = true;
  return f;
}

// --------------------------------------------------------------------------------------------- ros2
struct Ros2Time {
  std::int64_t sec = 0;
  std::int64_t nanosec = 0;
};
Ros2Time ros2Time(double t) {
  const auto ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  return {ns / 1000000000, ns % 1000000000};
}

std::uint32_t ros2ContentCrc(const std::vector<Ros2Time>& times, const SampleTable& tab) {
  std::vector<double> v;
  for (int r = 0; r < tab.rows(); ++r) {
    v.push_back(static_cast<double>(times[static_cast<std::size_t>(r)].sec));
    v.push_back(static_cast<double>(times[static_cast<std::size_t>(r)].nanosec));
    for (int c = 1; c <= 4 * tab.joints; ++c) v.push_back(tab.at(r, c));
  }
  return crc32Doubles(v);
}

std::string renderRos2(Json meta, const SampleTable& tab) {
  std::vector<Ros2Time> times;
  for (int r = 0; r < tab.rows(); ++r) times.push_back(ros2Time(tab.at(r, 0)));
  meta["content_crc32"] = crcHex(ros2ContentCrc(times, tab));
  meta["content_crc32_covers"] = "per point: time_from_start sec, nanosec, positions, velocities, accelerations, effort (float64 LE)";
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "header" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "stamp" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "sec" << YAML::Value << 0
      << YAML::Key << "nanosec" << YAML::Value << 0 << YAML::EndMap;
  out << YAML::Key << "frame_id" << YAML::Value << "symdock_inertial" << YAML::EndMap;
  out << YAML::Key << "joint_names" << YAML::Value << YAML::Flow << jointNames(tab.joints);
  out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
  const char* keys[4] = {"positions", "velocities", "accelerations", "effort"};
  for (int r = 0; r < tab.rows(); ++r) {
    out << YAML::BeginMap;
    for (int b = 0; b < 4; ++b) {
      std::vector<double> v;
      for (int j = 0; j < tab.joints; ++j) v.push_back(tab.at(r, 1 + b * tab.joints + j));
      out << YAML::Key << keys[b] << YAML::Value << YAML::Flow << v;
    }
    out << YAML::Key << "time_from_start" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "sec"
        << YAML::Value << times[static_cast<std::size_t>(r)].sec << YAML::Key << "nanosec" << YAML::Value
        << times[static_cast<std::size_t>(r)].nanosec << YAML::EndMap;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw InternalError(fmt::format("internal error: yaml-cpp: {}", out.GetLastError()));
  return std::string(kRos2MetaPrefix) + meta.dump() + "\n# trajectory_msgs/msg/JointTrajectory\n" + out.c_str() + "\n";
}

ExportFile readRos2(const std::string& path, const std::string& bytes) {
  ExportFile f;
  f.format = "ros2";
  const std::string first = bytes.substr(0, bytes.find('\n'));
  f.meta = parseMetaJson(path, first.substr(std::string(kRos2MetaPrefix).size()));
  const auto [J, rows] = metaSizes(path, f.meta);
  f.table = emptyTable(J);
  std::vector<Ros2Time> times;
  try {
    const YAML::Node root = YAML::Load(bytes);
    const YAML::Node names = root["joint_names"];
    if (!names || !names.IsSequence() || names.as<std::vector<std::string>>() != jointNames(J)) {
      corrupt(path, "joint_names are not the metadata's");
    }
    const YAML::Node points = root["points"];
    if (!points || !points.IsSequence()) corrupt(path, "no points");
    const char* keys[4] = {"positions", "velocities", "accelerations", "effort"};
    for (std::size_t i = 0; i < points.size(); ++i) {
      const YAML::Node p = points[i];
      Ros2Time t{p["time_from_start"]["sec"].as<std::int64_t>(), p["time_from_start"]["nanosec"].as<std::int64_t>()};
      if (t.nanosec < 0 || t.nanosec >= 1000000000) corrupt(path, fmt::format("points[{}].time_from_start.nanosec out of range", i));
      times.push_back(t);
      f.table.data.push_back(static_cast<double>(t.sec) + 1e-9 * static_cast<double>(t.nanosec));
      for (int b = 0; b < 4; ++b) {
        const std::vector<double> v = p[keys[b]].as<std::vector<double>>();
        if (static_cast<int>(v.size()) != J) corrupt(path, fmt::format("points[{}].{}: {} values, expected {}", i, keys[b], v.size(), J));
        for (double x : v) {
          if (!std::isfinite(x)) corrupt(path, fmt::format("points[{}].{}: not finite", i, keys[b]));
          f.table.data.push_back(x);
        }
      }
      for (int k = 0; k < 4; ++k) f.table.data.push_back(0.0);  // end A and base: not in this format
    }
  } catch (const YAML::Exception& e) {
    corrupt(path, fmt::format("YAML: {}", e.what()));
  }
  f.content_crc = ros2ContentCrc(times, f.table);
  f.content_crc_key = "content_crc32";
  return f;
}

// --------------------------------------------------------------------------------------------- hdf5
struct H5Handle {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  ~H5Handle() {
    if (id >= 0 && close) close(id);
  }
};

void h5check(herr_t status, const char* what) {
  if (status < 0) throw InternalError(fmt::format("internal error: HDF5: {} failed", what));
}

std::string renderHdf5(const Json& meta, const SampleTable& tab) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  H5Handle fapl{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
  h5check(H5Pset_fapl_core(fapl.id, 1 << 20, /*backing_store=*/0), "H5Pset_fapl_core");
  H5Handle file{H5Fcreate("symdock_export.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id), H5Fclose};
  h5check(static_cast<herr_t>(file.id), "H5Fcreate (in memory)");
  const hid_t f = file.id;
  const auto rows = static_cast<hsize_t>(tab.rows());
  auto dataset = [&](const char* name, int c0, int ncols, const std::string& unit, const std::string& cols) {
    std::vector<double> v;
    for (int r = 0; r < tab.rows(); ++r) {
      for (int c = c0; c < c0 + ncols; ++c) v.push_back(tab.at(r, c));
    }
    const hsize_t dims[2] = {rows, static_cast<hsize_t>(ncols)};
    h5check(H5LTmake_dataset_double(f, name, ncols == 1 ? 1 : 2, dims, v.data()), name);
    h5check(H5LTset_attribute_string(f, name, "units", unit.c_str()), "units attribute");
    h5check(H5LTset_attribute_string(f, name, "columns", cols.c_str()), "columns attribute");
  };
  std::string all_cols, all_units;
  for (const Column& c : tab.columns) {
    all_cols += (all_cols.empty() ? "" : ",") + c.name;
    all_units += (all_units.empty() ? "" : ",") + c.unit;
  }
  auto names = [&](int c0, int n) {
    std::string s;
    for (int c = c0; c < c0 + n; ++c) s += (s.empty() ? "" : ",") + tab.columns[c].name;
    return s;
  };
  const int J = tab.joints;
  dataset("samples", 0, tab.cols(), all_units, all_cols);
  dataset("time", 0, 1, "s", "t");
  dataset("positions", tab.colTheta(0), J, "rad", names(tab.colTheta(0), J));
  dataset("velocities", tab.colRate(0), J, "rad/s", names(tab.colRate(0), J));
  dataset("accelerations", tab.colAccel(0), J, "rad/s^2", names(tab.colAccel(0), J));
  dataset("efforts", tab.colTorque(0), J, "N m", names(tab.colTorque(0), J));
  dataset("end_a", tab.colEndA(), 2, "m", "end_a_x,end_a_y");
  dataset("base_attitude", tab.colBase(), 1, "rad", "base_attitude");
  dataset("base_rate", tab.colBase() + 1, 1, "rad/s", "base_rate");
  h5check(H5LTset_attribute_string(f, "/", "schema", kExportSchema), "schema attribute");
  const int version = kExportVersion;
  h5check(H5LTset_attribute_int(f, "/", "schema_version", &version, 1), "schema_version attribute");
  const unsigned int crc = tab.crc();
  h5check(H5LTset_attribute_uint(f, "/", "crc32", &crc, 1), "crc32 attribute");
  const double period = meta["sample_period"].get<double>(), duration = meta["duration"].get<double>();
  h5check(H5LTset_attribute_double(f, "/", "sample_period", &period, 1), "sample_period attribute");
  h5check(H5LTset_attribute_double(f, "/", "duration", &duration, 1), "duration attribute");
  const int count = tab.rows();
  h5check(H5LTset_attribute_int(f, "/", "sample_count", &count, 1), "sample_count attribute");
  h5check(H5LTset_attribute_int(f, "/", "joint_count", &J, 1), "joint_count attribute");
  // The most used metadata fields as plain attributes too (h5dump -A shows them); "metadata" has all.
  const std::pair<const char*, std::string> strings[] = {
      {"problem", meta["problem"]["name"].get<std::string>()},   {"problem_sha256", meta["problem"]["sha256"].get<std::string>()},
      {"objective", meta["objective"].get<std::string>()},       {"planner", meta["planner"].get<std::string>()},
      {"created", meta["created"].get<std::string>()},           {"epoch", meta["epoch"].get<std::string>()},
      {"symdock_version", meta["symdock_version"].get<std::string>()}};
  for (const auto& [key, value] : strings) h5check(H5LTset_attribute_string(f, "/", key, value.c_str()), key);
  const double scale = meta["time_scale"].get<double>();
  h5check(H5LTset_attribute_double(f, "/", "time_scale", &scale, 1), "time_scale attribute");
  h5check(H5LTset_attribute_string(f, "/", "metadata", meta.dump().c_str()), "metadata attribute");
  h5check(H5Fflush(f, H5F_SCOPE_GLOBAL), "H5Fflush");
  const ssize_t size = H5Fget_file_image(f, nullptr, 0);
  if (size <= 0) throw InternalError("internal error: HDF5: H5Fget_file_image failed");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(f, bytes.data(), bytes.size()) != size) throw InternalError("internal error: HDF5: H5Fget_file_image failed");
  return bytes;
}

ExportFile readHdf5(const std::string& path, const std::string& bytes) {
  ExportFile f;
  f.format = "hdf5";
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::string image = bytes;  // H5LTopen_file_image copies it (flags 0)
  H5Handle file{H5LTopen_file_image(image.data(), image.size(), 0), H5Fclose};
  if (file.id < 0) corrupt(path, "HDF5: the file image cannot be opened");
  const hid_t h = file.id;
  hsize_t dims[2] = {0, 0};
  H5T_class_t cls;
  size_t tsize = 0;
  int rank = 0;
  if (H5LTget_attribute_info(h, "/", "metadata", dims, &cls, &tsize) < 0 || cls != H5T_STRING) {
    corrupt(path, "HDF5: no metadata attribute");
  }
  std::string meta(tsize + 1, '\0');
  if (H5LTget_attribute_string(h, "/", "metadata", meta.data()) < 0) corrupt(path, "HDF5: metadata attribute unreadable");
  meta.resize(std::strlen(meta.c_str()));
  f.meta = parseMetaJson(path, meta);
  const auto [J, rows] = metaSizes(path, f.meta);
  f.table = emptyTable(J);
  unsigned int crc = 0;
  if (H5LTget_attribute_uint(h, "/", "crc32", &crc) < 0) corrupt(path, "HDF5: no crc32 attribute");
  if (crcHex(crc) != f.meta.value("crc32", "")) {
    corrupt(path, fmt::format("HDF5: crc32 attribute {} != metadata crc32 {}", crcHex(crc), f.meta.value("crc32", "")));
  }
  if (H5LTget_dataset_ndims(h, "samples", &rank) < 0 || rank != 2 ||
      H5LTget_dataset_info(h, "samples", dims, &cls, &tsize) < 0 || cls != H5T_FLOAT) {
    corrupt(path, "HDF5: no 2-D float dataset \"samples\"");
  }
  if (static_cast<int>(dims[1]) != f.table.cols()) corrupt(path, fmt::format("HDF5: samples has {} columns, expected {}", dims[1], f.table.cols()));
  f.table.data.resize(static_cast<std::size_t>(dims[0] * dims[1]));
  if (H5LTread_dataset_double(h, "samples", f.table.data.data()) < 0) corrupt(path, "HDF5: samples unreadable");
  // The block datasets must be the samples' columns, bit for bit (the CRC covers "samples").
  const SampleTable& tab = f.table;
  const struct {
    const char* name;
    int c0, n;
  } blocks[] = {{"time", 0, 1},
                {"positions", tab.colTheta(0), J},
                {"velocities", tab.colRate(0), J},
                {"accelerations", tab.colAccel(0), J},
                {"efforts", tab.colTorque(0), J},
                {"end_a", tab.colEndA(), 2},
                {"base_attitude", tab.colBase(), 1},
                {"base_rate", tab.colBase() + 1, 1}};
  for (const auto& b : blocks) {
    hsize_t bd[2] = {0, 0};
    if (H5LTget_dataset_info(h, b.name, bd, &cls, &tsize) < 0 || bd[0] != dims[0]) corrupt(path, fmt::format("HDF5: dataset {} missing or of the wrong size", b.name));
    std::vector<double> v(static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(b.n));
    if (H5LTread_dataset_double(h, b.name, v.data()) < 0) corrupt(path, fmt::format("HDF5: dataset {} unreadable", b.name));
    for (int r = 0; r < tab.rows(); ++r) {
      for (int c = 0; c < b.n; ++c) {
        if (std::bit_cast<std::uint64_t>(v[static_cast<std::size_t>(r * b.n + c)]) != std::bit_cast<std::uint64_t>(tab.at(r, b.c0 + c))) {
          corrupt(path, fmt::format("HDF5: dataset {} differs from samples at row {}, column {}", b.name, r + 1, b.c0 + c + 1));
        }
      }
    }
  }
  f.full_table = true;
  return f;
}

// ---------------------------------------------------------------------------------------- ccsds-aem
std::string aemDataLine(const std::string& epoch, double psi, double rate) {
  // Planar rotation about Z (the structure's normal) by psi: q = (0, 0, sin(psi/2); cos(psi/2)).
  return fmt::format("{} {} {} {} {} {} {} {}\n", epoch, g17(0.0), g17(0.0), g17(std::sin(0.5 * psi)),
                     g17(std::cos(0.5 * psi)), g17(0.0), g17(0.0), g17(rate * kRadToDeg));
}

std::pair<std::int64_t, std::int64_t> epochOf(const Json& meta) {
  const auto e = parseIso8601(meta["epoch"].get<std::string>());
  if (!e) throw InternalError("internal error: metadata.epoch is not ISO 8601");
  return *e;
}

std::string renderAem(Json meta, const SampleTable& tab) {
  const auto [s0, ns0] = epochOf(meta);
  auto at = [&](double t) { return formatIso8601(s0, ns0 + std::llround(t * 1e9)); };
  std::string data;
  for (int r = 0; r < tab.rows(); ++r) data += aemDataLine(at(tab.at(r, 0)), tab.at(r, tab.colBase()), tab.at(r, tab.colBase() + 1));
  meta["content_crc32"] = crcHex(crc32(data));
  meta["content_crc32_covers"] = "the bytes of the data lines between DATA_START and DATA_STOP, each with its newline";
  const std::string name = meta["problem"]["name"].get<std::string>();
  std::string s = "CCSDS_AEM_VERS = 2.0\n";
  // Header comments come right after the version line (504.0-B-2): the metadata JSON in chunks.
  const std::string json = meta.dump();
  for (std::size_t p = 0; p < json.size(); p += kAemChunk) s += kAemMetaPrefix + json.substr(p, kAemChunk) + "\n";
  const std::string created = meta["created"].get<std::string>();
  s += fmt::format("CREATION_DATE = {}\n", created.substr(0, created.size() - (created.back() == 'Z' ? 1 : 0)));
  s += "ORIGINATOR = SYMDOCK\n";
  s += "\nMETA_START\n";
  s += "COMMENT predicted attitude of link 1 (the end A link) from the validation flight on the true dynamics\n";
  s += "COMMENT planar rotation about Z, the structure's normal; SYMDOCK_INERTIAL: origin at the system CoM, axes of the reference frame at t = 0\n";
  s += fmt::format("OBJECT_NAME = {} LINK 1\n", name);
  s += fmt::format("OBJECT_ID = SYMDOCK-{}\n", meta["problem"]["sha256"].get<std::string>().substr(0, 12));
  s += "REF_FRAME_A = SYMDOCK_INERTIAL\n";
  s += "REF_FRAME_B = SC_BODY_1\n";
  s += "TIME_SYSTEM = UTC\n";
  s += fmt::format("START_TIME = {}\n", at(tab.at(0, 0)));
  s += fmt::format("STOP_TIME = {}\n", at(tab.at(tab.rows() - 1, 0)));
  s += "ATTITUDE_TYPE = QUATERNION/ANGVEL\n";
  s += "QUATERNION_TYPE = LAST\n";
  s += "META_STOP\n\nDATA_START\n";
  s += data;
  s += "DATA_STOP\n";
  return s;
}

ExportFile readAem(const std::string& path, const std::string& bytes) {
  ExportFile f;
  f.format = "ccsds-aem";
  const std::vector<std::string> ls = lines(bytes);
  std::string json, data;
  std::map<std::string, std::string> kv;
  std::vector<std::string> data_lines;
  enum { Header, Meta, Between, Data, After } state = Header;
  for (std::size_t i = 0; i < ls.size(); ++i) {
    const std::string& l = ls[i];
    if (state == Data) {
      if (l == "DATA_STOP") {
        state = After;
        continue;
      }
      if (l.rfind("COMMENT", 0) == 0) continue;
      data_lines.push_back(l);
      data += l + "\n";
      continue;
    }
    if (l.rfind(kAemMetaPrefix, 0) == 0) {
      json += l.substr(std::string(kAemMetaPrefix).size());
      continue;
    }
    if (trim(l).empty() || l.rfind("COMMENT", 0) == 0) continue;
    if (l == "META_START") { state = Meta; continue; }
    if (l == "META_STOP") { state = Between; continue; }
    if (l == "DATA_START") { state = Data; continue; }
    const auto eq = l.find('=');
    if (eq == std::string::npos) corrupt(path, fmt::format("line {}: not KEY = value", i + 1));
    kv[trim(l.substr(0, eq))] = trim(l.substr(eq + 1));
  }
  if (state != After) corrupt(path, "no DATA_START ... DATA_STOP section");
  {  // The data lines' CRC first: a changed digit is a CRC mismatch, whatever it did to the line.
    const Json m = parseMetaJson(path, json);
    const std::string want = m.value("content_crc32", "");
    if (want != crcHex(crc32(data))) {
      throw CorruptError(fmt::format("{} (ccsds-aem): CRC mismatch: metadata content_crc32 = {}, computed from the file's data {}",
                                           path, want.empty() ? "(missing)" : want, crcHex(crc32(data))));
    }
  }
  if (kv["CCSDS_AEM_VERS"] != "2.0") corrupt(path, "CCSDS_AEM_VERS is not 2.0");
  for (const char* k : {"CREATION_DATE", "ORIGINATOR", "OBJECT_NAME", "OBJECT_ID", "REF_FRAME_A", "REF_FRAME_B", "TIME_SYSTEM",
                        "START_TIME", "STOP_TIME", "ATTITUDE_TYPE"}) {
    if (kv[k].empty()) corrupt(path, fmt::format("keyword {} missing", k));
  }
  if (kv["ATTITUDE_TYPE"] != "QUATERNION/ANGVEL" || kv["QUATERNION_TYPE"] != "LAST" || kv["TIME_SYSTEM"] != "UTC") {
    corrupt(path, "ATTITUDE_TYPE / QUATERNION_TYPE / TIME_SYSTEM are not QUATERNION/ANGVEL, LAST, UTC");
  }
  f.meta = parseMetaJson(path, json);
  const auto [J, rows] = metaSizes(path, f.meta);
  f.table = emptyTable(J);
  const auto start = parseIso8601(kv["START_TIME"]);
  if (!start) corrupt(path, "START_TIME is not an ISO 8601 UTC time");
  for (std::size_t i = 0; i < data_lines.size(); ++i) {
    std::istringstream in(data_lines[i]);
    std::string tok;
    std::vector<std::string> toks;
    while (in >> tok) toks.push_back(tok);
    if (toks.size() != 8) corrupt(path, fmt::format("data line {}: {} fields, expected 8 (epoch Q1 Q2 Q3 QC ANGVEL_X ANGVEL_Y ANGVEL_Z)", i + 1, toks.size()));
    const auto e = parseIso8601(toks[0]);
    if (!e) corrupt(path, fmt::format("data line {}: bad epoch \"{}\"", i + 1, toks[0]));
    double v[7];
    for (int k = 0; k < 7; ++k) {
      const auto x = parseDouble(toks[static_cast<std::size_t>(k) + 1]);
      if (!x) corrupt(path, fmt::format("data line {}: \"{}\" is not a number", i + 1, toks[static_cast<std::size_t>(k) + 1]));
      v[k] = *x;
    }
    const double t = static_cast<double>(e->first - start->first) + 1e-9 * static_cast<double>(e->second - start->second);
    std::vector<double> row(static_cast<std::size_t>(f.table.cols()), 0.0);
    row[0] = t;
    row[static_cast<std::size_t>(f.table.colBase())] = 2.0 * std::atan2(v[2], v[3]);
    row[static_cast<std::size_t>(f.table.colBase()) + 1] = v[6] / kRadToDeg;
    f.table.data.insert(f.table.data.end(), row.begin(), row.end());
  }
  f.content_crc = crc32(data);
  f.content_crc_key = "content_crc32";
  f.joints = false;
  return f;
}

}  // namespace

const std::vector<std::string>& exportFormats() {
  static const std::vector<std::string> v{"csv", "json", "c-header", "ros2", "hdf5", "ccsds-aem"};
  return v;
}

std::string defaultExportName(const std::string& format) {
  if (format == "c-header") return "export.h";
  if (format == "ros2") return "export.ros2.yaml";
  if (format == "hdf5") return "export.h5";
  if (format == "ccsds-aem") return "export.aem";
  return "export." + format;
}

std::string renderExport(const std::string& format, Json meta, const SampleTable& table) {
  if (format == "csv") return renderCsv(meta, table);
  if (format == "json") return renderJson(meta, table);
  if (format == "c-header") return renderCHeader(meta, table);
  if (format == "ros2") return renderRos2(std::move(meta), table);
  if (format == "hdf5") return renderHdf5(meta, table);
  if (format == "ccsds-aem") return renderAem(std::move(meta), table);
  throw UsageError(fmt::format("unknown format {}", format));
}

ExportFile readExport(const std::string& path, const std::string& bytes) {
  ExportFile f;
  if (bytes.rfind("\x89HDF\r\n\x1a\n", 0) == 0) {
    f = readHdf5(path, bytes);
  } else if (bytes.rfind("CCSDS_AEM_VERS", 0) == 0) {
    f = readAem(path, bytes);
  } else if (bytes.rfind("/* symdock export (c-header)", 0) == 0) {
    f = readCHeader(path, bytes);
  } else if (bytes.rfind(kRos2MetaPrefix, 0) == 0) {
    f = readRos2(path, bytes);
  } else if (bytes.rfind("# schema: ", 0) == 0) {
    f = readCsv(path, bytes);
  } else if (!bytes.empty() && bytes[0] == '{') {
    f = readJson(path, bytes);
  } else {
    corrupt(path, "not a symdock export in any of the formats csv, json, c-header, ros2, hdf5, ccsds-aem");
  }
  if (f.full_table) {
    f.content_crc = f.table.crc();
    f.content_crc_key = "crc32";
  }
  return f;
}

}  // namespace symdock::cli
