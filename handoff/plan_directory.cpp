#include "handoff/plan_directory.hpp"

#include "handoff/checksum.hpp"
#include "handoff/svg.hpp"
#include "handoff/tracker_log.hpp"

#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "dynamics/problem_setup.hpp"
#include "planner/flight_tracker.hpp"
#include "planner/sampling.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>

namespace symdock {

namespace {

constexpr double kCsvStep = 0.02;  // [s] trajectory.csv resolution (plus t = T)

/// plan.json's stages.validation (also plan_data.json's "validation").
Json validationJson(const PlanResult& r) {
  if (!r.validation) return nullptr;
  const ValidationResult& v = *r.validation;
  return {{"status", toString(v.status)},
          {"time", numOrNull(v.time)},
          {"final_error", numOrNull(v.final_error)},
          {"normal_speed", numOrNull(v.normal_speed)},
          {"tangential_speed", numOrNull(v.tangential_speed)},
          {"impulse", numOrNull(v.impulse)},
          {"min_clearance", numOrNull(v.min_clearance)},
          {"frame_rotation_deg", numOrNull(v.frame_rotation * kRadToDeg)},
          {"max_tracking_error", numOrNull(v.max_tracking_error)},
          {"min_sigma", numOrNull(v.min_sigma)},
          {"damped_samples", v.damped_samples}};
}

}  // namespace

namespace {

Json marginsJson(const RobustMargins& m) {
  return {{"speed_lo", numOrNull(m.speed_lo)},
          {"speed_hi", numOrNull(m.speed_hi)},
          {"clearance", numOrNull(m.clearance)},
          {"feedback_speed", m.feedback_speed > 0.0 ? numOrNull(m.feedback_speed) : Json(nullptr)},
          {"extra_time", m.extra_time > 0.0 ? numOrNull(m.extra_time) : Json(nullptr)}};
}

Json failuresJson(const RobustFailures& f) {
  return {{"not_captured", f.not_captured},
          {"false_capture", f.false_capture},
          {"clearance", f.clearance},
          {"speed_above", f.speed_above},
          {"speed_below", f.speed_below}};
}

}  // namespace

Json robustJson(const RobustCertificate& c) {
  Json rounds = Json::array();
  for (const RobustRound& r : c.rounds) {
    rounds.push_back({{"margins", marginsJson(r.margins)},
                      {"duration", numOrNull(r.duration)},
                      {"first_run", r.first_run},
                      {"runs", r.runs},
                      {"docked_runs", r.docked_runs},
                      {"wilson_low", numOrNull(r.wilson_low)},
                      {"predicted_failure", numOrNull(r.predicted_failure)},
                      {"failures", failuresJson(r.failures)}});
  }
  return {{"certified", c.certified},
          {"docked", numOrNull(c.docked)},
          {"confidence", numOrNull(c.confidence)},
          {"runs", c.runs},
          {"docked_runs", c.docked_runs},
          {"wilson_low", numOrNull(c.wilson_low)},
          {"seed", c.seed},
          {"first_run", c.first_run},
          {"sizing_runs", c.sizing_runs},
          {"margins", marginsJson(c.margins)},
          {"nominal_duration", numOrNull(c.nominal_duration)},
          {"duration", numOrNull(c.duration)},
          {"cost_percent", numOrNull(c.costPercent())},
          {"dispersions_sha256", c.dispersions_sha256},
          {"dispersions", c.dispersions_json.empty() ? Json(nullptr) : Json::parse(c.dispersions_json)},
          {"rounds", rounds},
          {"time", numOrNull(c.time)}};
}

Json planJson(const DockingProblem& problem, const PlanResult& r, Drive drive) {
  Json j;
  j["problem"] = textJson(problem.name);
  j["status"] = toString(r.status);
  j["message"] = textJson(r.message);
  j["objective"] = toString(r.objective);
  const bool converged = r.optimization && r.optimization->status == OptimizationStatus::Converged;
  const OptimizationResult* o = r.optimization ? &*r.optimization : nullptr;
  j["duration"] = converged ? numOrNull(o->duration) : Json(nullptr);
  if (converged) {
    j["contact"] = {{"normal_speed", numOrNull(o->contact.normal_speed)},
                    {"tangential_speed", numOrNull(o->contact.tangential_speed)},
                    {"impulse", numOrNull(o->contact.impulse)},
                    {"window", {numOrNull(problem.target.capture_speed_min), numOrNull(problem.target.capture_speed_max)}},
                    {"planned_window", {numOrNull(r.planned_window.x()), numOrNull(r.planned_window.y())}},
                    {"window_replans", r.window_replans},
                    {"window_deviations", r.window_deviations}};
    j["min_clearance"] = numOrNull(o->min_clearance);
    j["planned_clearance"] = numOrNull(r.planned_clearance);
  } else {
    j["contact"] = nullptr;
    j["min_clearance"] = nullptr;
    j["planned_clearance"] = nullptr;
  }
  j["clearance_replans"] = r.clearance_replans;
  j["lower_bound"] = r.lowerBound() ? numOrNull(*r.lowerBound()) : Json(nullptr);
  j["lower_bound_scope"] = r.lowerBoundScope();
  Json stages;
  if (r.sampling) {
    const SamplingResult& s = *r.sampling;
    stages["sampling"] = {{"status", toString(s.status)},
                          {"planner", s.planner},
                          {"path", toString(s.path_source)},
                          {"time", numOrNull(s.time)},
                          {"path_length", numOrNull(s.path_length)},
                          {"waypoints", s.path.size()},
                          {"goal_states", s.goal_states}};
  } else {
    stages["sampling"] = nullptr;
  }
  if (r.bound) {
    const DockingTimeBound& b = *r.bound;
    stages["bound"] = {{"status", toString(b.status)},
                       {"value", numOrNull(b.value)},
                       {"scope", b.scope},
                       {"time", numOrNull(b.time)},
                       {"boxes", b.boxes}};
  } else {
    stages["bound"] = nullptr;
  }
  if (o) {
    stages["optimization"] = {{"status", toString(o->status)},
                              {"iterations", o->iterations},
                              {"time", numOrNull(o->time)},
                              {"ipopt_status", o->ipopt_status},
                              {"max_constraint_violation", numOrNull(o->max_constraint_violation)},
                              {"retime_factor", converged ? Json(r.retime_factor) : Json(nullptr)},
                              {"retime_replans", r.retime_replans},
                              {"witness_start", r.witness_start},
                              {"rest_arrival", r.rest_arrival},
                              {"resolved_all_pairs", r.resolved_all_pairs},
                              {"resolved_torque_rows", r.resolved_torque_rows},
                              {"peak_torque", converged ? numOrNull(o->peak_torque) : Json(nullptr)},
                              {"max_torque", problem.joints.max_torque ? numOrNull(*problem.joints.max_torque) : Json(nullptr)}};
  } else {
    stages["optimization"] = nullptr;
  }
  stages["validation"] = validationJson(r);
  j["stages"] = stages;
  const auto comparisonJson = [](const std::optional<ResolvedRateComparison>& rc) {
    if (!rc) return Json(nullptr);
    const ResolvedRateComparison& c = *rc;
    return Json{{"status", toString(c.status)},
                {"time", numOrNull(c.time)},
                {"final_error", numOrNull(c.final_error)},
                {"min_clearance", numOrNull(c.min_clearance)},
                {"first_unsafe_time", c.first_unsafe_time ? numOrNull(*c.first_unsafe_time) : Json(nullptr)},
                {"joint_limit_excursion_deg", numOrNull(c.joint_limit_excursion * kRadToDeg)},
                {"peak_rate_change", numOrNull(c.peak_rate_change)},
                {"within_accel_limit", c.within_accel_limit}};
  };
  j["resolved_rate"] = comparisonJson(r.resolved_rate);
  j["resolved_rate_limited"] = comparisonJson(r.resolved_rate_limited);
  j["robust"] = r.robust ? robustJson(*r.robust) : Json(nullptr);
  j["drive"] = toString(drive);
  j["total_time"] = numOrNull(r.total_time);
  return j;
}

namespace {

std::vector<double> sampleTimes(double T) {
  std::vector<double> ts;
  for (int k = 0; k * kCsvStep < T - 1e-9; ++k) ts.push_back(k * kCsvStep);
  ts.push_back(T);
  return ts;
}

}  // namespace

std::vector<PlanSample> planSamples(const DockingProblem& problem, const Trajectory& traj) {
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  SymmetricData data(model);
  const int N = model.N;
  std::vector<PlanSample> samples;
  for (double t : sampleTimes(traj.duration())) {
    PlanSample& s = samples.emplace_back();
    s.t = t;
    s.q.resize(N);
    s.qdot.resize(N);
    s.qddot.resize(N);
    traj.evaluate(t, s.q, s.qdot, s.qddot);
    computeJacobian(model, data, s.q);
    s.end_a = data.p_A;
    s.v_a = data.J_v * s.qdot;
  }
  return samples;
}

namespace {

std::string trajectoryHeader(int N) {
  std::string s = "t [s]";
  for (int j = 1; j <= N; ++j) s += fmt::format(",q_{} [rad]", j);
  for (int j = 1; j <= N; ++j) s += fmt::format(",qdot_{} [rad/s]", j);
  for (int j = 1; j <= N; ++j) s += fmt::format(",qddot_{} [rad/s^2]", j);
  return s + ",end_a_x [m],end_a_y [m],v_a_x [m/s],v_a_y [m/s]";
}

}  // namespace

std::string planTrajectoryCsv(const DockingProblem& problem, const Trajectory& traj) {
  const int N = makeSymmetricModel(problem.chain).N;
  std::string s = trajectoryHeader(N) + "\n";
  for (const PlanSample& p : planSamples(problem, traj)) {
    s += fmt::format("{:.10g}", p.t);
    for (const VecX* x : {&p.q, &p.qdot, &p.qddot}) {
      for (int j = 0; j < N; ++j) s += fmt::format(",{:.12g}", (*x)(j));
    }
    s += fmt::format(",{:.12g},{:.12g},{:.12g},{:.12g}\n", p.end_a.x(), p.end_a.y(), p.v_a.x(), p.v_a.y());
  }
  return s;
}

std::vector<PlanSample> readPlanTrajectory(const std::filesystem::path& dir, int N) {
  const std::filesystem::path file = dir / kPlanTrajectoryFile;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw UsageError(fmt::format("{}: no {}", dir.string(), kPlanTrajectoryFile));
  const auto bad = [&](const std::string& where, const std::string& why) {
    return Error(kExitProblem, fmt::format("{}: {}: {}", file.string(), where, why));
  };
  std::istringstream in(readBytes(file, kExitProblem));
  std::string line;
  if (!std::getline(in, line) || line != trajectoryHeader(N)) {
    throw bad("header", fmt::format("must be `{}` ({} symmetric joints)", trajectoryHeader(N), N));
  }
  const std::size_t cells = 1 + 3 * static_cast<std::size_t>(N) + 4;
  std::vector<double> row(cells);
  std::vector<PlanSample> samples;
  for (std::size_t r = 1; std::getline(in, line); ++r) {
    if (line.empty()) continue;
    std::vector<std::string_view> parts;
    for (std::size_t a = 0, b = 0; b != std::string::npos; a = b + 1) {
      b = line.find(',', a);
      parts.emplace_back(std::string_view(line).substr(a, b == std::string::npos ? b : b - a));
    }
    if (parts.size() != cells) throw bad(fmt::format("row {}", r), fmt::format("{} cells, expected {}", parts.size(), cells));
    for (std::size_t c = 0; c < cells; ++c) {
      const char* end = parts[c].data() + parts[c].size();
      const auto res = std::from_chars(parts[c].data(), end, row[c]);
      if (res.ec != std::errc() || res.ptr != end) throw bad(fmt::format("row {}", r), fmt::format("cell {} is not a number", c + 1));
    }
    PlanSample& s = samples.emplace_back();
    s.t = row[0];
    s.q = Eigen::Map<const VecX>(row.data() + 1, N);
    s.qdot = Eigen::Map<const VecX>(row.data() + 1 + N, N);
    s.qddot = Eigen::Map<const VecX>(row.data() + 1 + 2 * N, N);
    s.end_a = Vec2(row[cells - 4], row[cells - 3]);
    s.v_a = Vec2(row[cells - 2], row[cells - 1]);
  }
  if (samples.empty()) throw bad("rows", "none");
  return samples;
}

std::string planSvg(const DockingProblem& problem, const PlanResult& r) {
  if (!r.optimization) throw UsageError("planSvg: the result has no optimised trajectory");
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const Trajectory& traj = r.optimization->trajectory;
  const double T = traj.duration();
  SvgPlot plot(900, 680, /*equal_aspect=*/true);
  plot.setTitle(fmt::format("{}: {} plan, T = {:.3f} s, validation {}", problem.name, toString(r.objective), T,
                            r.validation ? toString(r.validation->status) : "not run"));
  plot.setXLabel("X [m] (reference frame at t = 0, origin at the CoM)");
  plot.setYLabel("Y [m]");
  const Points2 boundary = workspaceBoundary(model);
  BoundingBox box;
  box.add(boundary);
  const std::vector<double> ts = sampleTimes(T);
  Points2 path(2, static_cast<Eigen::Index>(ts.size()));
  for (std::size_t i = 0; i < ts.size(); ++i) path.col(static_cast<Eigen::Index>(i)) = endA(model, traj.position(ts[i]));
  Points2 pts(2, model.n_links + 1);
  std::vector<Points2> snaps;
  const int kSnaps = 6;
  for (int k = 0; k <= kSnaps; ++k) {
    fullChainPoints(model, traj.position(T * k / kSnaps), pts);
    snaps.push_back(pts);
    box.add(pts);
  }
  for (const Obstacle& o : problem.obstacles) {
    if (o.kind == Obstacle::Kind::Circle) {
      box.addCircle(o.circle.center, o.circle.radius);
    } else {
      for (const Vec2& v : o.polygon.vertices) box.add(v);
    }
  }
  box.applyWithLegendRoom(plot);
  plot.polygon(boundary, Style{"#2a8a3e", 1.2, "none", 1.0, "7,4", 0.9}, "symmetric workspace boundary");
  bool first = true;
  for (const Obstacle& o : problem.obstacles) {
    const Style st{"#7f1d1d", 1.2, "#c0392b", 0.35, "", 1.0};
    const std::string legend = first ? "obstacles" : "";
    if (o.kind == Obstacle::Kind::Circle) {
      plot.circle(o.circle.center, o.circle.radius, st, legend);
    } else {
      plot.polygon(toPoints(o.polygon.vertices), st, legend);
    }
    first = false;
  }
  for (std::size_t k = 1; k + 1 < snaps.size(); ++k) {
    plot.polyline(snaps[k], Style{"#7f8c8d", 1.2, "none", 1.0, "", 0.55},
                  k == 1 ? fmt::format("planned structure every {:.2f} s", T / kSnaps) : "");
  }
  const Vec2 a0 = endA(model, r.q_start);
  if (r.resolved_rate && r.resolved_rate->end_a.size() >= 2) {
    const ResolvedRateComparison& c = *r.resolved_rate;
    plot.polyline(toPoints(c.end_a), Style{"#8e44ad", 1.2, "none", 1.0, "5,3", 1.0},
                  c.min_clearance < 0.0 ? fmt::format("resolved-rate (Eq. 43): collides at {:.1f} s", *c.first_unsafe_time)
                                        : fmt::format("resolved-rate (Eq. 43): {} {:.1f} s", toString(c.status), c.time));
  }
  if (r.validation && r.validation->end_a.size() >= 2) {
    plot.polyline(toPoints(r.validation->end_a), Style{"#1f5fa8", 1.0, "none", 1.0, "2,2", 1.0}, "validated end A path (true dynamics)");
  }
  plot.polyline(path, Style{"#e67e22", 2.0, "none", 1.0, "", 1.0}, "planned end A path");
  plot.polyline(snaps.front(), Style{"#333333", 3.0, "none", 1.0, "", 1.0}, "initial posture");
  plot.polyline(snaps.back(), Style{"#1f5fa8", 3.0, "none", 1.0, "", 1.0}, "posture at contact");
  plot.marker(a0, "dot", 8, Style{"#e67e22", 1.5, "#e67e22", 1.0, "", 1.0}, "end A (docking end)");
  plot.marker(Vec2::Zero(), "cross", 8, Style{"#555555", 1.2, "none", 1.0, "", 1.0}, "system CoM");
  plot.marker(problem.target.position, "diamond", 12, Style{"#8e44ad", 2.0, "none", 1.0, "", 1.0}, "target");
  return plot.render();
}

PlanOptions planOptions(const DockingProblem& problem, const PlanRequest& request) {
  const std::vector<std::string>& names = plannerNames();
  if (std::find(names.begin(), names.end(), request.planner) == names.end()) {
    throw UsageError(fmt::format("planner: must be one of {}, got '{}'", fmt::join(names, ", "), request.planner));
  }
  if (request.nodes < 3 || request.nodes > kMaxPlanNodes) {
    throw UsageError(fmt::format("nodes: must be in [3, {}], got {}", kMaxPlanNodes, request.nodes));
  }
  PlanOptions po;
  po.objective = request.objective.value_or(problem.planning.objective);
  po.sampling.planner = request.planner;
  po.sampling.seed = request.seed;
  po.sampling.straight_first = request.straight_first;
  po.collocation.nodes = request.nodes;
  po.validation.simulator = simulatorOptions(problem, request.drive);
  return po;
}

PlanRunInfo planRunInfo(const PlanOptions& options, bool target_overridden) {
  PlanRunInfo info;
  info.planner = options.sampling.planner;
  info.seed = options.sampling.seed;
  info.nodes = options.collocation.nodes;
  info.drive = options.validation.simulator.drive;
  info.target_overridden = target_overridden;
  return info;
}

PlanData planDataOf(const DockingProblem& problem, const std::string& problem_bytes, const PlanResult& r,
                    const PlanRunInfo& info) {
  if (r.status != PlanStatus::Planned || !r.optimization || !r.validation) {
    throw UsageError(fmt::format("only a planned result has plan data (status {})", toString(r.status)));
  }
  PlanData d;
  d.problem_name = problem.name;
  d.problem_sha256 = sha256Hex(problem_bytes);
  d.objective = toString(r.objective);
  d.planner = info.planner;
  d.seed = info.seed;
  d.nodes = info.nodes;
  d.drive = toString(info.drive);
  if (info.target_overridden) d.target_override = problem.target.position;
  d.trajectory = r.optimization->trajectory;
  d.retime_factor = r.retime_factor;
  d.validation = validationJson(r);
  if (r.robust) d.robust = robustJson(*r.robust);
  if (r.robust && r.robust->margins.feedback_speed > 0.0) d.feedback_speed = r.robust->margins.feedback_speed;
  if (r.robust && r.robust->margins.extra_time > 0.0) d.extra_time = r.robust->margins.extra_time;
  d.trace_t = r.validation->t;
  d.trace_end_a = r.validation->end_a;
  d.trace_base_attitude = r.validation->base_attitude;
  return d;
}

std::vector<std::pair<std::string, std::string>> renderPlanDirectory(const DockingProblem& problem,
                                                                     const std::string& problem_bytes,
                                                                     const PlanResult& r, const PlanRunInfo& info) {
  const PlanData data = planDataOf(problem, problem_bytes, r, info);  // checks the status
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back(kPlanJsonFile, planJson(problem, r, info.drive).dump(2) + "\n");
  files.emplace_back(kPlanTrajectoryFile, planTrajectoryCsv(problem, r.optimization->trajectory));
  files.emplace_back(kPlanSvgFile, planSvg(problem, r));
  files.emplace_back(kPlanDataFile, planDataJson(data));
  files.emplace_back(kPlanProblemFile, problem_bytes);
  files.emplace_back(kPlanTrackerLogFile, trackerLogCsv(problem.chain.numLinks() - 1, r.validation->tracker_log));
  return files;
}

OutputSet planDirectoryOutput(const std::filesystem::path& dir) { return OutputSet::directory(dir.string(), kPlanJsonFile); }

void savePlanDirectory(OutputSet& out, const DockingProblem& problem, const std::string& problem_bytes,
                       const PlanResult& r, const PlanRunInfo& info) {
  for (auto& [name, content] : renderPlanDirectory(problem, problem_bytes, r, info)) out.add(name, std::move(content));
  out.commit();
}

void savePlanDirectory(const std::filesystem::path& dir, const DockingProblem& problem, const std::string& problem_bytes,
                       const PlanResult& r, const PlanRunInfo& info) {
  OutputSet out = planDirectoryOutput(dir);
  savePlanDirectory(out, problem, problem_bytes, r, info);
}

PlanDirectory readPlanDirectory(const std::filesystem::path& dir) {
  PlanDirectory p;
  p.data = readPlanData(dir);
  p.problem = readPlanProblem(dir, p.data, &p.problem_bytes);
  return p;
}

}  // namespace symdock
