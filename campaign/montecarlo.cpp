#include "campaign/montecarlo.hpp"

#include "campaign/flight.hpp"
#include "campaign/statistics.hpp"
#include "handoff/checksum.hpp"
#include "handoff/json_numbers.hpp"
#include "dynamics/contact.hpp"
#include "dynamics/controllers.hpp"
#include "dynamics/problem_setup.hpp"
#include "dynamics/simulation.hpp"
#include "handoff/plan_directory.hpp"
#include "handoff/svg.hpp"
#include "kinematics/types.hpp"
#include "planner/validation.hpp"
#include "problems/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

namespace symdock {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;


const std::vector<std::string>& montecarloMethods() {
  static const std::vector<std::string> m(kMontecarloMethodNames.begin(), kMontecarloMethodNames.end());
  return m;
}

namespace {

void checkOptions(const MonteCarloOptions& options) {
  if (options.runs < 1 || options.runs > kMaxMontecarloRuns) {
    throw UsageError(fmt::format("montecarlo: runs must be in [1, {}], got {}", kMaxMontecarloRuns, options.runs));
  }
  if (options.jobs < 1 || options.jobs > kMaxCampaignJobs) {
    throw UsageError(fmt::format("montecarlo: jobs must be in [1, {}], got {}", kMaxCampaignJobs, options.jobs));
  }
}

}  // namespace

namespace {

/// The campaign of a saved plan (MonteCarloOptions::plan): the directory's problem and plan.
MonteCarloCampaign savedPlanCampaign(const MonteCarloOptions& options) {
  const fs::path dir(options.plan);
  PlanDirectory pd = readPlanDirectory(dir);
  MonteCarloCampaign c{options, std::move(pd.problem), {}, sha256Hex(pd.problem_bytes), {}, dir.string(), nullptr, {}};
  const Json report = [&] {
    try {
      return Json::parse(readBytes(dir / kPlanJsonFile, kExitProblem));
    } catch (const Json::exception& e) {
      throw Error(kExitProblem, fmt::format("{}: {}", (dir / kPlanJsonFile).string(), e.what()));
    }
  }();
  PlanResult& r = c.nominal_plan;
  r.status = PlanStatus::Planned;
  r.objective = parseObjective(pd.data.objective).value_or(PlanningSpec::Objective::Time);
  OptimizationResult o;
  o.status = OptimizationStatus::Converged;
  o.trajectory = pd.data.trajectory;
  o.duration = o.trajectory.duration();
  try {
    o.contact.normal_speed = report.at("contact").at("normal_speed").get<double>();
    o.contact.impulse = report.at("contact").at("impulse").get<double>();
  } catch (const Json::exception& e) {
    throw Error(kExitProblem, fmt::format("{}: contact: {}", (dir / kPlanJsonFile).string(), e.what()));
  }
  r.optimization = std::move(o);
  c.plan_robust = pd.data.robust;
  c.onboard = makeFlightPlanData(c.nominal, c.trajectory(), onboardOptions(pd.data));  // the plan's own onboard data
  c.plan_data_sha256 = sha256Hex(readBytes(dir / kPlanDataFile, kExitProblem));
  return c;
}

}  // namespace

MonteCarloCampaign prepareMontecarlo(const MonteCarloOptions& options) {
  checkOptions(options);
  if (!options.plan.empty()) return savedPlanCampaign(options);
  MonteCarloCampaign c = prepareMontecarlo(options, loadProblem(options.problem));
  c.problem_sha256 = sha256Hex(readBytes(options.problem, kExitProblem));
  return c;
}

MonteCarloCampaign prepareMontecarlo(const MonteCarloOptions& options, DockingProblem nominal) {
  checkOptions(options);
  MonteCarloCampaign c{options, std::move(nominal), {}, {}, {}, {}, nullptr, {}};
  PlanOptions po;
  po.objective = c.nominal.planning.objective;
  po.validation.simulator = simulatorOptions(c.nominal, options.dispersions.drive);
  po.compare_resolved_rate = false;
  c.nominal_plan = plan(c.nominal, po);
  if (c.nominal_plan.status != PlanStatus::Planned) {
    throw Error(planExitCode(c.nominal_plan.status), fmt::format("montecarlo: the nominal plan failed ({}): {}",
                                                                    toString(c.nominal_plan.status), c.nominal_plan.message));
  }
  c.onboard = makeFlightPlanData(c.nominal, c.trajectory(), po.validation);
  return c;
}

CampaignIdentity montecarloIdentity(const MonteCarloCampaign& c) {
  CampaignIdentity id;
  id["campaign"] = "montecarlo";
  id["problem_sha256"] = c.problem_sha256;
  id["seed"] = c.options.seed;
  id["runs"] = c.options.runs;
  id["dispersions"] = dispersionsJson(c.options.dispersions);
  id["columns_sha256"] = sha256Hex(montecarloHeader(c.nominal));
  if (!c.plan_dir.empty()) id["plan_data_sha256"] = c.plan_data_sha256;
  return id;
}

std::string montecarloHeader(const DockingProblem& p) { return csvHeader(MonteCarloRun::sized(p.chain.numLinks())); }

MonteCarloRun montecarloRun(const MonteCarloCampaign& campaign, std::size_t r) {
  const auto t0 = std::chrono::steady_clock::now();
  Draw d = drawRun(campaign.nominal, campaign.options.dispersions, campaign.options.seed, r);
  const DockingProblem& p = d.problem;
  MonteCarloRun run;
  run.run = r;
  run.draw = std::move(d.drawn);
  // The plan's onboard tracker (the nominal plan's flight data, what an export ships) on the
  // dispersed chain. It honours max_accel by construction: no peak_rate_change.
  {
    const TrackerFlight f = flyTracker(p, campaign.onboard, campaign.trajectory(), d.simulator);
    const ValidationResult& v = f.v;
    FlightRecord& out = run.flights[0];
    out.status = v.status;
    out.captured = f.captured;
    out.true_captured = f.true_captured;
    out.docked = f.docked;
    out.time = v.time;
    out.final_error = v.final_error;
    if (f.captured) {
      out.normal_speed = v.normal_speed;
      out.tangential_speed = v.tangential_speed;
      out.impulse = v.impulse;
    }
    out.min_clearance = v.min_clearance;
    out.frame_rotation_deg = v.frame_rotation * kRadToDeg;
  }
  // The symmetric resolved-rate controller from the same dispersed start: the paper's law (rates
  // scaled to max_rate), then its limited variant (rate changes within max_accel dT per sample).
  for (const bool limited : {false, true}) {
    DockingTask task = dockingTask(p);
    task.initial_frame_angle = 0.0;
    task.trace = TraceContent::Geometry;  // the run measures clearance, joint limits and the final contact only
    if (limited) task.max_accel = p.joints.max_accel;
    const DockingResult rr = simulateDocking(p.chain, ControllerOptions{}, task, d.simulator);
    FlightRecord& out = run.flights[limited ? 2 : 1];
    out.status = rr.status;
    out.captured = rr.status == DockingStatus::Captured;
    out.min_clearance = traceClearance(p, rr.trace.points);
    out.true_captured = out.captured && rr.final_error < p.control.capture_tolerance;
    out.time = rr.time;
    out.final_error = rr.final_error;
    if (out.captured) {
      const ContactState cs = contactState(p.chain, p.target, rr.trace.points.back(), rr.final_end_a_velocity);
      out.normal_speed = cs.normal_speed;
      out.tangential_speed = cs.tangential_speed;
      out.impulse = cs.impulse;
    }
    out.docked = out.true_captured && out.min_clearance >= 0.0 && jointLimitExcursion(p, rr.trace.theta) <= 1e-9 &&
                 inCaptureWindow(p, out.normal_speed.value_or(0.0));
    out.frame_rotation_deg = rr.frame_rotation * kRadToDeg;
    out.peak_rate_change = rr.peak_rate_change;
  }
  run.compute_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

// ---------------------------------------------------------------------------------------------
// Summaries, from the runs as printed (campaign/runner.hpp: determinism).

namespace {

Percentiles percentiles(const std::vector<double>& v) {
  return {quantile(v, 0.05), quantile(v, 0.5), quantile(v, 0.95), quantile(v, 0.0), quantile(v, 1.0)};
}

/// `value` of method k's flight in every run (of the captured runs only, with `captured_only`;
/// NaN for an absent optional).
template <class Get>
std::vector<double> column(const std::vector<MonteCarloRun>& runs, std::size_t k, bool captured_only, Get value) {
  std::vector<double> out;
  for (const MonteCarloRun& r : runs) {
    const FlightRecord& f = r.flights[k];
    if (captured_only && !f.captured) continue;
    out.push_back(value(f));
  }
  return out;
}

Rate rate(std::size_t k, std::size_t n) {
  const Interval w = wilsonInterval(k, n);
  return {k, static_cast<double>(k) / static_cast<double>(std::max<std::size_t>(n, 1)), w.low, w.high};
}

MethodSummary methodSummary(const std::vector<MonteCarloRun>& runs, std::size_t k, double max_accel) {
  MethodSummary m;
  std::size_t cap = 0, true_cap = 0, docked = 0;
  for (const MonteCarloRun& r : runs) {
    const FlightRecord& f = r.flights[k];
    cap += f.captured;
    true_cap += f.true_captured;
    docked += f.docked;
    ++m.statuses[toString(f.status)];
  }
  m.captured = rate(cap, runs.size());
  m.true_captured = rate(true_cap, runs.size());
  m.docked = rate(docked, runs.size());
  // Runs whose commanded rate changed by at most max_accel dT per sample (none for the plan's
  // tracker: the plan honours max_accel by construction).
  const bool tracker = k == 0;
  if (!tracker) {
    std::size_t within = 0;
    for (const MonteCarloRun& r : runs) within += valueOrNan(r.flights[k].peak_rate_change) <= max_accel * (1.0 + 1e-9);
    m.within_accel_limit = within;
    m.peak_rate_change = percentiles(column(runs, k, false, [](const FlightRecord& f) { return valueOrNan(f.peak_rate_change); }));
  }
  m.time = percentiles(column(runs, k, true, [](const FlightRecord& f) { return f.time; }));
  m.normal_speed = percentiles(column(runs, k, true, [](const FlightRecord& f) { return valueOrNan(f.normal_speed); }));
  m.impulse = percentiles(column(runs, k, true, [](const FlightRecord& f) { return valueOrNan(f.impulse); }));
  m.min_clearance = percentiles(column(runs, k, false, [](const FlightRecord& f) { return f.min_clearance; }));
  m.final_error = percentiles(column(runs, k, false, [](const FlightRecord& f) { return f.final_error; }));
  m.frame_rotation_deg = percentiles(column(runs, k, false, [](const FlightRecord& f) { return f.frame_rotation_deg; }));
  return m;
}

const std::vector<std::string> kColours = {"#e67e22", "#8e44ad", "#16a085"};

/// A histogram of one flight quantity over the runs of every method (captured runs only, with
/// `captured_only`).
template <class Get>
std::string histogramSvg(const std::vector<MonteCarloRun>& runs, bool captured_only, Get value, const std::string& label,
                         const std::string& title) {
  std::vector<std::vector<double>> data;
  double lo = 1e300, hi = -1e300;
  for (std::size_t k = 0; k < kMontecarloMethods; ++k) {
    std::vector<double> v = column(runs, k, captured_only, value);
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    for (double x : v) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    data.push_back(std::move(v));
  }
  SvgPlot plot(900, 480, /*equal_aspect=*/false);
  plot.setTitle(title);
  plot.setXLabel(label);
  plot.setYLabel("runs");
  if (lo > hi) {
    plot.setRange(0.0, 1.0, 0.0, 1.0);
    plot.text(Vec2(0.5, 0.5), "no data", 14, "middle");
    return plot.render();
  }
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    lo -= 0.5 * std::max(1e-9, std::abs(lo) * 1e-3);
    hi += 0.5 * std::max(1e-9, std::abs(hi) * 1e-3);
  }
  const int bins = 30;
  const double w = (hi - lo) / bins;
  double peak = 1.0;
  std::vector<std::vector<int>> counts(data.size(), std::vector<int>(bins, 0));
  for (std::size_t k = 0; k < data.size(); ++k) {
    for (double x : data[k]) {
      const int b = std::clamp(static_cast<int>((x - lo) / w), 0, bins - 1);
      peak = std::max(peak, static_cast<double>(++counts[k][static_cast<std::size_t>(b)]));
    }
  }
  plot.setRange(lo, hi, 0.0, 1.35 * peak);
  for (std::size_t k = 0; k < data.size(); ++k) {
    bool first = true;
    for (int b = 0; b < bins; ++b) {
      const int n = counts[k][static_cast<std::size_t>(b)];
      if (n == 0) continue;
      Points2 bar(2, 4);
      const double x0 = lo + b * w, x1 = x0 + w;
      bar << x0, x1, x1, x0, 0.0, 0.0, n, n;
      plot.polygon(bar, Style{kColours[k], 1.0, kColours[k], 0.35, "", 1.0},
                   first ? fmt::format("{} ({} runs)", kMontecarloMethodNames[k], data[k].size()) : "");
      first = false;
    }
  }
  return plot.render();
}

std::string scatterSvg(const std::vector<MonteCarloRun>& runs) {
  SvgPlot plot(900, 600, /*equal_aspect=*/false);
  plot.setTitle("contact normal speed vs impulse (captured runs)");
  plot.setXLabel("v_n [m/s]");
  plot.setYLabel("impulse [N s]");
  BoundingBox box;
  std::vector<std::vector<Vec2>> pts(kMontecarloMethods);
  for (std::size_t k = 0; k < kMontecarloMethods; ++k) {
    for (const MonteCarloRun& r : runs) {
      const FlightRecord& f = r.flights[k];
      if (!f.captured) continue;
      const Vec2 p(valueOrNan(f.normal_speed), valueOrNan(f.impulse));
      if (!p.allFinite()) continue;
      pts[k].push_back(p);
      box.add(p);
    }
  }
  if (std::all_of(pts.begin(), pts.end(), [](const std::vector<Vec2>& v) { return v.empty(); })) {
    plot.setRange(0.0, 1.0, 0.0, 1.0);
    plot.text(Vec2(0.5, 0.5), "no captured run", 14, "middle");
    return plot.render();
  }
  box.add(Vec2(0.0, 0.0));
  box.applyWithLegendRoom(plot);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    for (std::size_t i = 0; i < pts[k].size(); ++i) {
      plot.marker(pts[k][i], k == 0 ? "dot" : k == 1 ? "diamond" : "square", 5, Style{kColours[k], 1.0, kColours[k], 0.6, "", 0.8},
                  i == 0 ? kMontecarloMethodNames[k] : "");
    }
  }
  return plot.render();
}

std::optional<RobustBrief> robustBrief(const Json& robust) {
  if (robust.is_null()) return std::nullopt;
  try {
    return RobustBrief{robust.at("certified").get<bool>(), robust.at("docked").get<double>(),
                       robust.at("wilson_low").get<double>(), robust.at("seed").get<std::uint64_t>(),
                       robust.at("nominal_duration").get<double>()};
  } catch (const Json::exception& e) {
    throw Error(kExitProblem, fmt::format("the plan's robust record: {}", e.what()));
  }
}

}  // namespace

