#include "campaign/montecarlo.hpp"

#include "campaign/flight.hpp"
#include "campaign/statistics.hpp"
#include "campaign/table.hpp"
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

namespace {

const std::vector<std::string>& resultColumns() {
  static const std::vector<std::string> c = {"status", "captured", "true_captured", "docked", "time [s]", "final_error [m]", "v_n [m/s]",
                                             "v_t [m/s]", "impulse [N s]", "min_clearance [m]", "frame_rotation [deg]",
                                             "peak_rate_change [rad/s^2]"};
  return c;
}

}  // namespace

const std::vector<std::string>& montecarloMethods() {
  static const std::vector<std::string> m = {"tracker", "resolved_rate", "resolved_rate_limited"};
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
  MonteCarloCampaign c{options, std::move(pd.problem), {}, sha256Hex(pd.problem_bytes), {}, dir.string(), nullptr};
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
  MonteCarloCampaign c{options, std::move(nominal), {}, {}, {}, {}, nullptr};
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

std::string montecarloHeader(const DockingProblem& p) {
  std::string h = "run";
  for (int i = 1; i <= p.chain.numLinks(); ++i) h += fmt::format(",mass_{0} [kg],inertia_{0} [kg m^2],com_{0}", i);
  for (int j = 1; j < p.chain.numLinks(); ++j) h += fmt::format(",theta0_{} [deg]", j);
  h += ",target_vx [m/s],target_vy [m/s],sampling_time [s],servo_gain_factor,max_torque [N m],noise_seed";
  for (int j = 1; j < p.chain.numLinks(); ++j) h += fmt::format(",encoder_bias_{} [deg]", j);
  h += ",jitter_seed";
  for (const std::string& m : montecarloMethods()) {
    for (const std::string& c : resultColumns()) h += "," + m + "_" + c;
  }
  return h + ",compute_time [s]";
}

std::string montecarloRow(const MonteCarloCampaign& campaign, std::size_t r) {
  const auto t0 = std::chrono::steady_clock::now();
  Draw d = drawRun(campaign.nominal, campaign.options.dispersions, campaign.options.seed, r);
  const DockingProblem& p = d.problem;
  std::vector<std::string> c = {std::to_string(r)};
  c.insert(c.end(), d.cells.begin(), d.cells.end());
  // The plan's onboard tracker (the nominal plan's flight data, what an export ships) on the
  // dispersed chain.
  const TrackerFlight f = flyTracker(p, campaign.onboard, campaign.trajectory(), d.simulator);
  const ValidationResult& v = f.v;
  {
    const bool cap = f.captured;
    const bool docked = f.docked;
    c.insert(c.end(), {toString(v.status), cap ? "1" : "0", f.true_captured ? "1" : "0", docked ? "1" : "0", cell(v.time),
                       cell(v.final_error),
                       cap ? cell(v.normal_speed) : "", cap ? cell(v.tangential_speed) : "", cap ? cell(v.impulse) : "",
                       cell(v.min_clearance), cell(v.frame_rotation * kRadToDeg), ""});  // the plan honours max_accel
  }
  // The symmetric resolved-rate controller from the same dispersed start: the paper's law (rates
  // scaled to max_rate), then its limited variant (rate changes within max_accel dT per sample).
  for (const bool limited : {false, true}) {
    DockingTask task = dockingTask(p);
    task.initial_frame_angle = 0.0;
    if (limited) task.max_accel = p.joints.max_accel;
    const DockingResult rr = simulateDocking(p.chain, ControllerOptions{}, task, d.simulator);
    const bool cap = rr.status == DockingStatus::Captured;
    const double clearance = traceClearance(p, rr.trace.points);
    const ContactState cs = cap ? contactState(p.chain, p.target, rr.trace.points.back(), rr.trace.v_a.back()) : ContactState{};
    const bool true_cap = cap && rr.final_error < p.control.capture_tolerance;
    const bool docked =
        true_cap && clearance >= 0.0 && jointLimitExcursion(p, rr.trace.theta) <= 1e-9 && inCaptureWindow(p, cs.normal_speed);
    c.insert(c.end(), {toString(rr.status), cap ? "1" : "0", true_cap ? "1" : "0", docked ? "1" : "0", cell(rr.time),
                       cell(rr.final_error), cap ? cell(cs.normal_speed) : "", cap ? cell(cs.tangential_speed) : "",
                       cap ? cell(cs.impulse) : "", cell(clearance), cell(rr.frame_rotation * kRadToDeg),
                       cell(rr.peak_rate_change)});
  }
  c.push_back(fmt::format("{:.4f}", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
  return joinCsv(c);
}

// ---------------------------------------------------------------------------------------------
// Summaries, from the rows' text only (campaign/runner.hpp: determinism).

namespace {


Json percentiles(const std::vector<double>& v) {
  return {{"p5", numOrNull(quantile(v, 0.05))}, {"p50", numOrNull(quantile(v, 0.5))}, {"p95", numOrNull(quantile(v, 0.95))},
          {"min", numOrNull(quantile(v, 0.0))}, {"max", numOrNull(quantile(v, 1.0))}};
}

std::vector<double> column(const CsvTable& t, const std::string& name, const std::string& only_if = "") {
  std::vector<double> out;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (!only_if.empty() && t.text(i, only_if) != "1") continue;
    out.push_back(t.number(i, name));
  }
  return out;
}

Json methodSummary(const CsvTable& t, const std::string& m, double max_accel) {
  std::size_t cap = 0, true_cap = 0, docked = 0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    cap += t.text(i, m + "_captured") == "1";
    true_cap += t.text(i, m + "_true_captured") == "1";
    docked += t.text(i, m + "_docked") == "1";
  }
  const Interval w = wilsonInterval(cap, t.rows()), wt = wilsonInterval(true_cap, t.rows()),
                 wd = wilsonInterval(docked, t.rows());
  const double n = static_cast<double>(std::max<std::size_t>(t.rows(), 1));
  // Runs whose commanded rate changed by at most max_accel dT per sample (null for the plan's
  // tracker: the plan honours max_accel by construction).
  Json within = nullptr;
  if (m != "tracker") {
    std::size_t k = 0;
    for (std::size_t i = 0; i < t.rows(); ++i) k += t.number(i, m + "_peak_rate_change") <= max_accel * (1.0 + 1e-9);
    within = k;
  }
  std::map<std::string, std::size_t> statuses;
  for (std::size_t i = 0; i < t.rows(); ++i) ++statuses[t.text(i, m + "_status")];
  Json st = Json::object();
  for (const auto& [k, v] : statuses) st[k] = v;
  return {{"captured", cap},
          {"capture_rate", roundSig(static_cast<double>(cap) / n)},
          {"capture_rate_wilson95", {roundSig(w.low), roundSig(w.high)}},
          {"true_captured", true_cap},
          {"true_capture_rate", roundSig(static_cast<double>(true_cap) / n)},
          {"true_capture_rate_wilson95", {roundSig(wt.low), roundSig(wt.high)}},
          {"docked", docked},
          {"docked_rate", roundSig(static_cast<double>(docked) / n)},
          {"docked_rate_wilson95", {roundSig(wd.low), roundSig(wd.high)}},
          {"statuses", st},
          {"within_accel_limit", within},
          {"peak_rate_change", percentiles(m == "tracker" ? std::vector<double>{} : column(t, m + "_peak_rate_change"))},
          {"time", percentiles(column(t, m + "_time", m + "_captured"))},
          {"normal_speed", percentiles(column(t, m + "_v_n", m + "_captured"))},
          {"impulse", percentiles(column(t, m + "_impulse", m + "_captured"))},
          {"min_clearance", percentiles(column(t, m + "_min_clearance"))},
          {"final_error", percentiles(column(t, m + "_final_error"))},
          {"frame_rotation_deg", percentiles(column(t, m + "_frame_rotation"))}};
}

const std::vector<std::string> kColours = {"#e67e22", "#8e44ad", "#16a085"};

std::string histogramSvg(const CsvTable& t, const std::string& col, const std::string& label, const std::string& title) {
  std::vector<std::vector<double>> data;
  double lo = 1e300, hi = -1e300;
  for (const std::string& m : montecarloMethods()) {
    std::vector<double> v = column(t, m + "_" + col, col == "min_clearance" || col == "final_error" ? "" : m + "_captured");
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
                   first ? fmt::format("{} ({} runs)", montecarloMethods()[k], data[k].size()) : "");
      first = false;
    }
  }
  return plot.render();
}

