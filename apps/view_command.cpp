// `symdock view PLAN_OR_CAMPAIGN_DIR [--out FILE.html]` (docs/commands.md "symdock view"): one
// self-contained HTML file (no network, no external script or style: the data is embedded as JSON,
// the script and style inline; the page itself is apps/view_page.cpp).
//   plan directory (plan.json, trajectory.csv, problem.yaml from `symdock plan --out`): a summary
//     panel read from plan.json (status, T against the certified lower bound, the flown contact speed
//     against the capture window, impulse, clearances, and the resolved-rate comparison), the
//     structure animated over the manoeuvre (time slider, play/pause), obstacles, target, the
//     planned, validated (plan_data.json's trace) and resolved-rate end A paths (the symmetric
//     controller re-flown here on the true chain, validation.hpp compareResolvedRate), and time plots
//     of the joint angles, joint rates and end A speed with a cursor at the slider's time;
//   campaign directory (results.csv of `bench` or runs.csv of `montecarlo`): a summary panel of the
//     campaign's headline numbers (bench: summary.md's per-method table with the 95 % Wilson interval
//     of each success rate, computed here from results.csv; montecarlo: summary.json's rates, Wilson
//     intervals and percentiles), the campaign's SVG charts inline, and the rows as a table in which a
//     click on a run shows all of its fields.
// Default output: DIR/view.html. The page's elements carry ids and data-field attributes for
// tests/view/check.js (summary, structure, slider, play, time plots, detail, runs).
#include "campaign/statistics.hpp"
#include "campaign/table.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/output_set.hpp"

#include "dynamics/problem_setup.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "planner/validation.hpp"
#include "problems/problem.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace symdock::cli {

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxFrames = 400;

}  // namespace

/// The page template (apps/view_page.cpp): HTML, style and script, with @DATA@ where the JSON goes.
std::string_view viewPage();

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

Json pt(const Vec2& p) { return Json::array({roundSig(p.x(), 7), roundSig(p.y(), 7)}); }

/// Escapes "</" so that embedded JSON or SVG cannot close the <script> element.
std::string scriptSafe(std::string s) {
  for (std::size_t pos = 0; (pos = s.find("</", pos)) != std::string::npos; pos += 3) s.replace(pos, 2, "<\\/");
  return s;
}

std::string stripProlog(std::string svg) {
  const auto p = svg.find("<svg");
  return p == std::string::npos ? svg : svg.substr(p);
}