MonteCarloSummary summariseMontecarlo(const MonteCarloCampaign& campaign, const std::vector<MonteCarloRun>& runs,
                                      bool interrupted) {
  const DockingProblem& nominal = campaign.nominal;
  const PlanResult& plan_result = campaign.nominal_plan;
  MonteCarloSummary s;
  s.problem = nominal.name;
  s.interrupted = interrupted;
  s.runs = runs.size();
  s.requested_runs = campaign.options.runs;
  s.seed = campaign.options.seed;
  s.dispersions = dispersionsJson(campaign.options.dispersions);
  s.nominal_plan = {toString(plan_result.objective),
                    campaign.trajectory().duration(),
                    plan_result.optimization->contact.normal_speed,
                    plan_result.optimization->contact.impulse,
                    nominal.target.capture_speed_min,
                    nominal.target.capture_speed_max,
                    campaign.plan_dir,
                    robustBrief(campaign.plan_robust)};
  for (std::size_t k = 0; k < kMontecarloMethods; ++k) s.methods[k] = methodSummary(runs, k, nominal.joints.max_accel);
  return s;
}

MonteCarloResult runMontecarlo(const MonteCarloCampaign& campaign, const CampaignControl& control) {
  CampaignJournal journal{campaign.options.journal, {}};
  if (!journal.options.dir.empty()) {
    if (campaign.problem_sha256.empty()) throw UsageError("montecarlo: a journal needs the campaign's problem file (options.problem)");
    journal.identity = montecarloIdentity(campaign);
  }
  const CampaignRows lines = runCampaign(
      campaign.options.runs, campaign.options.jobs, [&](std::size_t r) { return csvLine(montecarloRun(campaign, r)); }, control,
      journal);
  MonteCarloResult result;
  static_cast<CampaignOutcome&>(result) = lines;
  result.problem_name = campaign.nominal.name;
  result.links = campaign.nominal.chain.numLinks();
  if (!result.root) return result;
  result.runs = readRecords(lines, MonteCarloRun::sized(result.links));
  result.summary = summariseMontecarlo(campaign, result.runs, result.interrupted);
  return result;
}

