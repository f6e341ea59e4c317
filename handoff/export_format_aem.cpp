#include "handoff/export_format_detail.hpp"

#include "handoff/iso8601.hpp"
#include "problems/errors.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <sstream>

namespace symdock::export_detail {

namespace {

constexpr std::size_t kAemChunk = 180;  // JSON characters per COMMENT line (KVN lines stay short)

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

}  // namespace

std::string renderAem(Json meta, const SampleTable& tab) {
  const auto epoch = epochOf(meta);
  auto at = [&epoch](double t) { return formatIso8601(epoch.first, epoch.second + std::llround(t * 1e9)); };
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
    const std::string want = metaString(m, "content_crc32");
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


}  // namespace symdock::export_detail
