// `symdock simulate PROBLEM [--controller symmetric|semisymmetric|conventional|open-loop]
//   [--drive kinematic|torque] [--joint-rates R1,R2,..] [--duration S] [--out DIR] [--json]`:
// flies the resolved-rate docking controller of SPEC §6 (paper Eq. 43) on the true asymmetric
// free-floating chain (SPEC §5), or replays constant joint rates open loop; prints a summary and
// optionally writes summary.json, trace.csv, trace.svg and speed.svg (paper Fig. 6) into DIR.
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/output_set.hpp"
#include "handoff/svg.hpp"

#include "dynamics/controllers.hpp"
#include "dynamics/problem_setup.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "problems/problem.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace symdock::cli {

namespace {

namespace fs = std::filesystem;

constexpr double kProgressInterval = 10.0;  // [s] of simulated time between progress lines

constexpr const char* kOpenLoop = "open-loop";  // --controller: no controller, constant joint rates

struct SimulateOptions {
  std::string problem;
  std::string controller = toString(ControllerKind::Symmetric);
  std::string drive = toString(Drive::Kinematic);
  std::string joint_rates;
  std::optional<double> duration;
  std::string out;
};

/// "R1,R2,..." with exactly `count` finite numbers [rad/s].
VecX parseRates(const std::string& text, int count) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) parts.push_back(item);
  if (!text.empty() && text.back() == ',') parts.emplace_back();
  if (static_cast<int>(parts.size()) != count) {
    throw UsageError(fmt::format("--joint-rates: expected {} comma-separated rates (one per joint), got {} in '{}'",
                                           count, parts.size(), text));
  }
  VecX r(count);
  for (int i = 0; i < count; ++i) {
    const auto v = finiteNumber(parts[static_cast<std::size_t>(i)]);
    if (!v) throw UsageError(fmt::format("--joint-rates: expected finite numbers, got '{}'", text));
    r(i) = *v;
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Output files

std::string traceCsv(const DockingResult& r) {
  const DockingTrace& tr = r.trace;
  const Eigen::Index nj = tr.theta.front().size();
  std::string s = "t [s]";
  for (Eigen::Index j = 1; j <= nj; ++j) s += fmt::format(",theta_{} [rad]", j);
  s += ",psi_1 [rad],end_a_x [m],end_a_y [m],end_b_x [m],end_b_y [m],v_a_x [m/s],v_a_y [m/s]";
  for (Eigen::Index j = 1; j <= nj; ++j) s += fmt::format(",cmd_{} [rad/s]", j);
  s += ",L [kg m^2/s],p_x [kg m/s],p_y [kg m/s],T [J],W [J],target_x [m],target_y [m]\n";
  for (std::size_t i = 0; i < tr.size(); ++i) {
    s += fmt::format("{:.10g}", tr.t[i]);
    for (Eigen::Index j = 0; j < nj; ++j) s += fmt::format(",{:.12g}", tr.theta[i](j));
    s += fmt::format(",{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g}", tr.psi[i](0), tr.end_a[i].x(),
                     tr.end_a[i].y(), tr.end_b[i].x(), tr.end_b[i].y(), tr.v_a[i].x(), tr.v_a[i].y());
    for (Eigen::Index j = 0; j < nj; ++j) s += fmt::format(",{:.12g}", tr.command[i](j));
    s += fmt::format(",{:.6e},{:.6e},{:.6e},{:.12g},{:.12g},{:.12g},{:.12g}\n", tr.L[i], tr.p[i].x(), tr.p[i].y(), tr.T[i],
                     tr.W[i], tr.target[i].x(), tr.target[i].y());
  }
  return s;
}

std::string traceSvg(const DockingProblem& problem, const std::string& label, const DockingResult& r) {
  const DockingTrace& tr = r.trace;
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  SvgPlot plot(900, 640, /*equal_aspect=*/true);
  plot.setTitle(fmt::format("{}: {} ({} drive), {} at t = {:.2f} s", problem.name, label, toString(r.drive),
                            toString(r.status), r.time));
  plot.setXLabel("X [m] (inertial, reference frame at t = 0)");
  plot.setYLabel("Y [m]");
  // The docking ellipse of the symmetric model (SPEC §3) in the reference frame measured at t = 0.
  const Mat2 R0 = rotation(tr.frame_angle.front());
  Points2 ellipse = ellipsePolygon(innerEllipse(model), 360);
  for (Eigen::Index i = 0; i < ellipse.cols(); ++i) ellipse.col(i) = R0 * ellipse.col(i);
  // Data range with head room above for the legend.
  BoundingBox box;
  box.add(ellipse);
  for (std::size_t i = 0; i < tr.size(); ++i) {
    box.add(tr.points[i]);
    box.add(tr.target[i]);
  }
  box.applyWithLegendRoom(plot);
  plot.polygon(ellipse, Style{"#2a8a3e", 1.2, "none", 1.0, "7,4", 0.9}, "docking ellipse at t = 0 (Eq. 40 corr.)");
  // Snapshots every few seconds (at most ~8).
  const double t_end = tr.t.back();
  const double every = std::max(1.0, std::ceil(t_end / 8.0));
  bool first = true;
  double next = every;
  for (std::size_t i = 1; i + 1 < tr.size(); ++i) {
    if (tr.t[i] + 1e-9 < next) continue;
    plot.polyline(tr.points[i], Style{"#7f8c8d", 1.2, "none", 1.0, "", 0.55},
                  first ? fmt::format("structure every {:g} s", every) : "");
    first = false;
    next += every;
  }
  plot.polyline(toPoints(tr.end_b), Style{"#95a5a6", 1.0, "none", 1.0, "3,3", 1.0}, "end B path");
  plot.polyline(toPoints(tr.end_a), Style{"#e67e22", 2.0, "none", 1.0, "", 1.0}, "end A path");
  plot.polyline(tr.points.front(), Style{"#333333", 3.0, "none", 1.0, "", 1.0}, "initial posture");
  plot.polyline(tr.points.back(), Style{"#1f5fa8", 3.0, "none", 1.0, "", 1.0}, "final posture");
  for (const Points2* P : {&tr.points.front(), &tr.points.back()}) {
    for (Eigen::Index i = 1; i + 1 < P->cols(); ++i) plot.marker(P->col(i), "dot", 5, Style{"#333333", 1.0, "white", 1.0, "", 1.0});
  }
  plot.marker(tr.end_a.front(), "dot", 8, Style{"#e67e22", 1.5, "#e67e22", 1.0, "", 1.0}, "end A (docking end)");
  plot.marker(Vec2::Zero(), "cross", 8, Style{"#555555", 1.2, "none", 1.0, "", 1.0}, "system CoM");
  const bool moving = (tr.target.back() - tr.target.front()).norm() > 1e-12;
  if (moving) plot.polyline(toPoints(tr.target), Style{"#8e44ad", 1.2, "none", 1.0, "5,3", 1.0}, "target path");
  plot.marker(tr.target.back(), "diamond", 12, Style{"#8e44ad", 2.0, "none", 1.0, "", 1.0}, "target");
  return plot.render();
}

std::string speedSvg(const DockingProblem& problem, const std::string& label, const DockingResult& r) {
  const DockingTrace& tr = r.trace;
  const double Ve = problem.control.speed;
  SvgPlot plot(900, 440, /*equal_aspect=*/false);
  plot.setTitle(fmt::format("{}: end A speed, {} ({} drive)", problem.name, label, toString(r.drive)));
  plot.setXLabel("t [s]");
  plot.setYLabel("speed [m/s]");
  Points2 inst(2, static_cast<Eigen::Index>(tr.size()));
  double vmax = Ve;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    inst.col(static_cast<Eigen::Index>(i)) = Vec2(tr.t[i], tr.v_a[i].norm());
    vmax = std::max(vmax, tr.v_a[i].norm());
  }
  plot.setRange(0.0, std::max(tr.t.back(), 1e-3), 0.0, 1.5 * vmax);  // head room for the legend
  Points2 ve(2, 2);
  ve << 0.0, std::max(tr.t.back(), 1e-3), Ve, Ve;
  plot.polyline(ve, Style{"#2a8a3e", 1.5, "none", 1.0, "7,4", 1.0}, "expected speed V_e");
  plot.polyline(inst, Style{"#95a5a6", 1.2, "none", 1.0, "", 1.0}, "instantaneous |v_A|");
  // Sampled (measured) speed |P_A(k+1) - P_A(k)| / dT at the middle of each held step (paper Fig. 6b).
  const auto& log = r.sample_log;
  if (log.size() >= 2) {
    Points2 sampled(2, static_cast<Eigen::Index>(log.size() - 1));
    Eigen::Index m = 0;
    for (std::size_t k = 0; k + 1 < log.size(); ++k) {
      if (log[k].hold <= 0.0) continue;
      sampled.col(m++) = Vec2(log[k].t + 0.5 * log[k].hold, (log[k + 1].end_a - log[k].end_a).norm() / log[k].hold);
    }
    sampled.conservativeResize(2, m);
    if (m > 0) {
      plot.polyline(sampled, Style{"#e67e22", 2.0, "none", 1.0, "", 1.0}, "sampled speed |dP_A| / dT");
      for (Eigen::Index i = 0; i < m; ++i) plot.marker(sampled.col(i), "dot", 5, Style{"#e67e22", 1.0, "#e67e22", 1.0, "", 1.0});
    }
  }
  return plot.render();
}

