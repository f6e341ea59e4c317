// symdock — what the writers and readers of the export formats share (handoff/export_formats.hpp is
// the interface): the text helpers and one render/read pair per format. Not for callers outside
// handoff/: use renderExport() and readExport().
#pragma once

#include "handoff/export_formats.hpp"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace symdock::export_detail {

inline constexpr const char* kRos2MetaPrefix = "# symdock-metadata: ";
inline constexpr const char* kAemMetaPrefix = "COMMENT symdock-metadata ";
inline constexpr const char* kCMetaBegin = "/* symdock-metadata\n";
inline constexpr const char* kCHeaderFirstLine = "/* symdock export (c-header)";
inline constexpr const char* kHdf5Signature = "\x89HDF\r\n\x1a\n";

/// Throws CorruptError "<path>: corrupt export: <why>".
[[noreturn]] void corrupt(const std::string& path, const std::string& why);
/// %.17g: the text of a double that parses back to the same double.
std::string g17(double v);
/// The whole of `text` as a finite double (strtod), or nothing.
std::optional<double> parseDouble(const std::string& text);
/// `s` without leading and trailing spaces, tabs and carriage returns.
std::string trim(const std::string& s);
/// The lines of `text` without their '\n' (a last line without '\n' included).
std::vector<std::string> lines(const std::string& text);
/// `s` split at `sep` (a trailing separator gives a last empty part).
std::vector<std::string> split(const std::string& s, char sep);
/// `text` parsed as the metadata JSON object; corrupt() otherwise.
Json parseMetaJson(const std::string& path, const std::string& text);
/// metadata["joint_count"] and ["sample_count"], checked to be positive integers.
std::pair<int, int> metaSizes(const std::string& path, const Json& meta);
/// The metadata's "<key>" as a string ("" when absent or not a string).
std::string metaString(const Json& meta, const char* key);
/// `m` as compact JSON that can sit inside a C comment ("*/" written as "*\/").
std::string dumpJsonForComment(const Json& m);

std::string renderCsv(const Json& meta, const SampleTable& table);
ExportFile readCsv(const std::string& path, const std::string& bytes);
std::string renderJson(const Json& meta, const SampleTable& table);
ExportFile readJson(const std::string& path, const std::string& bytes);
std::string renderCHeader(const Json& meta, const SampleTable& table);
ExportFile readCHeader(const std::string& path, const std::string& bytes);
std::string renderRos2(Json meta, const SampleTable& table);
ExportFile readRos2(const std::string& path, const std::string& bytes);
std::string renderHdf5(const Json& meta, const SampleTable& table);
ExportFile readHdf5(const std::string& path, const std::string& bytes);
std::string renderAem(Json meta, const SampleTable& table);
ExportFile readAem(const std::string& path, const std::string& bytes);

}  // namespace symdock::export_detail
