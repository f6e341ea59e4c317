// `symdock plan PROBLEM [--objective time|impact] [--planner NAME] [--no-straight-first] [--seed S] [--nodes K]
//   [--target X,Y] [--capture-speed MIN,MAX] [--drive kinematic|torque] [--max-seconds S] [--out DIR] [--json]`: the three-stage planner
// (planner/plan.hpp): OMPL sampling, Ipopt collocation, validation on the true free-floating
// dynamics. Prints a summary (or planJson(), handoff/plan_directory.hpp, with --json) and, for a
// planned result, writes the plan directory into DIR (savePlanDirectory: plan.json,
// trajectory.csv, plan.svg, plan_data.json, problem.yaml). Exit code 0 only for status "planned".
//
// Output directory: checked before any work; the files are rendered first and then written
// atomically, only when the status is "planned" (a failed plan leaves nothing behind; its JSON is
// on stdout with --json). If a write fails, the files already written (and DIR, if this run
// created it) are removed (OutputSet).
// --max-seconds: PlanOptions::max_seconds, the budget of the whole pipeline; when it ends before the
// outcome is known the command exits kExitBudget (BudgetError) and writes nothing. Ctrl-C (SIGINT,
// SIGTERM) sets PlanOptions::stop: the running stage ends at its next check, exit kExitInterrupted
// (InterruptedError), nothing written.
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/checksum.hpp"
#include "handoff/output_set.hpp"
#include "handoff/plan_directory.hpp"
#include "campaign/robust.hpp"
#include "campaign/runner.hpp"

#include "dynamics/problem_setup.hpp"
#include "dynamics/simulation.hpp"
#include "planner/plan.hpp"
#include "planner/sampling.hpp"
#include "problems/problem.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

