// `symdock plan PROBLEM [--objective time|impact] [--planner NAME] [--seed S] [--nodes K]
//   [--target X,Y] [--drive kinematic|torque] [--out DIR] [--json]`: the three-stage planner of SPEC §7 (planner/plan.hpp):
// OMPL sampling, Ipopt collocation, validation on the true free-floating dynamics. Prints a
// summary (or one JSON object with --json) and, for a planned result, writes plan.json,
// trajectory.csv, plan.svg, plan_data.json (the knots at full precision and the validation trace,
// versioned: what `symdock export` reads, export_table.hpp) and problem.yaml (the problem file's
// bytes, whose SHA-256 plan_data.json records) into DIR. Exit code 0 only for status "planned".
//
// Output directory: checked before any work; the files are rendered first and then written
// atomically, only when the status is "planned" (a failed plan leaves nothing behind; its JSON is
// on stdout with --json). If a write fails, the files already written (and DIR, if this run
// created it) are removed (OutputSet).
#include "cli_common.hpp"
#include "commands.hpp"
#include "export_table.hpp"
#include "handoff/output_set.hpp"
#include "handoff/svg.hpp"

#include "dynamics/problem_setup.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "planner/plan.hpp"
#include "planner/sampling.hpp"
#include "problems/problem.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace symdock::cli {

