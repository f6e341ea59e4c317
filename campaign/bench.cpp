#include "campaign/bench.hpp"

#include "campaign/robust.hpp"

#include "campaign/flight.hpp"
#include "campaign/statistics.hpp"
#include "handoff/checksum.hpp"
#include "handoff/json_numbers.hpp"
#include "dynamics/contact.hpp"
#include "dynamics/controllers.hpp"
#include "dynamics/problem_setup.hpp"
#include "dynamics/simulation.hpp"
#include "handoff/svg.hpp"
#include "kinematics/types.hpp"
#include "planner/plan.hpp"
#include "problems/errors.hpp"

#include <ompl/config.h>

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>

namespace symdock {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

const std::vector<std::string>& benchMethods() {
  static const std::vector<std::string> m = {"symmetric", "semisymmetric", "conventional", "plan_time", "plan_impact",
                                             "plan_robust"};
  return m;
}

bool isPlanMethod(const std::string& method) { return method.rfind("plan_", 0) == 0; }

namespace {

/// The methods a results table is summarised over: benchMethods(), plan_robust only when the table
/// has its rows (it is opt-in).
std::vector<std::string> tableMethods(const std::vector<BenchRecord>& t) {
  bool robust = false;
  for (std::size_t i = 0; i < t.size() && !robust; ++i) robust = t[i].method == "plan_robust";
  std::vector<std::string> m = benchMethods();
  if (!robust) m.erase(std::remove(m.begin(), m.end(), "plan_robust"), m.end());
  return m;
}

}  // namespace

std::vector<std::string> expandSuite(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> here;
      for (const auto& e : fs::directory_iterator(a, ec)) {
        if (e.is_regular_file() && e.path().extension() == ".yaml") here.push_back(e.path().string());
      }
      if (here.empty()) throw UsageError(fmt::format("SUITE {}: no *.yaml problem files in this folder", a));
      std::sort(here.begin(), here.end());
      files.insert(files.end(), here.begin(), here.end());
    } else if (fs::exists(a, ec)) {
      files.push_back(a);
    } else {
      throw UsageError(fmt::format("SUITE {}: no such file or folder", a));
    }
  }
  return files;
}

BenchCampaign prepareBench(const BenchOptions& options) {
  if (options.seeds < 1 || options.seeds > kMaxBenchSeeds) {
    throw UsageError(fmt::format("bench: seeds must be in [1, {}], got {}", kMaxBenchSeeds, options.seeds));
  }
  if (options.jobs < 1 || options.jobs > kMaxCampaignJobs) {
    throw UsageError(fmt::format("bench: jobs must be in [1, {}], got {}", kMaxCampaignJobs, options.jobs));
  }
  BenchCampaign c;
  c.options = options;
  c.files = expandSuite(options.suite);
  for (const std::string& f : c.files) {  // every file checked before any run
    c.problems.push_back(loadProblem(f));
    c.sha256.push_back(sha256Hex(readBytes(f, kExitProblem)));
  }
  for (std::size_t p = 0; p < c.problems.size(); ++p) {
    const bool noisy = c.problems[p].control.noise.std > 0.0;
    for (const std::string& m : benchMethods()) {
      if (m == "plan_robust" && !options.robust) continue;  // opt-in (BenchOptions::robust)
      const int k = isPlanMethod(m) || noisy ? options.seeds : 1;
      for (int s = 1; s <= k; ++s) c.runs.push_back({p, m, static_cast<std::uint64_t>(s)});
    }
  }
  return c;
}

CampaignIdentity benchIdentity(const BenchCampaign& c) {
  CampaignIdentity id;
  id["campaign"] = "bench";
  id["problems_sha256"] = c.sha256;
  id["seeds"] = c.options.seeds;
  id["runs"] = c.runs.size();
  id["columns_sha256"] = sha256Hex(benchHeader());
  if (c.options.robust) id["robust"] = *c.options.robust;
  return id;
}