namespace symdock::cli {

namespace {

namespace fs = std::filesystem;


struct PlanCliOptions {
  std::string problem;
  std::string objective;  // empty: the problem's planning.objective
  std::string planner = plannerNames().front();
  std::uint64_t seed = 1;
  int nodes = 31;
  bool no_straight_first = false;
  std::string target;
  std::string capture_speed;  // "MIN,MAX" [mm/s]; empty: the problem's target.capture_speed
  std::string drive = toString(Drive::Kinematic);
  std::optional<double> max_seconds;
  std::string out;
  // The robust plan (campaign/robust.hpp): --robust P, or the problem's planning.robust.
  std::optional<double> robust;
  std::optional<double> confidence;
  std::string dispersions;
  std::optional<std::uint64_t> robust_seed;
  int jobs = 1;
};

void printRobust(const RobustCertificate& c) {
  std::cout << fmt::format("  robust       {}: docked {} of {} dispersed runs [{}, {}) of seed {}, Wilson {:g} % lower end "
                           "{:.5f} (required {:g})\n",
                           c.certified ? "certified" : "NOT certified", c.docked_runs, c.runs, c.first_run,
                           c.first_run + c.runs, c.seed, 100.0 * c.confidence, c.wilson_low, c.docked);
  std::cout << fmt::format("               T = {:.4f} s against the nominal {:.4f} s (+{:.2f} %); margins: speed {:.4f} / "
                           "{:.4f} mm/s (below / above), clearance {:.4f} mm{}{}; {} round(s), {} sizing runs, {:.2f} s\n",
                           c.duration, c.nominal_duration, c.costPercent(), 1e3 * c.margins.speed_lo,
                           1e3 * c.margins.speed_hi, 1e3 * c.margins.clearance,
                           c.margins.feedback_speed > 0.0
                               ? fmt::format(", feedback speed after T {:.4f} mm/s", 1e3 * c.margins.feedback_speed)
                               : std::string(),
                           c.margins.extra_time > 0.0 ? fmt::format(", feedback time after T {:.2f} s", c.margins.extra_time)
                                                      : std::string(),
                           c.rounds.size(), c.sizing_runs, c.time);
  std::cout << fmt::format("               dispersions SHA-256 {}\n", c.dispersions_sha256);
}

/// The robust planner's options of `plan` (campaign/robust.hpp robustOptionsOf): --robust P with
/// --confidence, --dispersions, --robust-seed, --jobs, or the problem's planning.robust.
std::optional<RobustOptions> robustOptionsOf(const DockingProblem& problem, const PlanCliOptions& opt) {
  RobustRequest request;
  request.docked = opt.robust;
  request.confidence = opt.confidence;
  if (!opt.dispersions.empty()) request.dispersions = loadDispersions(opt.dispersions);
  request.seed = opt.robust_seed;
  request.jobs = opt.jobs;
  return symdock::robustOptionsOf(problem, request);
}

void printHuman(const DockingProblem& problem, const PlanCliOptions& opt, const PlanResult& r,
                const std::optional<fs::path>& out) {
  std::cout << fmt::format("symdock plan: {} ({})\n", problem.name, opt.problem);
  std::cout << fmt::format("  status       {} ({})\n", toString(r.status), r.message);
  std::cout << fmt::format("  objective    {}\n", toString(r.objective));
  if (r.sampling) {
    const SamplingResult& s = *r.sampling;
    std::cout << fmt::format("  sampling     {} {}: {:.1f} ms, path length {:.3f} rad, {} goal states\n",
                             s.path_source == SamplingResult::PathSource::StraightFirst ? "straight motion" : s.planner,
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
                               r.planned_window.y(),
                               r.window_replans ? fmt::format(" ({} re-plan(s) after a flight outside)", r.window_replans)
                                                : std::string());
      std::cout << fmt::format("  torque       peak {:.4f} N m{}\n", o.peak_torque,
                               problem.joints.max_torque ? fmt::format(" (limit {:g} N m)", *problem.joints.max_torque)
                                                         : std::string(" (no limit)"));
    }
  }
  if (r.validation) {
    const ValidationResult& v = *r.validation;
    std::cout << fmt::format("  validation   {} at t = {:.3f} s, final error {:.3f} mm, v_n = {:.5f} m/s, impulse {:.5f} N s\n",
                             toString(v.status), v.time, 1e3 * v.final_error, v.normal_speed, v.impulse);
    std::cout << fmt::format("               min clearance {:.4f} m (true chain), frame rotation {:.4f} deg, "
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
    if (!c.within_accel_limit) {
      std::cout << fmt::format("               its rate steps ask for up to {:.3g} rad/s^2 (max_accel {:g}): it breaks the "
                               "limit the plan honours\n",
                               c.peak_rate_change, problem.joints.max_accel);
    }
  }
  if (r.resolved_rate_limited) {
    const ResolvedRateComparison& c = *r.resolved_rate_limited;
    std::cout << fmt::format("  limited      resolved-rate control within max_rate and max_accel {} at t = {:.3f} s, final "
                             "error {:.3f} mm, min clearance {:.4f} m\n",
                             toString(c.status), c.time, 1e3 * c.final_error, c.min_clearance);
  }
  if (r.robust) printRobust(*r.robust);
  std::cout << fmt::format("  total time   {:.3f} s\n", r.total_time);
  if (out) std::cout << fmt::format("  output       {}\n", out->string());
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
  if (!opt.capture_speed.empty()) {
    const Vec2 w = finitePoint(opt.capture_speed).value();
    if (!(w.x() >= 0.0 && w.x() < w.y())) {
      throw UsageError(fmt::format("--capture-speed: need 0 <= MIN < MAX [mm/s], got {:g},{:g}", w.x(), w.y()));
    }
    if (!opt.out.empty()) {
      throw UsageError("--capture-speed cannot be combined with --out (the directory's problem.yaml would not carry the window)");
    }
    problem.target.capture_speed_min = 1e-3 * w.x();
    problem.target.capture_speed_max = 1e-3 * w.y();
  }
  std::optional<OutputSet> out;
  if (!opt.out.empty()) out = planDirectoryOutput(opt.out);

  PlanOptions po = planOptions(problem, PlanRequest{objective, opt.planner, opt.seed, opt.nodes, drive, !opt.no_straight_first});
  po.on_stage = [](int stage, const std::string& line) { progress(fmt::format("[{}/3] {}", stage, line)); };
  if (opt.max_seconds) po.max_seconds = *opt.max_seconds;
  const std::optional<RobustOptions> robust = robustOptionsOf(problem, opt);
  const InterruptOnSignal interrupt;  // Ctrl-C: InterruptedError from the running stage (exit 15)
  po.stop = interrupt.flag();
  PlanResult r;
  try {
    r = robust ? planRobust(problem, po, *robust) : plan(problem, po);
  } catch (const BudgetError& e) {
    throw BudgetError(std::string("--max-seconds: ") + e.what());
  }

  const Json j = planJson(problem, r, drive);
  const bool write = out && r.status == PlanStatus::Planned;
  if (write) savePlanDirectory(*out, problem, problem_bytes, r, planRunInfo(po, target.has_value()));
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
  sub->add_flag("--no-straight-first", opt->no_straight_first,
                "Run the sampling planner even where the straight joint motion to a goal configuration is certified "
                "(by default that motion is the path and no planner runs)");
  sub->add_option("--seed", opt->seed, "Seed of the sampling stage (default 1)")->transform(decimalUnsigned());
  sub->add_option("--nodes", opt->nodes, fmt::format("Collocation nodes K in [3, {}] (default 31)", kMaxPlanNodes))
      ->transform(decimalUnsigned())
      ->check(CLI::Range(3, kMaxPlanNodes));
  sub->add_option("--target", opt->target, "X,Y: override the target position [m] (reference frame at t = 0)")
      ->check(pointXY());
  sub->add_option("--capture-speed", opt->capture_speed,
                  "MIN,MAX: override the capture window target.capture_speed [mm/s] (not with --out)")
      ->check(pointXY());
  sub->add_option("--drive", opt->drive,
                  "Validation and comparison drive: kinematic (default: joints follow the commanded rates) or torque "
                  "(joint servos, limited by joints.max_torque)")
      ->check(oneOf(driveNames()));
  sub->add_option("--max-seconds", opt->max_seconds,
                  "Wall-clock budget of the whole pipeline [s]: when it ends before the outcome is known, exit 17 and "
                  "write nothing (default: none; the stages keep their own limits)")
      ->check(positiveFinite());
  sub->add_option("--out", opt->out, "Write plan.json, trajectory.csv, plan.svg, plan_data.json, problem.yaml and tracker_log.csv into this directory");
  sub->add_option("--robust", opt->robust,
                  "P: plan the fastest (gentlest) docking whose docked rate under the dispersions is proven >= P by a "
                  "campaign of the onboard tracker (default: the problem's planning.robust; P in [0.5, 0.9999]); exit 18 "
                  "when it cannot be certified")
      ->check(CLI::Range(0.5, 0.9999));
  sub->add_option("--confidence", opt->confidence, "With --robust: confidence of the Wilson interval (default 0.95)")
      ->check(CLI::Range(0.5, 0.9999));
  sub->add_option("--dispersions", opt->dispersions,
                  "With --robust: dispersion file (YAML, docs/file-formats.md; default: the problem's, or the defaults)");
  sub->add_option("--robust-seed", opt->robust_seed, "With --robust: seed of the certificate's draws (default 1)")
      ->transform(decimalUnsigned());
  sub->add_option("--jobs", opt->jobs, fmt::format("With --robust: threads of its campaigns in [1, {}] (default 1)", kMaxCampaignJobs))
      ->transform(decimalUnsigned())
      ->check(CLI::Range(1, kMaxCampaignJobs));
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runPlan(*opt, command.json); };
}

}  // namespace symdock::cli