// ---------------------------------------------------------------------------------------------

Json summaryJson(const DockingProblem& problem, const std::string& label, const DockingResult& r, const Vec2& target_now,
                 const SymmetricModel& model) {
  Json j;
  j["problem"] = problem.name;
  j["status"] = toString(r.status);
  j["controller"] = label;
  j["drive"] = toString(r.drive);
  j["time"] = roundSig(r.time);
  j["final_error"] = roundSig(r.final_error);
  j["samples"] = r.samples;
  if (r.speed_ratio.count > 0) {
    j["speed_ratio"] = {{"mean", roundSig(r.speed_ratio.mean)},
                        {"min", roundSig(r.speed_ratio.min)},
                        {"max", roundSig(r.speed_ratio.max)},
                        {"count", r.speed_ratio.count}};
  } else {
    j["speed_ratio"] = {{"mean", nullptr}, {"min", nullptr}, {"max", nullptr}, {"count", 0}};
  }
  j["frame_rotation_deg"] = roundSig(r.frame_rotation * kRadToDeg);
  j["initial_end_a"] = pointJson(r.initial_end_a);
  j["final_end_a"] = pointJson(r.final_end_a);
  j["final_joints_deg"] = vecJson(r.final_joints, kRadToDeg);
  j["final_base_attitude"] = roundSig(r.final_base_attitude);
  j["max_angular_momentum"] = roundSig(r.max_angular_momentum);
  j["max_linear_momentum"] = roundSig(r.max_linear_momentum);
  j["energy_error"] = r.energy_error ? Json(roundSig(*r.energy_error)) : Json(nullptr);
  j["target"] = {{"position", pointJson(problem.target.position)},
                 {"velocity", pointJson(problem.target.velocity)},
                 {"final_position", pointJson(target_now)},
                 {"D", roundSig(dockingMeasure(model, problem.target.position))},
                 {"inside_workspace", insideWorkspace(model, problem.target.position)}};
  j["rate_limited_samples"] = r.rate_limited_samples;
  j["joint_limit_excursion_deg"] = roundSig(jointLimitExcursion(problem, r.trace.theta) * kRadToDeg);
  if (r.controller) {
    j["min_sigma"] = roundSig(r.min_sigma);
    j["singular_threshold"] = roundSig(r.singular_threshold);
  } else {
    j["min_sigma"] = nullptr;
    j["singular_threshold"] = nullptr;
  }
  j["message"] = r.message;
  return j;
}