MonteCarloResult montecarlo(const MonteCarloOptions& options, const CampaignControl& control) {
  return runMontecarlo(prepareMontecarlo(options), control);
}

void writeMontecarloFiles(const MonteCarloResult& result, OutputSet& out) {
  const std::vector<MonteCarloRun>& runs = result.runs;
  const std::string& name = result.problem_name;
  auto time = [](const FlightRecord& f) { return f.time; };
  auto v_n = [](const FlightRecord& f) { return valueOrNan(f.normal_speed); };
  auto impulse = [](const FlightRecord& f) { return valueOrNan(f.impulse); };
  auto clearance = [](const FlightRecord& f) { return f.min_clearance; };
  out.add("runs.csv", result.csv());
  out.add("summary.json", result.summaryJson().dump(2) + "\n");
  out.add("hist_time.svg", histogramSvg(runs, true, time, "docking time [s]", name + ": docking time"));
  out.add("hist_normal_speed.svg", histogramSvg(runs, true, v_n, "contact normal speed v_n [m/s]", name + ": contact speed"));
  out.add("hist_impulse.svg", histogramSvg(runs, true, impulse, "contact impulse [N s]", name + ": impulse"));
  out.add("hist_clearance.svg",
          histogramSvg(runs, false, clearance, "min clearance of the true chain [m]", name + ": clearance"));
  out.add("scatter_speed_impulse.svg", scatterSvg(runs));
  out.commit();
  if (!result.interrupted && !result.journal.empty()) removeJournal(result.journal);
}

}  // namespace symdock