namespace {

namespace fs = std::filesystem;

constexpr double kCsvStep = 0.02;  // [s] trajectory.csv resolution (plus t = T)
constexpr int kMaxNodes = 1000;    // --nodes upper bound

struct PlanCliOptions {
  std::string problem;
  std::string objective;  // empty: the problem's planning.objective
  std::string planner = plannerNames().front();
  std::uint64_t seed = 1;
  int nodes = 31;
  std::string target;
  std::string drive = toString(Drive::Kinematic);
  std::string out;
};

Json num(double v) { return std::isfinite(v) ? Json(roundSig(v)) : Json(nullptr); }

Json planJson(const DockingProblem& problem, const PlanResult& r, Drive drive) {
  Json j;
  j["problem"] = problem.name;
  j["status"] = toString(r.status);
  j["message"] = r.message;
  j["objective"] = toString(r.objective);
  const bool converged = r.optimization && r.optimization->status == OptimizationStatus::Converged;
  const OptimizationResult* o = r.optimization ? &*r.optimization : nullptr;
  j["duration"] = converged ? num(o->duration) : Json(nullptr);
  if (converged) {
    j["contact"] = {{"normal_speed", num(o->contact.normal_speed)},
                    {"tangential_speed", num(o->contact.tangential_speed)},
                    {"impulse", num(o->contact.impulse)},
                    {"window", {num(problem.target.capture_speed_min), num(problem.target.capture_speed_max)}},
                    {"planned_window", {num(r.planned_window.x()), num(r.planned_window.y())}},
                    {"window_replans", r.window_replans}};
    j["min_clearance"] = num(o->min_clearance);
  } else {
    j["contact"] = nullptr;
    j["min_clearance"] = nullptr;
  }
  j["lower_bound"] = r.lowerBound() ? num(*r.lowerBound()) : Json(nullptr);
  j["lower_bound_scope"] = r.lowerBoundScope();
  Json stages;
  if (r.sampling) {
    const SamplingResult& s = *r.sampling;
    stages["sampling"] = {{"status", toString(s.status)},
                          {"planner", s.planner},
                          {"time", num(s.time)},
                          {"path_length", num(s.path_length)},
                          {"waypoints", s.path.size()},
                          {"goal_states", s.goal_states}};
  } else {
    stages["sampling"] = nullptr;
  }
  if (r.bound) {
    const DockingTimeBound& b = *r.bound;
    stages["bound"] = {{"status", toString(b.status)},
                       {"value", num(b.value)},
                       {"scope", b.scope},
                       {"time", num(b.time)},
                       {"boxes", b.boxes}};
  } else {
    stages["bound"] = nullptr;
  }
  if (o) {
    stages["optimization"] = {{"status", toString(o->status)},
                              {"iterations", o->iterations},
                              {"time", num(o->time)},
                              {"ipopt_status", o->ipopt_status},
                              {"max_constraint_violation", num(o->max_constraint_violation)},
                              {"retime_factor", converged ? Json(r.retime_factor) : Json(nullptr)},
                              {"retime_replans", r.retime_replans},
                              {"resolved_all_pairs", r.resolved_all_pairs},
                              {"resolved_torque_rows", r.resolved_torque_rows},
                              {"peak_torque", converged ? num(o->peak_torque) : Json(nullptr)},
                              {"max_torque", problem.joints.max_torque ? num(*problem.joints.max_torque) : Json(nullptr)}};
  } else {
    stages["optimization"] = nullptr;
  }
  if (r.validation) {
    const ValidationResult& v = *r.validation;
    stages["validation"] = {{"status", toString(v.status)},
                            {"time", num(v.time)},
                            {"final_error", num(v.final_error)},
                            {"normal_speed", num(v.normal_speed)},
                            {"tangential_speed", num(v.tangential_speed)},
                            {"impulse", num(v.impulse)},
                            {"min_clearance", num(v.min_clearance)},
                            {"frame_rotation_deg", num(v.frame_rotation * kRadToDeg)},
                            {"max_tracking_error", num(v.max_tracking_error)},
                            {"min_sigma", num(v.min_sigma)},
                            {"damped_samples", v.damped_samples}};
  } else {
    stages["validation"] = nullptr;
  }
  j["stages"] = stages;
  if (r.resolved_rate) {
    const ResolvedRateComparison& c = *r.resolved_rate;
    j["resolved_rate"] = {{"status", toString(c.status)},
                          {"time", num(c.time)},
                          {"final_error", num(c.final_error)},
                          {"min_clearance", num(c.min_clearance)},
                          {"first_unsafe_time", c.first_unsafe_time ? num(*c.first_unsafe_time) : Json(nullptr)},
                          {"joint_limit_excursion_deg", num(c.joint_limit_excursion * kRadToDeg)}};
  } else {
    j["resolved_rate"] = nullptr;
  }
  j["drive"] = toString(drive);
  j["total_time"] = num(r.total_time);
  return j;
}

std::vector<double> sampleTimes(double T) {
  std::vector<double> ts;
  for (int k = 0; k * kCsvStep < T - 1e-9; ++k) ts.push_back(k * kCsvStep);
  ts.push_back(T);
  return ts;
}

std::string trajectoryCsv(const DockingProblem& problem, const Trajectory& traj) {
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  SymmetricData data(model);
  const int N = model.N;
  std::string s = "t [s]";
  for (int j = 1; j <= N; ++j) s += fmt::format(",q_{} [rad]", j);
  for (int j = 1; j <= N; ++j) s += fmt::format(",qdot_{} [rad/s]", j);
  for (int j = 1; j <= N; ++j) s += fmt::format(",qddot_{} [rad/s^2]", j);
  s += ",end_a_x [m],end_a_y [m],v_a_x [m/s],v_a_y [m/s]\n";
  VecX q(N), qd(N), qdd(N);
  for (double t : sampleTimes(traj.duration())) {
    traj.evaluate(t, q, qd, qdd);
    computeJacobian(model, data, q);
    const Vec2 v = data.J_v * qd;
    s += fmt::format("{:.10g}", t);
    for (const VecX* x : {&q, &qd, &qdd}) {
      for (int j = 0; j < N; ++j) s += fmt::format(",{:.12g}", (*x)(j));
    }
    s += fmt::format(",{:.12g},{:.12g},{:.12g},{:.12g}\n", data.p_A.x(), data.p_A.y(), v.x(), v.y());
  }
  return s;
}

std::string planSvg(const DockingProblem& problem, const PlanResult& r) {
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

void printHuman(const DockingProblem& problem, const PlanCliOptions& opt, const PlanResult& r,
                const std::optional<fs::path>& out) {
  std::cout << fmt::format("symdock plan: {} ({})\n", problem.name, opt.problem);
  std::cout << fmt::format("  status       {} ({})\n", toString(r.status), r.message);
  std::cout << fmt::format("  objective    {}\n", toString(r.objective));
  if (r.sampling) {
    const SamplingResult& s = *r.sampling;
    std::cout << fmt::format("  sampling     {} {}: {:.1f} ms, path length {:.3f} rad, {} goal states\n", s.planner,
                             toString(s.status), 1e3 * s.time, s.path_length, s.goal_states);
  }
  if (r.bound) {
    std::cout << fmt::format("  bound        {}: T >= {:.4f} s, {} boxes, {:.1f} ms ({})\n", toString(r.bound->status),
                             r.bound->value, r.bound->boxes, 1e3 * r.bound->time, r.bound->scope);
  }
  if (r.optimization) {
    const OptimizationResult& o = *r.optimization;
    std::cout << fmt::format("  optimization {} ({}): {} iterations, {:.3f} s, max violation {:.2e}\n", toString(o.status),
                             o.ipopt_status, o.iterations, o.time, o.max_constraint_violation);
    if (o.status == OptimizationStatus::Converged) {
      std::cout << fmt::format("  plan         T = {:.4f} s, lower bound {}\n", o.duration,
                               r.lowerBound() ? fmt::format("{:.4f} s", *r.lowerBound())
                                              : fmt::format("none ({})", r.lowerBoundScope()));
      std::cout << fmt::format("  retimed      by {:.9f} (T x s, rates / s, accelerations and torques / s^2: the exact peaks "
                               "within the joint limits){}\n",
                               r.retime_factor, r.retime_replans ? ", re-planned once to keep v_n in the planned window" : "");
      std::cout << fmt::format("  contact      v_n = {:.5f} m/s, v_t = {:.5f} m/s, impulse {:.5f} N s, min clearance {:.4f} m\n",
                               o.contact.normal_speed, o.contact.tangential_speed, o.contact.impulse, o.min_clearance);
      std::cout << fmt::format("  window       [{:g}, {:g}] m/s, planned in [{:.5f}, {:.5f}] m/s{}\n",
                               problem.target.capture_speed_min, problem.target.capture_speed_max, r.planned_window.x(),
                               r.planned_window.y(), r.window_replans ? " (re-planned after a flight outside)" : "");
      std::cout << fmt::format("  torque       peak {:.4f} N m{}\n", o.peak_torque,
                               problem.joints.max_torque ? fmt::format(" (limit {:g} N m)", *problem.joints.max_torque)
                                                         : std::string(" (no limit)"));
    }
  }
  if (r.validation) {
    const ValidationResult& v = *r.validation;
    std::cout << fmt::format("  validation   {} at t = {:.3f} s, final error {:.3f} mm, v_n = {:.5f} m/s, impulse {:.5f} N s\n",
                             toString(v.status), v.time, 1e3 * v.final_error, v.normal_speed, v.impulse);
    std::cout << fmt::format("               min clearance {:.4f} m (true chain, certified), frame rotation {:.4f} deg, "
                             "max tracking error {:.3f} mm\n",
                             v.min_clearance, v.frame_rotation * kRadToDeg, 1e3 * v.max_tracking_error);
    std::cout << fmt::format("               min sigma(J_v) {:.4g} m/rad, {} damped feedback samples\n", v.min_sigma,
                             v.damped_samples);
  }
  if (r.resolved_rate) {
    const ResolvedRateComparison& c = *r.resolved_rate;
    std::cout << fmt::format("  comparison   resolved-rate control {} at t = {:.3f} s, final error {:.3f} mm, "
                             "min clearance {:.4f} m{}\n",
                             toString(c.status), c.time, 1e3 * c.final_error, c.min_clearance,
                             c.first_unsafe_time ? fmt::format(" (unsafe from t = {:.2f} s)", *c.first_unsafe_time) : "");
    if (c.joint_limit_excursion > 0.0) {
      std::cout << fmt::format("               its joints went up to {:.2f} deg beyond their limits\n",
                               c.joint_limit_excursion * kRadToDeg);
    }
  }
  std::cout << fmt::format("  total time   {:.3f} s\n", r.total_time);
  if (out) std::cout << fmt::format("  output       {}\n", out->string());
}

/// plan_data.json (export_table.hpp) for a planned result.
std::string planData(const DockingProblem& problem, const std::string& problem_bytes, const PlanCliOptions& opt,
                     const PlanResult& r, const Json& j, Drive drive) {
  PlanData d;
  d.problem_name = problem.name;
  d.problem_sha256 = sha256Hex(problem_bytes);
  d.objective = toString(r.objective);
  d.planner = opt.planner;
  d.seed = opt.seed;
  d.nodes = opt.nodes;
  d.drive = toString(drive);
  if (!opt.target.empty()) d.target_override = problem.target.position;
  d.trajectory = r.optimization->trajectory;
  d.retime_factor = r.retime_factor;
  d.validation = j["stages"]["validation"];
  d.trace_t = r.validation->t;
  d.trace_end_a = r.validation->end_a;
  d.trace_base_attitude = r.validation->base_attitude;
  return planDataJson(d);
}

int runPlan(const PlanCliOptions& opt, bool json) {
  // The options are checked by CLI11 (addPlanCommand): these parse.
  const std::optional<PlanningSpec::Objective> objective =
      opt.objective.empty() ? std::nullopt : parseObjective(opt.objective);
  const Drive drive = parseDrive(opt.drive).value();
  const std::optional<Vec2> target = opt.target.empty() ? std::nullopt : finitePoint(opt.target);

  // The bytes are read once: problem.yaml in DIR and its SHA-256 are exactly what was planned.
  const std::string problem_bytes = readBytes(opt.problem, kExitProblem);
  DockingProblem problem = parseProblem(problem_bytes, opt.problem);
  if (target) problem.target.position = *target;
  std::optional<OutputSet> out;
  if (!opt.out.empty()) out = OutputSet::directory(opt.out, "plan.json");

  PlanOptions po;
  po.objective = objective.value_or(problem.planning.objective);
  po.sampling.planner = opt.planner;
  po.sampling.seed = opt.seed;
  po.collocation.nodes = opt.nodes;
  po.validation.simulator = simulatorOptions(problem, drive);
  po.on_stage = [](int stage, const std::string& line) { progress(fmt::format("[{}/3] {}", stage, line)); };
  const PlanResult r = plan(problem, po);

  const Json j = planJson(problem, r, drive);
  const bool write = out && r.status == PlanStatus::Planned;
  if (write) {
    // Render everything first, then write each file atomically.
    out->add("plan.json", j.dump(2) + "\n");
    out->add("trajectory.csv", trajectoryCsv(problem, r.optimization->trajectory));
    out->add("plan.svg", planSvg(problem, r));
    out->add(kPlanDataFile, planData(problem, problem_bytes, opt, r, j, drive));
    out->add(kPlanProblemFile, problem_bytes);
    out->commit();
  }
  if (json) {
    std::cout << j.dump(2) << '\n';
  } else {
    printHuman(problem, opt, r, write ? std::optional<fs::path>(out->dir()) : std::nullopt);
  }
  if (r.status != PlanStatus::Planned) {
    std::cerr << oneLine(fmt::format("symdock: plan: {}: {}", toString(r.status), r.message)) << '\n';
  }
  return planExitCode(r.status);
}

}  // namespace

void addPlanCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<PlanCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "plan", "Plan a collision-free time- or impact-minimal docking trajectory and validate it on the true dynamics");
  sub->add_option("problem", opt->problem, "Problem file (YAML)")->required();
  sub->add_option("--objective", opt->objective, "time or impact (default: the problem's planning.objective)")
      ->check(oneOf({toString(PlanningSpec::Objective::Time), toString(PlanningSpec::Objective::Impact)}));
  sub->add_option("--planner", opt->planner, "Sampling planner: RRTConnect (default), RRT, RRTstar, BITstar, PRM, PRMstar")
      ->check(oneOf(plannerNames()));
  sub->add_option("--seed", opt->seed, "Seed of the sampling stage (default 1)")->transform(decimalUnsigned());
  sub->add_option("--nodes", opt->nodes, fmt::format("Collocation nodes K in [3, {}] (default 31)", kMaxNodes))
      ->transform(decimalUnsigned())
      ->check(CLI::Range(3, kMaxNodes));
  sub->add_option("--target", opt->target, "X,Y: override the target position [m] (reference frame at t = 0)")
      ->check(pointXY());
  sub->add_option("--drive", opt->drive,
                  "Validation and comparison drive: kinematic (default: joints follow the commanded rates) or torque "
                  "(joint servos, limited by joints.max_torque)")
      ->check(oneOf(driveNames()));
  sub->add_option("--out", opt->out, "Write plan.json, trajectory.csv, plan.svg, plan_data.json and problem.yaml into this directory");
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runPlan(*opt, command.json); };
}

}  // namespace symdock::cli
