#include "handoff/montecarlo_records.hpp"

namespace symdock {

DrawnParameters DrawnParameters::sized(int links) {
  DrawnParameters d;
  const std::size_t n = static_cast<std::size_t>(links), j = n > 0 ? n - 1 : 0;
  d.mass.assign(n, 0.0);
  d.inertia.assign(n, 0.0);
  d.com.assign(n, 0.0);
  d.theta0_deg.assign(j, 0.0);
  d.encoder_bias_deg.assign(j, 0.0);
  return d;
}

MonteCarloRun MonteCarloRun::sized(int links) {
  MonteCarloRun r;
  r.draw = DrawnParameters::sized(links);
  return r;
}

DockingStatus parseDockingStatus(const std::string& text, std::string_view column) {
  for (const DockingStatus s : {DockingStatus::Captured, DockingStatus::Singular, DockingStatus::Timeout,
                                DockingStatus::Completed, DockingStatus::SolverFailure}) {
    if (text == toString(s)) return s;
  }
  throw CorruptError(fmt::format("CSV column {}: '{}' is not a docking status", column, text));
}

std::string runsCsv(const std::vector<MonteCarloRun>& runs, int links) {
  std::string s = csvHeader(MonteCarloRun::sized(links)) + "\n";
  for (const MonteCarloRun& r : runs) s += csvLine(r) + "\n";
  return s;
}

namespace {

Json percentilesJson(const Percentiles& p) {
  return {{"p5", numOrNull(p.p5)}, {"p50", numOrNull(p.p50)}, {"p95", numOrNull(p.p95)},
          {"min", numOrNull(p.min)}, {"max", numOrNull(p.max)}};
}

Json methodJson(const MethodSummary& m) {
  Json st = Json::object();
  for (const auto& [k, v] : m.statuses) st[k] = v;
  auto wilson = [](const Rate& r) { return Json{roundSig(r.low), roundSig(r.high)}; };
  return {{"captured", m.captured.count},
          {"capture_rate", roundSig(m.captured.rate)},
          {"capture_rate_wilson95", wilson(m.captured)},
          {"true_captured", m.true_captured.count},
          {"true_capture_rate", roundSig(m.true_captured.rate)},
          {"true_capture_rate_wilson95", wilson(m.true_captured)},
          {"docked", m.docked.count},
          {"docked_rate", roundSig(m.docked.rate)},
          {"docked_rate_wilson95", wilson(m.docked)},
          {"statuses", st},
          {"within_accel_limit", m.within_accel_limit ? Json(*m.within_accel_limit) : Json(nullptr)},
          {"peak_rate_change", percentilesJson(m.peak_rate_change)},
          {"time", percentilesJson(m.time)},
          {"normal_speed", percentilesJson(m.normal_speed)},
          {"impulse", percentilesJson(m.impulse)},
          {"min_clearance", percentilesJson(m.min_clearance)},
          {"final_error", percentilesJson(m.final_error)},
          {"frame_rotation_deg", percentilesJson(m.frame_rotation_deg)}};
}

Json robustJson(const std::optional<RobustBrief>& r) {
  if (!r) return nullptr;
  return {{"certified", r->certified},
          {"docked", r->docked},
          {"wilson_low", r->wilson_low},
          {"seed", r->seed},
          {"nominal_duration", r->nominal_duration}};
}

}  // namespace

Json montecarloSummaryJson(const MonteCarloSummary& s) {
  const NominalPlanBrief& n = s.nominal_plan;
  Json j;
  j["problem"] = s.problem;
  j["status"] = s.interrupted ? "interrupted" : "completed";
  j["runs"] = s.runs;
  j["requested_runs"] = s.requested_runs;
  j["seed"] = s.seed;
  j["dispersions"] = s.dispersions;
  j["nominal_plan"] = {{"objective", n.objective},
                       {"duration", roundSig(n.duration)},
                       {"normal_speed", roundSig(n.normal_speed)},
                       {"impulse", roundSig(n.impulse)},
                       {"window", {n.window_min, n.window_max}},
                       {"source", n.source.empty() ? Json("planned") : Json(n.source)},
                       {"robust", robustJson(n.robust)}};
  Json methods = Json::object();
  for (std::size_t k = 0; k < kMontecarloMethods; ++k) methods[kMontecarloMethodNames[k]] = methodJson(s.methods[k]);
  j["methods"] = methods;
  j["definitions"] = {{"captured", "the sensed |P_T - P_A| (camera noise included) below control.capture_tolerance at a sample"},
                      {"true_captured", "captured, and the true |P_T - P_A| at that sample below control.capture_tolerance"},
                      {"docked", "true_captured, certified clearance of the true chain >= 0, joints within their limits "
                                 "(resolved-rate control), contact normal speed inside target.capture_speed"},
                      {"capture_rate_wilson95", "95 % Wilson score interval of the capture rate"},
                      {"percentiles", "type 7 (linear interpolation); time, normal_speed, impulse over captured runs"}};
  return j;
}

}  // namespace symdock
