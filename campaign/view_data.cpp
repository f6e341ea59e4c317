#include "campaign/view_data.hpp"

#include "campaign/statistics.hpp"
#include "handoff/record_codec.hpp"
#include "handoff/view_data.hpp"
#include "handoff/view_page.hpp"
#include "problems/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace symdock {

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw UsageError(fmt::format("{}: cannot read", p.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> csvLines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l)) {
    if (!l.empty()) out.push_back(l);
  }
  return out;
}

std::string stripProlog(std::string svg) {
  const auto p = svg.find("<svg");
  return p == std::string::npos ? svg : svg.substr(p);
}

/// Per method of a bench's results.csv: {runs, docked, low, high}, the 95 % Wilson score interval of
/// its docked rate, methods in the order of their first row.
Json benchWilson(const Json& header, const Json& rows) {
  std::size_t c_method = header.size(), c_docked = header.size();
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "method") c_method = i;
    if (header[i] == "docked") c_docked = i;
  }
  Json out = Json::object();
  if (c_method == header.size() || c_docked == header.size()) return out;
  std::vector<std::string> order;
  std::map<std::string, std::pair<std::size_t, std::size_t>> counts;  // method -> (runs, docked)
  for (const Json& r : rows) {
    if (r.size() != header.size()) continue;
    const std::string m = r[c_method].get<std::string>();
    if (!counts.count(m)) order.push_back(m);
    auto& [n, k] = counts[m];
    ++n;
    if (r[c_docked] == "1") ++k;
  }
  for (const std::string& m : order) {
    const auto [n, k] = counts[m];
    const Interval w = wilsonInterval(k, n);
    out[m] = {{"runs", n}, {"docked", k}, {"low", roundSig(w.low, 10)}, {"high", roundSig(w.high, 10)}};
  }
  return out;
}

}  // namespace

Json campaignViewData(const fs::path& dir) {
  const bool bench = fs::exists(dir / "results.csv");
  const std::vector<std::string> lines = csvLines(slurp(dir / (bench ? "results.csv" : "runs.csv")));
  if (lines.empty()) throw UsageError(fmt::format("{}: empty campaign file", dir.string()));
  Json j;
  j["kind"] = bench ? "bench" : "montecarlo";
  j["header"] = splitCsv(lines.front());
  Json rows = Json::array();
  for (std::size_t i = 1; i < lines.size(); ++i) rows.push_back(splitCsv(lines[i]));
  j["rows"] = rows;
  j["source"] = dir.string();
  const fs::path summary = dir / (bench ? "summary.md" : "summary.json");
  j["summary_missing"] = nullptr;
  if (!fs::exists(summary)) {
    j["summary_missing"] = fmt::format("{} not found", summary.filename().string());
  } else if (bench) {
    j["summary_md"] = slurp(summary);
  } else {
    Json s = Json::parse(slurp(summary), nullptr, false);
    if (s.is_discarded() || !s.is_object()) {
      j["summary_missing"] = "summary.json is not a JSON object";
    } else {
      j["summary_json"] = std::move(s);
    }
  }
  if (bench) j["wilson"] = benchWilson(j["header"], rows);
  j["title"] = fmt::format("symdock {}: {} ({} runs)", bench ? "bench" : "montecarlo", dir.filename().string(), lines.size() - 1);
  Json charts = Json::array();
  std::vector<fs::path> svgs;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".svg") svgs.push_back(e.path());
  }
  std::sort(svgs.begin(), svgs.end());
  for (const fs::path& p : svgs) charts.push_back(stripProlog(slurp(p)));
  j["charts"] = charts;
  return j;
}

Json writeView(const fs::path& dir, const fs::path& out) {
  const ViewKind kind = viewKind(dir);
  if (kind == ViewKind::Plan) return writePlanView(dir, out);
  return writeViewPage(viewOutputPath(dir, out), kind, [&] { return viewPage(campaignViewData(dir)); });
}

}  // namespace symdock