const std::string& benchHeader() {
  static const std::string h = csvHeader(BenchRecord{});
  return h;
}

namespace {

Drive benchDrive(const DockingProblem& p) { return p.joints.max_torque ? Drive::Torque : Drive::Kinematic; }

/// The failure reason of a flight ("" when it docks), in the order the checks are made.
std::string failureOf(const DockingProblem& p, bool captured, double clearance, double excursion, double v_n) {
  if (!captured) return "not_captured";
  if (clearance < 0.0) return "collision";
  if (excursion > 1e-9) return "joint_limits";
  if (!inCaptureWindow(p, v_n)) return "outside_window";
  return "";
}

}  // namespace

BenchRecord benchRecord(const BenchCampaign& campaign, std::size_t index) {
  const BenchRun& spec = campaign.runs.at(index);
  const auto t0 = std::chrono::steady_clock::now();
  DockingProblem problem = campaign.problems.at(spec.problem);
  problem.control.noise.seed = spec.seed;
  const Drive drive = benchDrive(problem);
  BenchRecord out;
  out.problem = problem.name;
  out.links = static_cast<std::size_t>(problem.chain.numLinks());
  out.method = spec.method;
  out.seed = spec.seed;
  out.drive = toString(drive);
  if (!isPlanMethod(spec.method)) {
    DockingTask task = dockingTask(problem);
    task.initial_frame_angle = 0.0;  // obstacles and target in the reference frame at t = 0 (as the planner)
    ControllerOptions co;
    co.kind = parseControllerKind(spec.method).value();
    const DockingResult d = simulateDocking(problem.chain, co, task, simulatorOptions(problem, drive));
    const bool captured = d.status == DockingStatus::Captured;
    const double clearance = traceClearance(problem, d.trace.points);
    const double excursion = jointLimitExcursion(problem, d.trace.theta) * kRadToDeg;
    out.status = toString(d.status);
    out.time = d.time;
    out.final_error = d.final_error;
    if (captured) {
      const ContactState cs = contactState(problem.chain, problem.target, d.trace.points.back(), d.trace.v_a.back());
      out.normal_speed = cs.normal_speed;
      out.tangential_speed = cs.tangential_speed;
      out.impulse = cs.impulse;
    }
    out.failure = failureOf(problem, captured, clearance, excursion / kRadToDeg, out.normal_speed.value_or(0.0));
    out.docked = out.failure.empty();
    out.min_clearance = clearance;
    out.joint_excursion = excursion;
    out.compute_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  PlanOptions po;
  po.objective = spec.method == "plan_time" ? PlanningSpec::Objective::Time : PlanningSpec::Objective::Impact;
  po.sampling.seed = spec.seed;
  po.validation.simulator = simulatorOptions(problem, drive);
  po.compare_resolved_rate = false;  // the bench flies the controllers as rows of their own
  PlanResult r;
  if (spec.method == "plan_robust") {
    po.objective = problem.planning.objective;  // the problem's: fastest (time) or gentlest (impact)
    RobustOptions ro;
    ro.docked = *campaign.options.robust;
    ro.seed = spec.seed;
    r = planRobust(problem, po, ro);
  } else {
    r = plan(problem, po);
  }
  const bool planned = r.status == PlanStatus::Planned;
  out.status = toString(r.status);
  out.docked = planned;
  out.failure = planned ? "" : toString(r.status);
  if (r.validation) {  // joint excursion: not measured on the plan's flight
    const ValidationResult& v = *r.validation;
    out.time = v.time;
    out.final_error = v.final_error;
    if (v.status == DockingStatus::Captured) {
      out.normal_speed = v.normal_speed;
      out.tangential_speed = v.tangential_speed;
      out.impulse = v.impulse;
    }
    out.min_clearance = v.min_clearance;
  }
  if (r.sampling) {
    const SamplingResult& sr = *r.sampling;
    out.sampling_status = toString(sr.status);
    out.path_length = sr.path_length;
    out.waypoints = static_cast<double>(sr.path.size());
    out.goal_states = static_cast<double>(sr.goal_states);
    out.sampling_time = sr.time;
  }
  out.compute_time = r.total_time;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Summaries, from the runs as printed (campaign/runner.hpp: determinism).

namespace {

std::string num(double v, const char* f = "{:.4g}") { return std::isfinite(v) ? fmt::format(fmt::runtime(f), v) : "-"; }

struct MethodStats {
  std::size_t runs = 0, docked = 0;
  std::vector<double> time, v_n, impulse, clearance, compute;
  std::map<std::string, std::size_t> failures;
};

std::map<std::string, MethodStats> methodStats(const std::vector<BenchRecord>& t) {
  std::map<std::string, MethodStats> m;
  for (const BenchRecord& r : t) {
    MethodStats& s = m[r.method];
    ++s.runs;
    if (r.docked) {
      ++s.docked;
      s.time.push_back(valueOrNan(r.time));
      s.v_n.push_back(valueOrNan(r.normal_speed));
      s.impulse.push_back(valueOrNan(r.impulse));
    } else {
      ++s.failures[r.failure];
    }
    s.clearance.push_back(valueOrNan(r.min_clearance));
    s.compute.push_back(r.compute_time);
  }
  return m;
}

/// Per problem and method: docked runs / runs and the median docking time of the docked ones.
struct Cell {
  std::size_t runs = 0, docked = 0;
  std::vector<double> time;
  std::set<std::string> failures;
};

std::vector<std::string> problemOrder(const std::vector<BenchRecord>& t) {
  std::vector<std::string> order;
  for (const BenchRecord& r : t) {
    if (order.empty() || order.back() != r.problem) order.push_back(r.problem);
  }
  return order;
}

std::map<std::string, std::map<std::string, Cell>> cells(const std::vector<BenchRecord>& t) {
  std::map<std::string, std::map<std::string, Cell>> m;
  for (const BenchRecord& r : t) {
    Cell& c = m[r.problem][r.method];
    ++c.runs;
    if (r.docked) {
      ++c.docked;
      c.time.push_back(valueOrNan(r.time));
    } else {
      c.failures.insert(r.failure);
    }
  }
  return m;
}

/// The problems where some plan docks and no resolved-rate controller ever does.
std::vector<std::string> onlyPlannerDocks(const std::vector<BenchRecord>& t) {
  const auto m = cells(t);
  std::vector<std::string> out;
  for (const std::string& p : problemOrder(t)) {
    const auto& row = m.at(p);
    bool plan = false, rr = false;
    for (const auto& [method, c] : row) (isPlanMethod(method) ? plan : rr) |= c.docked > 0;
    if (plan && !rr) out.push_back(p);
  }
  return out;
}

std::string summaryMd(const std::vector<BenchRecord>& t, int seeds, std::size_t planned_runs, bool interrupted) {
  const auto stats = methodStats(t);
  const auto order = problemOrder(t);
  std::string s = fmt::format("# symdock bench: {} problems, {} runs\n\n", order.size(), t.size());
  if (interrupted) s += fmt::format("**Interrupted**: {} of {} runs completed; the tables cover those.\n\n", t.size(), planned_runs);
  s += fmt::format("Seeds per randomised run: {} (sampling seed; sensor-noise seed where the problem has noise). "
                   "Docked = captured, collision-free (certified clearance of the true chain >= 0), joints within "
                   "their limits, contact normal speed inside target.capture_speed.\n\n",
                   seeds);
  s += "## Per method\n\n";
  s += "| method | runs | docked | success rate | median time [s] | worst time [s] | median v_n [m/s] | median impulse [N s] "
       "| min clearance [m] | failures |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& m : tableMethods(t)) {
    const auto it = stats.find(m);
    if (it == stats.end()) continue;
    const MethodStats& st = it->second;
    std::string failures;
    for (const auto& [why, k] : st.failures) failures += fmt::format("{}{} {}", failures.empty() ? "" : ", ", k, why);
    s += fmt::format("| {} | {} | {} | {:.1f} % | {} | {} | {} | {} | {} | {} |\n", m, st.runs, st.docked,
                     100.0 * static_cast<double>(st.docked) / static_cast<double>(st.runs), num(quantile(st.time, 0.5)),
                     num(maxFinite(st.time)), num(quantile(st.v_n, 0.5)), num(quantile(st.impulse, 0.5)),
                     num(quantile(st.clearance, 0.0)), failures.empty() ? "-" : failures);
  }
  const auto only = onlyPlannerDocks(t);
  s += fmt::format("\n## Problems where only the planner docks ({})\n\n", only.size());
  const auto cm = cells(t);
  if (only.empty()) s += "None.\n";
  for (const std::string& p : only) {
    std::string why;
    for (const auto& [method, c] : cm.at(p)) {
      if (isPlanMethod(method)) continue;
      std::string f;
      for (const std::string& x : c.failures) f += (f.empty() ? "" : "/") + x;
      why += fmt::format("{}{} {}", why.empty() ? "" : ", ", method, f);
    }
    s += fmt::format("- {}: {}\n", p, why);
  }
  s += "\n## Per problem (median docking time [s] of the docked runs, docked/runs; failure reasons otherwise)\n\n| # | problem |";
  for (const std::string& m : tableMethods(t)) s += " " + m + " |";
  s += "\n|---|---|";
  for (std::size_t k = 0; k < tableMethods(t).size(); ++k) s += "---|";
  s += "\n";
  for (std::size_t k = 0; k < order.size(); ++k) {
    s += fmt::format("| {} | {} |", k + 1, order[k]);
    for (const std::string& m : tableMethods(t)) {
      const auto it = cm.at(order[k]).find(m);
      if (it == cm.at(order[k]).end()) {
        s += " |";
        continue;
      }
      const Cell& c = it->second;
      std::string f;
      for (const std::string& x : c.failures) f += (f.empty() ? "" : "/") + x;
      if (c.docked > 0) {
        s += fmt::format(" {} ({}/{}{}) |", num(quantile(c.time, 0.5)), c.docked, c.runs, f.empty() ? "" : ", " + f);
      } else {
        s += fmt::format(" {} ({}/{}) |", f, c.docked, c.runs);
      }
    }
    s += "\n";
  }
  // Compute times last: the only section that differs between two runs of the same campaign.
  s += "\n## Compute time (wall clock per run; differs from run to run)\n\n| method | median [s] | max [s] | total [s] |\n|---|---|---|---|\n";
  for (const std::string& m : tableMethods(t)) {
    const auto it = stats.find(m);
    if (it == stats.end()) continue;
    double total = 0.0;
    for (double v : it->second.compute) total += std::isfinite(v) ? v : 0.0;
    s += fmt::format("| {} | {:.3f} | {:.3f} | {:.1f} |\n", m, quantile(it->second.compute, 0.5), maxFinite(it->second.compute), total);
  }
  return s;
}

std::string summarySvg(const std::vector<BenchRecord>& t) {
  const auto order = problemOrder(t);
  const auto cm = cells(t);
  SvgPlot plot(std::max(900.0, 34.0 * static_cast<double>(order.size()) + 200.0), 560, /*equal_aspect=*/false);
  plot.setTitle("symdock bench: docking time per problem and method (median of the docked runs; x: failed)");
  plot.setXLabel("problem (numbered as in summary.md)");
  plot.setYLabel("docking time [s]");
  double t_max = 1.0;
  for (const auto& [p, row] : cm) {
    for (const auto& [m, c] : row) t_max = std::max(t_max, std::isfinite(maxFinite(c.time)) ? maxFinite(c.time) : 0.0);
  }
  const double fail_y = 1.08 * t_max;
  plot.setRange(0.0, static_cast<double>(order.size()) + 1.0, 0.0, 1.45 * t_max);
  const std::vector<std::string> colours = {"#1f5fa8", "#2a8a3e", "#8e44ad", "#e67e22", "#c0392b", "#16a085"};
  const std::vector<std::string> shapes = {"dot", "square", "diamond", "dot", "square", "diamond"};
  Points2 fail_line(2, 2);
  fail_line << 0.0, static_cast<double>(order.size()) + 1.0, fail_y, fail_y;
  plot.polyline(fail_line, Style{"#bbbbbb", 1.0, "none", 1.0, "4,4", 1.0}, "failed (no docked run) row");
  const std::vector<std::string> methods = tableMethods(t);
  for (std::size_t k = 0; k < methods.size(); ++k) {
    const std::string& m = methods[k];
    bool first = true;
    for (std::size_t i = 0; i < order.size(); ++i) {
      const auto it = cm.at(order[i]).find(m);
      if (it == cm.at(order[i]).end()) continue;
      const double x = static_cast<double>(i + 1) + (static_cast<double>(k) - 2.0) * 0.12;
      const Style st{colours[k], 1.5, isPlanMethod(m) ? colours[k] : "white", 1.0, "", 1.0};
      if (it->second.docked > 0) {
        plot.marker(Vec2(x, quantile(it->second.time, 0.5)), shapes[k], 9, st, first ? m : "");
      } else {
        plot.marker(Vec2(x, fail_y), "cross", 9, Style{colours[k], 2.0, "none", 1.0, "", 1.0}, first ? m + " (failed: x)" : "");
      }
      first = false;
    }
  }
  for (std::size_t i = 0; i < order.size(); ++i) plot.text(Vec2(static_cast<double>(i + 1), 0.02 * t_max), std::to_string(i + 1), 10, "middle");
  return plot.render();
}

/// The sampling stage of the plan_time runs of one problem as an ompl::tools::Benchmark log (the
/// format Benchmark::saveResultsToStream writes and ompl_benchmark_statistics reads: one experiment
/// per problem, one planner, one run per seed).
std::string omplLog(const std::vector<BenchRecord>& t, const std::string& problem, const std::string& host, const std::string& date) {
  std::vector<const BenchRecord*> rows;
  for (const BenchRecord& r : t) {
    if (r.problem == problem && r.method == "plan_time") rows.push_back(&r);
  }
  double total = 0.0;
  for (const BenchRecord* r : rows) total += std::isfinite(r->sampling_time) ? r->sampling_time : 0.0;
  const std::vector<std::string> statuses = {toString(SamplingResult::Status::Solved), toString(SamplingResult::Status::NoPath),
                                             toString(SamplingResult::Status::InfeasibleTarget),
                                             toString(SamplingResult::Status::InvalidStart)};
  // The cells as results.csv prints them.
  const auto cellsOf = [](const BenchRecord& r) {
    const std::vector<std::string> c = splitCsv(csvLine(r)), names = splitCsv(csvHeader(r));
    std::map<std::string, std::string> m;
    for (std::size_t i = 0; i < c.size(); ++i) m[names[i].substr(0, names[i].find(" ["))] = c[i];
    return m;
  };
  std::string s = fmt::format("OMPL version {}.{}.{}\n", OMPL_MAJOR_VERSION, OMPL_MINOR_VERSION, OMPL_PATCH_VERSION);
  s += fmt::format("Experiment {}\n", problem);
  s += fmt::format("1 experiment properties\nlinks INTEGER = {}\n", rows.empty() ? std::size_t{0} : rows.front()->links);
  s += fmt::format("Running on {}\nStarting at {}\n", host, date);
  s += "<<<|\nsymdock bench: the sampling stage of symdock plan (the certified straight joint motion to the nearest "
       "goal where one certifies, else RRTConnect in the symmetric joint space, certified motions, simplified path; "
       "interpolated), one run per sampling seed\n|>>>\n";
  s += fmt::format("{} is the random seed\n", rows.empty() ? std::uint64_t{1} : rows.front()->seed);
  s += fmt::format("{} seconds per run\n0 MB per run\n{} runs per planner\n", SamplingOptions{}.time_limit, rows.size());
  s += fmt::format("{:.6f} seconds spent to collect the data\n", total);
  s += "1 enum types\nstatus";
  for (const std::string& st : statuses) s += "|" + st;
  s += "\n1 planners\ngeometric_RRTConnect\n0 common properties\n";
  s += "7 properties for each run\ntime REAL\nsolved BOOLEAN\nstatus ENUM\nsolution length REAL\nwaypoints INTEGER\n"
       "goal states INTEGER\nseed INTEGER\n";
  s += fmt::format("{} runs\n", rows.size());
  for (const BenchRecord* r : rows) {
    const std::string& st = r->sampling_status;
    std::size_t code = 0;
    while (code < statuses.size() && statuses[code] != st) ++code;
    std::map<std::string, std::string> c = cellsOf(*r);
    s += fmt::format("{}; {}; {}; {}; {}; {}; {}; \n", c["sampling_time"], st == statuses[0] ? 1 : 0,
                     code < statuses.size() ? std::to_string(code) : "", c["path_length"], c["waypoints"], c["goal_states"],
                     r->seed);
  }
  s += ".\n";
  return s;
}

std::string hostName() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

std::string nowUtc() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

BenchSummary benchSummary(const std::vector<BenchRecord>& table, const CampaignOutcome& rows, std::size_t problems) {
  const auto stats = methodStats(table);
  BenchSummary s;
  s.interrupted = rows.interrupted;
  s.problems = problems;
  s.runs = table.size();
  s.planned_runs = rows.planned;
  for (const std::string& name : tableMethods(table)) {
    const auto it = stats.find(name);
    if (it == stats.end()) continue;
    const MethodStats& st = it->second;
    s.methods.push_back({name, st.runs, st.docked, quantile(st.time, 0.5), maxFinite(st.time), quantile(st.v_n, 0.5),
                         quantile(st.impulse, 0.5), quantile(st.clearance, 0.0), quantile(st.compute, 0.5)});
  }
  s.only_planner_docks = onlyPlannerDocks(table);
  s.wall_time = rows.wall_time;
  return s;
}

}  // namespace

BenchResult runBench(const BenchCampaign& campaign, const CampaignControl& control) {
  CampaignJournal journal{campaign.options.journal, {}};
  if (!journal.options.dir.empty()) journal.identity = benchIdentity(campaign);
  const CampaignRows lines = runCampaign(
      campaign.runs.size(), campaign.options.jobs, [&](std::size_t i) { return csvLine(benchRecord(campaign, i)); }, control,
      journal);
  BenchResult result;
  static_cast<CampaignOutcome&>(result) = lines;
  result.problems = campaign.problems.size();
  if (!result.root) return result;
  result.runs = readRecords(lines, BenchRecord{});
  result.markdown = summaryMd(result.runs, campaign.options.seeds, result.planned, result.interrupted);
  result.summary = benchSummary(result.runs, result, problemOrder(result.runs).size());
  return result;
}

BenchResult bench(const BenchOptions& options, const CampaignControl& control) {
  return runBench(prepareBench(options), control);
}

void writeBenchFiles(const BenchResult& result, OutputSet& out) {
  out.add("results.csv", result.csv());
  out.add("summary.md", result.markdown);
  out.add("summary.svg", summarySvg(result.runs));
  const std::string host = hostName(), date = nowUtc();
  for (const std::string& p : problemOrder(result.runs)) out.add("ompl_" + p + ".log", omplLog(result.runs, p, host, date));
  out.commit();
  if (!result.interrupted && !result.journal.empty()) removeJournal(result.journal);
}

}  // namespace symdock