std::string scatterSvg(const CsvTable& t) {
  SvgPlot plot(900, 600, /*equal_aspect=*/false);
  plot.setTitle("contact normal speed vs impulse (captured runs)");
  plot.setXLabel("v_n [m/s]");
  plot.setYLabel("impulse [N s]");
  BoundingBox box;
  std::vector<std::vector<Vec2>> pts(montecarloMethods().size());
  for (std::size_t k = 0; k < montecarloMethods().size(); ++k) {
    const std::string& m = montecarloMethods()[k];
    for (std::size_t i = 0; i < t.rows(); ++i) {
      if (t.text(i, m + "_captured") != "1") continue;
      const Vec2 p(t.number(i, m + "_v_n"), t.number(i, m + "_impulse"));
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
                  i == 0 ? montecarloMethods()[k] : "");
    }
  }
  return plot.render();
}

Json montecarloSummary(const MonteCarloCampaign& campaign, const CsvTable& table, const CampaignRows& rows) {
  const DockingProblem& nominal = campaign.nominal;
  const PlanResult& plan_result = campaign.nominal_plan;
  Json s;
  s["problem"] = nominal.name;
  s["status"] = rows.interrupted ? "interrupted" : "completed";
  s["runs"] = table.rows();
  s["requested_runs"] = campaign.options.runs;
  s["seed"] = campaign.options.seed;
  s["dispersions"] = dispersionsJson(campaign.options.dispersions);
  s["nominal_plan"] = {{"objective", toString(plan_result.objective)},
                       {"duration", roundSig(campaign.trajectory().duration())},
                       {"normal_speed", roundSig(plan_result.optimization->contact.normal_speed)},
                       {"impulse", roundSig(plan_result.optimization->contact.impulse)},
                       {"window", {nominal.target.capture_speed_min, nominal.target.capture_speed_max}},
                       {"source", campaign.plan_dir.empty() ? Json("planned") : Json(campaign.plan_dir)},
                       {"robust", campaign.plan_robust.is_null()
                                      ? Json(nullptr)
                                      : Json{{"certified", campaign.plan_robust.at("certified")},
                                             {"docked", campaign.plan_robust.at("docked")},
                                             {"wilson_low", campaign.plan_robust.at("wilson_low")},
                                             {"seed", campaign.plan_robust.at("seed")},
                                             {"nominal_duration", campaign.plan_robust.at("nominal_duration")}}}};
  Json methods = Json::object();
  for (const std::string& m : montecarloMethods()) methods[m] = methodSummary(table, m, nominal.joints.max_accel);
  s["methods"] = methods;
  s["definitions"] = {{"captured", "the sensed |P_T - P_A| (camera noise included) below control.capture_tolerance at a sample"},
                      {"true_captured", "captured, and the true |P_T - P_A| at that sample below control.capture_tolerance"},
                      {"docked", "true_captured, certified clearance of the true chain >= 0, joints within their limits "
                                 "(resolved-rate control), contact normal speed inside target.capture_speed"},
                      {"capture_rate_wilson95", "95 % Wilson score interval of the capture rate"},
                      {"percentiles", "type 7 (linear interpolation); time, normal_speed, impulse over captured runs"}};
  return s;
}

}  // namespace