void printHuman(const DockingProblem& problem, const SimulateOptions& opt, const std::string& label, const DockingResult& r,
                const Json& j, const std::optional<fs::path>& out) {
  std::cout << fmt::format("symdock simulate: {} ({})\n", problem.name, opt.problem);
  std::cout << fmt::format("  controller   {}, {} drive, dT = {:g} s, V_e = {:g} m/s, tolerance {:g} m\n", label,
                           toString(r.drive), problem.control.sampling_time,
                           problem.control.speed, problem.control.capture_tolerance);
  std::cout << fmt::format("  target       ({:.4f}, {:.4f}) m, velocity ({:g}, {:g}) m/s, D = {:.4f}\n",
                           problem.target.position.x(), problem.target.position.y(), problem.target.velocity.x(),
                           problem.target.velocity.y(), j["target"]["D"].get<double>());
  std::cout << fmt::format("  status       {} at t = {:.3f} s after {} samples, final error {:.3f} mm\n", toString(r.status),
                           r.time, r.samples, 1e3 * r.final_error);
  std::cout << fmt::format("  end A        ({:.4f}, {:.4f}) m -> ({:.4f}, {:.4f}) m\n", r.initial_end_a.x(), r.initial_end_a.y(),
                           r.final_end_a.x(), r.final_end_a.y());
  if (r.speed_ratio.count > 0) {
    std::cout << fmt::format("  speed ratio  mean {:.4f}, min {:.4f}, max {:.4f} over {} full-speed samples\n",
                             r.speed_ratio.mean, r.speed_ratio.min, r.speed_ratio.max, r.speed_ratio.count);
  }
  std::cout << fmt::format("  frame        max rotation {:.4f} deg, base attitude change {:.5f} rad\n",
                           r.frame_rotation * kRadToDeg, r.final_base_attitude);
  std::vector<std::string> joints;
  for (Eigen::Index i = 0; i < r.final_joints.size(); ++i) joints.push_back(fmt::format("{:.2f}", r.final_joints(i) * kRadToDeg));
  std::cout << fmt::format("  joints       final [{}] deg, beyond the limits by up to {:.2f} deg\n", fmt::join(joints, ", "),
                           j["joint_limit_excursion_deg"].get<double>());
  std::cout << fmt::format("  momentum     max |L| = {:.3e} kg m^2/s, max |p| = {:.3e} kg m/s\n", r.max_angular_momentum,
                           r.max_linear_momentum);
  if (r.energy_error) std::cout << fmt::format("  energy       max |T - T0 - W| = {:.3e} J\n", *r.energy_error);
  if (r.controller) {
    std::cout << fmt::format("  guard        min sigma = {:.4g} m/rad (threshold {:.3g}), rate-limited samples {}\n",
                             r.min_sigma, r.singular_threshold, r.rate_limited_samples);
  }
  if (out) std::cout << fmt::format("  output       {}\n", out->string());
}

