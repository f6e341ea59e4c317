// `symdock view PLAN_OR_CAMPAIGN_DIR [--out FILE.html]`: one self-contained HTML file (no network,
// no external script or style: the data is embedded as JSON, the script and style inline).
//   plan directory (plan.json, trajectory.csv, problem.yaml from `symdock plan --out`): the structure
//     animated over the manoeuvre (time slider, play/pause), obstacles, target, the planned,
//     validated (plan_data.json's trace) and resolved-rate end A paths (the symmetric controller
//     re-flown here on the true chain, validation.hpp compareResolvedRate), joint-angle and end A
//     speed plots with a cursor at the slider's time;
//   campaign directory (results.csv of `bench` or runs.csv of `montecarlo`): the summary (summary.md
//     or summary.json), the campaign's SVG charts inline, and the rows as a table in which a click on
//     a run shows all of its fields.
// Default output: DIR/view.html. The page's elements carry ids for tests/view/ (structure, slider,
// play, detail, runs).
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
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace symdock::cli {

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxFrames = 400;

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
  const std::size_t c_t = col("t"), c_q = col("q_1"), c_vx = col("v_a_x"), c_vy = col("v_a_y");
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
    Json qd = Json::array();
    for (int j = 0; j < N; ++j) qd.push_back(roundSig(q(j) * kRadToDeg, 6));
    frames.push_back({{"t", roundSig(cellNumber(c[c_t]), 8)},
                      {"points", p},
                      {"q_deg", qd},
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
  j["title"] = fmt::format("{}: {} plan, T = {:.3f} s ({})", problem.name, plan.value("objective", std::string("?")),
                           plan["duration"].is_number() ? plan["duration"].get<double>() : 0.0, plan.value("status", std::string("?")));
  j["summary"] = plan.dump(2);
  j["frames"] = frames;
  j["planned"] = planned;
  j["validated"] = validated;
  j["resolved_rate"] = rr_path;
  j["resolved_rate_label"] = fmt::format("resolved-rate (Eq. 43): {} at {:.1f} s, min clearance {:.3f} m", toString(rr.status), rr.time,
                                         rr.min_clearance);
  j["obstacles"] = obstacles;
  j["boundary"] = boundary;
  j["target"] = pt(problem.target.position);
  j["target_velocity"] = pt(problem.target.velocity);
  j["joints"] = N;
  return j;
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
  const fs::path summary = dir / (bench ? "summary.md" : "summary.json");
  j["summary"] = fs::exists(summary) ? slurp(summary) : std::string();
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

const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>symdock view</title>
<style>
body{font-family:sans-serif;margin:16px;color:#222;max-width:1100px}
h1{font-size:18px} .row{display:flex;gap:12px;align-items:center;margin:8px 0}
svg.plot{border:1px solid #ccc;background:#fff} pre{background:#f6f6f6;padding:8px;max-height:320px;overflow:auto;font-size:12px}
table{border-collapse:collapse;font-size:12px} td,th{border:1px solid #ddd;padding:2px 6px} tr.run{cursor:pointer} tr.run:hover{background:#eef}
tr.sel{background:#dde8ff} .legend span{margin-right:14px;font-size:12px} #detail{min-height:40px}
</style></head><body>
<h1 id="title"></h1>
<div id="app"></div>
<script id="data" type="application/json">@DATA@</script>
<script>
(function(){
'use strict';
const D = JSON.parse(document.getElementById('data').textContent);
document.getElementById('title').textContent = D.title;
const app = document.getElementById('app');
const NS = 'http://www.w3.org/2000/svg';
function el(tag, attrs, parent){ const e = document.createElementNS(NS, tag); for (const k in attrs) e.setAttribute(k, attrs[k]); if (parent) parent.appendChild(e); return e; }
function html(tag, attrs, parent, text){ const e = document.createElement(tag); for (const k in attrs) e.setAttribute(k, attrs[k]); if (text !== undefined) e.textContent = text; if (parent) parent.appendChild(e); return e; }
function pts(a){ return a.map(p => p[0].toFixed(5) + ',' + (-p[1]).toFixed(5)).join(' '); }

function planView(){
  const F = D.frames, T = F[F.length-1].t;
  let lo = [1e9,1e9], hi = [-1e9,-1e9];
  const grow = p => { lo[0]=Math.min(lo[0],p[0]); lo[1]=Math.min(lo[1],p[1]); hi[0]=Math.max(hi[0],p[0]); hi[1]=Math.max(hi[1],p[1]); };
  F.forEach(f => f.points.forEach(grow)); D.boundary.forEach(grow); grow(D.target); D.resolved_rate.forEach(grow);
  D.obstacles.forEach(o => { if (o.circle) { grow([o.circle[0]-o.circle[2], o.circle[1]-o.circle[2]]); grow([o.circle[0]+o.circle[2], o.circle[1]+o.circle[2]]); } else o.polygon.forEach(grow); });
  const m = 0.06 * Math.max(hi[0]-lo[0], hi[1]-lo[1]);
  const svg = el('svg', {id:'scene', class:'plot', width:800, height:520, viewBox:[lo[0]-m, -hi[1]-m, hi[0]-lo[0]+2*m, hi[1]-lo[1]+2*m].join(' ')}, app);
  const w = (hi[0]-lo[0]+2*m) / 800;
  el('polygon', {points:pts(D.boundary), fill:'none', stroke:'#2a8a3e', 'stroke-width':1.2*w, 'stroke-dasharray':(6*w)+','+(4*w)}, svg);
  D.obstacles.forEach(o => { if (o.circle) el('circle', {cx:o.circle[0], cy:-o.circle[1], r:o.circle[2], fill:'#c0392b', 'fill-opacity':0.35, stroke:'#7f1d1d', 'stroke-width':w}, svg);
                             else el('polygon', {points:pts(o.polygon), fill:'#c0392b', 'fill-opacity':0.35, stroke:'#7f1d1d', 'stroke-width':w}, svg); });
  el('polyline', {points:pts(D.resolved_rate), fill:'none', stroke:'#8e44ad', 'stroke-width':1.2*w, 'stroke-dasharray':(5*w)+','+(3*w)}, svg);
  if (D.validated.length) el('polyline', {points:pts(D.validated), fill:'none', stroke:'#1f5fa8', 'stroke-width':1.2*w, 'stroke-dasharray':(2*w)+','+(2*w)}, svg);
  el('polyline', {points:pts(D.planned), fill:'none', stroke:'#e67e22', 'stroke-width':2*w}, svg);
  const target = el('path', {d:'', fill:'none', stroke:'#8e44ad', 'stroke-width':2*w}, svg);
  el('line', {x1:-6*w, y1:0, x2:6*w, y2:0, stroke:'#555', 'stroke-width':w}, svg); el('line', {x1:0, y1:-6*w, x2:0, y2:6*w, stroke:'#555', 'stroke-width':w}, svg);
  const structure = el('polyline', {id:'structure', points:'', fill:'none', stroke:'#333', 'stroke-width':3*w, 'stroke-linejoin':'round'}, svg);
  const endA = el('circle', {id:'end-a', r:4*w, fill:'#e67e22'}, svg);
  const leg = html('div', {class:'legend'}, app);
  [['#e67e22','planned end A'],['#1f5fa8','validated end A (true dynamics)'],['#8e44ad',D.resolved_rate_label],['#2a8a3e','symmetric workspace'],['#c0392b','obstacles']]
    .forEach(x => { const s = html('span', {}, leg, '\u25A0 ' + x[1]); s.style.color = x[0]; });
  const ctl = html('div', {class:'row'}, app);
  const play = html('button', {id:'play'}, ctl, 'play');
  const slider = html('input', {id:'slider', type:'range', min:0, max:F.length-1, value:0, step:1, style:'width:520px'}, ctl);
  const label = html('span', {id:'time'}, ctl, '');
  function series(id, ylabel, values, colour){
    const W = 800, H = 170, svg = el('svg', {id:id, class:'plot', width:W, height:H}, app);
    let vmin = 1e9, vmax = -1e9; values.forEach(v => v.forEach(x => { vmin = Math.min(vmin, x); vmax = Math.max(vmax, x); }));
    if (vmax - vmin < 1e-12) { vmax += 1; vmin -= 1; }
    const X = t => 50 + (W - 60) * t / T, Y = v => H - 20 - (H - 40) * (v - vmin) / (vmax - vmin);
    el('text', {x:4, y:14, 'font-size':11}, svg).textContent = ylabel + ' [' + vmin.toPrecision(3) + ', ' + vmax.toPrecision(3) + ']';
    values[0].forEach((_, j) => el('polyline', {points:F.map((f, k) => X(f.t).toFixed(1) + ',' + Y(values[k][j]).toFixed(1)).join(' '), fill:'none', stroke:colour(j), 'stroke-width':1.5}, svg));
    const cursor = el('line', {x1:X(0), x2:X(0), y1:10, y2:H-15, stroke:'#c00', 'stroke-width':1}, svg);
    return t => { cursor.setAttribute('x1', X(t)); cursor.setAttribute('x2', X(t)); };
  }
  const palette = j => ['#1f5fa8','#e67e22','#2a8a3e','#8e44ad','#c0392b','#16a085','#7f8c8d'][j % 7];
  const c1 = series('joints', 'joint angles q [deg] vs t [s]', F.map(f => f.q_deg), palette);
  const c2 = series('speed', 'end A speed [m/s] vs t [s]', F.map(f => [f.speed]), () => '#e67e22');
  function show(k){
    const f = F[k];
    structure.setAttribute('points', pts(f.points));
    endA.setAttribute('cx', f.points[0][0]); endA.setAttribute('cy', -f.points[0][1]);
    const p = [D.target[0] + D.target_velocity[0]*f.t, D.target[1] + D.target_velocity[1]*f.t], s = 7*w;
    target.setAttribute('d', 'M'+(p[0]-s)+','+(-p[1])+'L'+p[0]+','+(-p[1]-s)+'L'+(p[0]+s)+','+(-p[1])+'L'+p[0]+','+(-p[1]+s)+'Z');
    label.textContent = 't = ' + f.t.toFixed(2) + ' s of ' + T.toFixed(2) + ' s';
    c1(f.t); c2(f.t);
  }
  slider.addEventListener('input', () => show(+slider.value));
  let timer = null;
  play.addEventListener('click', () => {
    if (timer) { clearInterval(timer); timer = null; play.textContent = 'play'; return; }
    play.textContent = 'pause';
    timer = setInterval(() => { let k = +slider.value + 1; if (k >= F.length) k = 0; slider.value = k; show(k); }, 40);
  });
  show(0);
  html('pre', {id:'summary'}, app, D.summary);
}

function campaignView(){
  html('pre', {id:'summary'}, app, D.summary);
  D.charts.forEach(c => { const d = html('div', {class:'chart'}, app); d.innerHTML = c; });
  html('h2', {style:'font-size:15px'}, app, 'Runs (click one for its fields)');
  const detail = html('pre', {id:'detail'}, app, 'no run selected');
  const keep = D.header.map((h, i) => i).filter(i => D.header.length <= 14 || /^(problem|method|seed|status|docked|failure|time|run|tracker_status|tracker_time|tracker_v_n|resolved_rate_status|resolved_rate_time|resolved_rate_v_n)/.test(D.header[i]));
  const table = html('table', {id:'runs'}, app), hr = html('tr', {}, table);
  keep.forEach(i => html('th', {}, hr, D.header[i]));
  D.rows.forEach((r, k) => {
    const tr = html('tr', {class:'run', 'data-run':k}, table);
    keep.forEach(i => html('td', {}, tr, r[i]));
    tr.addEventListener('click', () => {
      table.querySelectorAll('tr.sel').forEach(x => x.classList.remove('sel')); tr.classList.add('sel');
      detail.textContent = D.header.map((h, i) => h + ' = ' + r[i]).join('\n');
    });
  });
}

if (D.kind === 'plan') planView(); else campaignView();
})();
</script></body></html>
)HTML";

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
  std::string page = kPage;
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