MonteCarloResult runMontecarlo(const MonteCarloCampaign& campaign, const CampaignControl& control) {
  MonteCarloResult result;
  CampaignJournal journal{campaign.options.journal, {}};
  if (!journal.options.dir.empty()) {
    if (campaign.problem_sha256.empty()) throw UsageError("montecarlo: a journal needs the campaign's problem file (options.problem)");
    journal.identity = montecarloIdentity(campaign);
  }
  static_cast<CampaignRows&>(result) = runCampaign(
      campaign.options.runs, campaign.options.jobs, [&](std::size_t r) { return montecarloRow(campaign, r); }, control, journal);
  result.header = montecarloHeader(campaign.nominal);
  result.problem_name = campaign.nominal.name;
  if (!result.root) return result;
  result.summary = montecarloSummary(campaign, CsvTable(result.header, result.rows), result);
  return result;
}

MonteCarloResult montecarlo(const MonteCarloOptions& options, const CampaignControl& control) {
  return runMontecarlo(prepareMontecarlo(options), control);
}

void writeMontecarloFiles(const MonteCarloResult& result, OutputSet& out) {
  const CsvTable table(result.header, result.rows);
  const std::string& name = result.problem_name;
  out.add("runs.csv", result.csv());
  out.add("summary.json", result.summary.dump(2) + "\n");
  out.add("hist_time.svg", histogramSvg(table, "time", "docking time [s]", name + ": docking time"));
  out.add("hist_normal_speed.svg", histogramSvg(table, "v_n", "contact normal speed v_n [m/s]", name + ": contact speed"));
  out.add("hist_impulse.svg", histogramSvg(table, "impulse", "contact impulse [N s]", name + ": impulse"));
  out.add("hist_clearance.svg", histogramSvg(table, "min_clearance", "min clearance of the true chain [m]", name + ": clearance"));
  out.add("scatter_speed_impulse.svg", scatterSvg(table));
  out.commit();
  if (!result.interrupted && !result.journal.empty()) removeJournal(result.journal);
}

}  // namespace symdock
