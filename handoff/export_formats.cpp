#include "handoff/export_format_detail.hpp"

#include "problems/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace symdock {

namespace export_detail {

[[noreturn]] void corrupt(const std::string& path, const std::string& why) {
  throw CorruptError(fmt::format("{}: corrupt export: {}", path, why));
}

std::string g17(double v) { return fmt::format("{:.17g}", v); }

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

std::pair<int, int> metaSizes(const std::string& path, const Json& m) {
  if (!m.contains("joint_count") || !m["joint_count"].is_number_integer() || m["joint_count"].get<int>() < 1 ||
      !m.contains("sample_count") || !m["sample_count"].is_number_integer() || m["sample_count"].get<int>() < 1) {
    corrupt(path, "metadata.joint_count / sample_count missing or not positive integers");
  }
  return {m["joint_count"].get<int>(), m["sample_count"].get<int>()};
}

std::string dumpJsonForComment(const Json& m) {
  std::string s = m.dump();
  // Inside a C comment "*/" would end it; "\/" is JSON's escape of '/', read back as '/'.
  for (std::size_t p = s.find("*/"); p != std::string::npos; p = s.find("*/", p + 3)) s.replace(p, 2, "*\\/");
  return s;
}

std::string metaString(const Json& meta, const char* key) {
  return meta.is_object() && meta.contains(key) && meta[key].is_string() ? meta[key].get<std::string>() : std::string();
}

}  // namespace export_detail

using namespace export_detail;

const std::vector<std::string>& exportFormats() {
  static const std::vector<std::string> v{"csv", "json", "c-header", "ros2", "hdf5", "ccsds-aem"};
  return v;
}

const std::vector<std::string>& exportFormatNames() {
  static const std::vector<std::string> v{"csv", "json", "c-header", "ros2", "hdf5", "ccsds-aem", "flight-c"};
  return v;
}

std::string defaultExportName(const std::string& format) {
  if (std::find(exportFormatNames().begin(), exportFormatNames().end(), format) == exportFormatNames().end()) {
    throw UsageError(
        fmt::format("unknown export format '{}' (one of csv, json, c-header, ros2, hdf5, ccsds-aem, flight-c)", format));
  }
  if (format == "flight-c") return "flight-c";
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
  throw UsageError(fmt::format("unknown export format '{}' (one of csv, json, c-header, ros2, hdf5, ccsds-aem)", format));
}

ExportFile readExport(const std::string& path, const std::string& bytes) {
  ExportFile f;
  try {
    if (bytes.rfind(kHdf5Signature, 0) == 0) {
      f = readHdf5(path, bytes);
    } else if (bytes.rfind("CCSDS_AEM_VERS", 0) == 0) {
      f = readAem(path, bytes);
    } else if (bytes.rfind(kCHeaderFirstLine, 0) == 0) {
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
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {  // a field of an unexpected type or size (nlohmann, yaml-cpp, the STL)
    corrupt(path, fmt::format("unreadable content ({})", e.what()));
  }
  if (f.full_table) {
    f.content_crc = f.table.crc();
    f.content_crc_key = "crc32";
  }
  return f;
}

}  // namespace symdock