int runSimulate(const SimulateOptions& opt, bool json) {
  // CLI11 checked the spellings and numbers (addSimulateCommand); the combinations, then the
  // problem, then what depends on it.
  const std::optional<ControllerKind> kind = parseControllerKind(opt.controller);
  const bool open_loop = !kind;  // opt.controller == kOpenLoop
  const Drive drive = parseDrive(opt.drive).value();
  const std::optional<double>& duration = opt.duration;
  if (open_loop && opt.joint_rates.empty()) throw UsageError("--controller open-loop needs --joint-rates R1,R2,..");
  if (open_loop && !duration) throw UsageError("--controller open-loop needs --duration S");
  if (!open_loop && !opt.joint_rates.empty()) throw UsageError("--joint-rates is only for --controller open-loop");

  const DockingProblem problem = loadProblem(opt.problem);
  // The same cap as control.time_limit (problem.hpp, plausible::maxSamples): no run of hours.
  const double max_samples = plausible::maxSamples(problem.chain.numLinks());
  if (duration && *duration > max_samples * problem.control.sampling_time) {
    throw UsageError(fmt::format("--duration: must be <= {:g} samples of control.sampling_time = {:g} s, got '{:g}'",
                                           max_samples, max_samples * problem.control.sampling_time,
                                           *duration));
  }
  const int n = problem.chain.numLinks();
  VecX rates;
  if (open_loop) rates = parseRates(opt.joint_rates, n - 1);
  std::optional<OutputSet> out;
  if (!opt.out.empty()) out = OutputSet::directory(opt.out, "summary.json");

  const SimulatorOptions sim_options = simulatorOptions(problem, drive);
  const std::string label = open_loop ? kOpenLoop : toString(*kind);
  DockingResult result;
  if (open_loop) {
    OpenLoopTask task;
    task.initial_joints = problem.initial.joints;
    task.initial_frame_angle = problem.initial.base_attitude;
    task.rates = rates;
    task.duration = *duration;
    task.output_interval = problem.control.sampling_time / 8.0;
    task.target_position = problem.target.position;
    task.target_velocity = problem.target.velocity;
    result = simulateOpenLoop(problem.chain, task, sim_options);
  } else {
    DockingTask task = dockingTask(problem);
    task.time_limit = duration.value_or(problem.control.time_limit);
    task.trace_substeps = 8;
    double next_progress = kProgressInterval;
    task.on_sample = [&next_progress](double t, double error) {
      if (t + 1e-9 < next_progress) return;
      progress(fmt::format("symdock simulate: t = {:.1f} s, |dP| = {:.4f} m", t, error));
      while (next_progress <= t + 1e-9) next_progress += kProgressInterval;
    };
    ControllerOptions co;
    co.kind = kind.value();
    result = simulateDocking(problem.chain, co, task, sim_options);
  }
  if (result.status == DockingStatus::SolverFailure) {
    throw SolverError(oneLine(fmt::format("integrator failed at t = {:.4f} s: {}", result.time, result.message)));
  }

  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const Vec2 target_now = problem.target.position + problem.target.velocity * result.time;
  Json j = summaryJson(problem, label, result, target_now, model);
  if (out) {
    // Render everything first, then create DIR and write each file atomically.
    out->add("summary.json", j.dump(2) + "\n");
    out->add("trace.csv", traceCsv(result));
    out->add("trace.svg", traceSvg(problem, label, result));
    out->add("speed.svg", speedSvg(problem, label, result));
    out->commit();
  }
  if (json) {
    std::cout << j.dump(2) << '\n';
  } else {
    printHuman(problem, opt, label, result, j, out ? std::optional<fs::path>(out->dir()) : std::nullopt);
  }
  switch (result.status) {
    case DockingStatus::Captured:
    case DockingStatus::Completed:
      return kExitSuccess;
    case DockingStatus::Singular:
      std::cerr << oneLine(fmt::format("symdock: simulate: stopped at t = {:.3f} s: {}", result.time, result.message)) << '\n';
      return kExitSingular;
    case DockingStatus::Timeout:
      std::cerr << oneLine(fmt::format("symdock: simulate: no capture within {:.3f} s (final error {:.4f} m)", result.time,
                                       result.final_error))
                << '\n';
      return kExitTimeout;
    case DockingStatus::SolverFailure:
      break;
  }
  return kExitSolver;
}

}  // namespace

void addSimulateCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Fly the docking controller (Eq. 43) or an open-loop joint-rate replay on the true free-floating chain");
  sub->add_option("problem", opt->problem, "Problem file (YAML)")->required();
  sub->add_option("--controller", opt->controller, "symmetric (default), semisymmetric, conventional or open-loop")
      ->check(oneOf({toString(ControllerKind::Symmetric), toString(ControllerKind::Semisymmetric),
                     toString(ControllerKind::Conventional), kOpenLoop}));
  sub->add_option("--drive", opt->drive, "kinematic (default: joints follow the commanded rates) or torque (joint servos)")
      ->check(oneOf(driveNames()));
  sub->add_option("--joint-rates", opt->joint_rates, "Open loop: n-1 comma-separated constant joint rates [rad/s]");
  sub->add_option("--duration", opt->duration,
                  "Simulated time [s]: required for open-loop; overrides control.time_limit for closed loop")
      ->check(positiveFinite());
  sub->add_option("--out", opt->out, "Write summary.json, trace.csv, trace.svg and speed.svg into this directory");
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runSimulate(*opt, command.json); };
}

}  // namespace symdock::cli