Json planData(const fs::path& dir) {
  const DockingProblem problem = loadProblem((dir / "problem.yaml").string());
  const Json plan = Json::parse(slurp(dir / "plan.json"));  // ordered: the file's field order
  const std::vector<std::string> lines = csvLines(slurp(dir / "trajectory.csv"));
  if (lines.size() < 2) throw UsageError(fmt::format("{}: no trajectory rows", (dir / "trajectory.csv").string()));
  const std::vector<std::string> head = splitCsv(lines.front());
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const int N = model.N;
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < head.size(); ++i) {
      if (head[i].rfind(name + " [", 0) == 0) return i;
    }
    throw UsageError(fmt::format("trajectory.csv: no column {}", name));
  };
  const std::size_t c_t = col("t"), c_q = col("q_1"), c_qd = col("qdot_1"), c_vx = col("v_a_x"), c_vy = col("v_a_y");
  const std::size_t c_ax = col("end_a_x"), c_ay = col("end_a_y");
  const std::size_t rows = lines.size() - 1;
  const std::size_t stride = std::max<std::size_t>(1, (rows + kMaxFrames - 1) / kMaxFrames);
  Json frames = Json::array(), planned = Json::array();
  Points2 pts(2, model.n_links + 1);
  VecX q(N);
  for (std::size_t r = 1; r <= rows; ++r) {
    const std::vector<std::string> c = splitCsv(lines[r]);
    planned.push_back(pt(Vec2(cellNumber(c[c_ax]), cellNumber(c[c_ay]))));
    if ((r - 1) % stride != 0 && r != rows) continue;
    for (int j = 0; j < N; ++j) q(j) = cellNumber(c[c_q + static_cast<std::size_t>(j)]);
    fullChainPoints(model, q, pts);
    Json p = Json::array();
    for (Eigen::Index k = 0; k < pts.cols(); ++k) p.push_back(pt(pts.col(k)));
    Json qd = Json::array(), rate = Json::array();
    for (int j = 0; j < N; ++j) qd.push_back(roundSig(q(j) * kRadToDeg, 6));
    for (int j = 0; j < N; ++j) rate.push_back(roundSig(cellNumber(c[c_qd + static_cast<std::size_t>(j)]) * kRadToDeg, 6));
    frames.push_back({{"t", roundSig(cellNumber(c[c_t]), 8)},
                      {"points", p},
                      {"q_deg", qd},
                      {"qdot_deg", rate},
                      {"speed", roundSig(Vec2(cellNumber(c[c_vx]), cellNumber(c[c_vy])).norm(), 6)}});
  }
  Json validated = Json::array();
  if (fs::exists(dir / "plan_data.json")) {
    const auto pd = nlohmann::json::parse(slurp(dir / "plan_data.json"));
    const auto& tr = pd["validation_trace"];
    for (std::size_t i = 0; i < tr["end_a_x"].size(); ++i) validated.push_back(Json::array({tr["end_a_x"][i], tr["end_a_y"][i]}));
  }
  const Drive drive = parseDrive(plan.value("drive", std::string("kinematic"))).value_or(Drive::Kinematic);
  const ResolvedRateComparison rr = compareResolvedRate(problem, simulatorOptions(problem, drive));
  Json rr_path = Json::array();
  for (const Vec2& p : rr.end_a) rr_path.push_back(pt(p));
  Json obstacles = Json::array();
  for (const Obstacle& o : problem.obstacles) {
    if (o.kind == Obstacle::Kind::Circle) {
      obstacles.push_back({{"circle", {o.circle.center.x(), o.circle.center.y(), o.circle.radius}}});
    } else {
      Json poly = Json::array();
      for (const Vec2& v : o.polygon.vertices) poly.push_back(pt(v));
      obstacles.push_back({{"polygon", poly}});
    }
  }
  Json boundary = Json::array();
  const Points2 b = workspaceBoundary(model);
  for (Eigen::Index k = 0; k < b.cols(); k += std::max<Eigen::Index>(1, b.cols() / 240)) boundary.push_back(pt(b.col(k)));
  Json j;
  j["kind"] = "plan";
  j["title"] = fmt::format("{}: {} objective plan", problem.name, plan.value("objective", std::string("?")));
  j["source"] = dir.string();
  j["plan"] = plan;  // the summary panel's numbers, read by the page as plan.json has them
  j["frames"] = frames;
  j["planned"] = planned;
  j["validated"] = validated;
  j["resolved_rate"] = rr_path;
  j["obstacles"] = obstacles;
  j["boundary"] = boundary;
  j["target"] = pt(problem.target.position);
  j["target_velocity"] = pt(problem.target.velocity);
  j["joints"] = N;
  j["max_rate_deg"] = roundSig(problem.joints.max_rate * kRadToDeg, 8);
  return j;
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
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UsageError(fmt::format("{}: not a directory", opt.dir));
  const bool is_plan = fs::exists(dir / "plan.json") && fs::exists(dir / "trajectory.csv");
  const bool is_campaign = fs::exists(dir / "results.csv") || fs::exists(dir / "runs.csv");
  if (!is_plan && !is_campaign) {
    throw UsageError(fmt::format("{}: neither a plan directory (plan.json, trajectory.csv, problem.yaml) nor a campaign "
                                           "directory (results.csv or runs.csv)", opt.dir));
  }
  if (is_plan && !fs::exists(dir / "problem.yaml")) {
    throw UsageError(fmt::format("{}: problem.yaml missing (written by symdock plan --out)", opt.dir));
  }
  const fs::path out = opt.out.empty() ? dir / "view.html" : fs::path(opt.out);
  OutputSet set = OutputSet::file(out);
  const Json data = is_plan ? planData(dir) : campaignData(dir);
  std::string page(viewPage());
  page.replace(page.find("@DATA@"), 6, scriptSafe(data.dump()));
  set.add(out.filename().string(), page);
  set.commit();
  if (json) {
    Json j;
    j["status"] = "written";
    j["kind"] = data["kind"];
    j["out"] = out.string();
    j["bytes"] = page.size();
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << fmt::format("symdock view: {} ({}), {} bytes -> {}\n", data["kind"].get<std::string>(), opt.dir, page.size(), out.string());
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
