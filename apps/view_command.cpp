// `symdock view PLAN_OR_CAMPAIGN_DIR [--out FILE.html]` (docs/commands.md "symdock view"): one
// self-contained HTML file (handoff/view_page.hpp).
//   plan directory: the page of handoff/view_data.hpp viewData(), written by writePlanView;
//   campaign directory (results.csv of `bench` or runs.csv of `montecarlo`): the campaign's data
//     object (campaignData below: the rows, the summary file, for a bench the 95 % Wilson interval
//     of each method's success rate from results.csv, the SVG charts) on the same page template.
// Default output: DIR/view.html. The page's elements carry ids and data-field attributes for
// tests/view/check.js (summary, structure, slider, play, time plots, detail, runs).
#include "campaign/statistics.hpp"
#include "campaign/table.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/view_page.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace symdock::cli {

namespace {

namespace fs = std::filesystem;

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
/// its success rate (campaign/statistics.hpp wilsonInterval, as montecarlo's summary.json has it).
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

Json campaignData(const fs::path& dir) {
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
  // The summary panel: summary.md (bench) as text, parsed by the page; summary.json (montecarlo) as
  // an object. summary_missing says why there is none.
  const fs::path summary = dir / (bench ? "summary.md" : "summary.json");
  j["summary_missing"] = nullptr;
  if (!fs::exists(summary)) {
    j["summary_missing"] = fmt::format("{} not found", summary.filename().string());
  } else if (bench) {
    j["summary_md"] = slurp(summary);
  } else {
    Json s = Json::parse(slurp(summary), nullptr, false);
    if (s.is_discarded() || !s.is_object()) j["summary_missing"] = "summary.json is not a JSON object";
    else j["summary_json"] = std::move(s);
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


struct ViewOptions {
  std::string dir;
  std::string out;
};

int runView(const ViewOptions& opt, bool json) {
  const fs::path dir(opt.dir);
  const ViewKind kind = viewKind(dir);
  const Json j = kind == ViewKind::Plan ? writePlanView(dir, opt.out)
                                        : writeViewPage(viewOutputPath(dir, opt.out), kind, [&] { return viewPage(campaignData(dir)); });
  if (json) {
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << fmt::format("symdock view: {} ({}), {} bytes -> {}\n", j["kind"].get<std::string>(), opt.dir,
                             j["bytes"].get<std::size_t>(), j["out"].get<std::string>());
  }
  return kExitSuccess;
}

}  // namespace

void addViewCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<ViewOptions>();
  CLI::App* sub = app.add_subcommand("view", "One self-contained HTML viewer of a plan or campaign directory");
  sub->add_option("dir", opt->dir, "A `symdock plan --out` directory, or a `bench` / `montecarlo` --out directory")->required();
  sub->add_option("--out", opt->out, "HTML file to write (default DIR/view.html)");
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runView(*opt, command.json); };
}

}  // namespace symdock::cli
