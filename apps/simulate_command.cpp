// `symdock simulate PROBLEM [--controller symmetric|semisymmetric|conventional|open-loop]
//   [--drive kinematic|torque] [--joint-rates R1,R2,..] [--duration S] [--max-seconds S] [--out DIR] [--json]`:
// flies the resolved-rate docking controller (paper Eq. 43, docs/physics.md §8) on the true
// asymmetric free-floating chain, or replays constant joint rates open loop; prints a summary (or
// simulateJson(), handoff/simulate_report.hpp, with --json) and optionally writes summary.json,
// trace.csv, trace.svg and speed.svg (paper Fig. 6) into DIR (saveSimulateDirectory).
// --max-seconds: the command's wall-clock budget (problems/deadline.hpp), checked at every sample
// (every output open loop); when it ends first the command exits kExitBudget and writes nothing.
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/output_set.hpp"
#include "handoff/simulate_report.hpp"

#include "dynamics/controllers.hpp"
#include "dynamics/problem_setup.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "problems/deadline.hpp"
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

constexpr const char* kOpenLoop = kOpenLoopController;  // --controller: no controller, constant joint rates

struct SimulateOptions {
  std::string problem;
  std::string controller = toString(ControllerKind::Symmetric);
  std::string drive = toString(Drive::Kinematic);
  std::string joint_rates;
  std::optional<double> duration;
  std::optional<double> max_seconds;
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
  // Ctrl-C (SIGINT, SIGTERM) sets the deadline's stop flag: the flight ends at its next sample with
  // InterruptedError (exit kExitInterrupted), nothing written.
  const InterruptOnSignal interrupt;
  const Deadline deadline = opt.max_seconds ? Deadline(*opt.max_seconds, interrupt.flag()) : Deadline(interrupt.flag());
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
  if (duration) checkFlightDuration(problem, *duration);  // the cap of control.time_limit: no run of hours
  const int n = problem.chain.numLinks();
  VecX rates;
  if (open_loop) rates = parseRates(opt.joint_rates, n - 1);
  std::optional<OutputSet> out;
  if (!opt.out.empty()) out = simulateDirectoryOutput(opt.out);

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
    double next_progress = kProgressInterval;
    task.on_output = [&deadline, &next_progress](double t) {
      if (deadline.expired()) throwExpired(deadline, "the open-loop replay", t);
      if (t + 1e-9 < next_progress) return;
      progress(fmt::format("symdock simulate: t = {:.1f} s", t));
      while (next_progress <= t + 1e-9) next_progress += kProgressInterval;
    };
    try {
      result = simulateOpenLoop(problem.chain, task, sim_options);
    } catch (const BudgetError& e) {
      throw BudgetError(std::string("--max-seconds: ") + e.what());
    }
  } else {
    double next_progress = kProgressInterval;
    try {
      result = simulateProblem(
          problem, kind.value(), drive, duration,
          [&next_progress](double t, double error) {
            if (t + 1e-9 < next_progress) return;
            progress(fmt::format("symdock simulate: t = {:.1f} s, |dP| = {:.4f} m", t, error));
            while (next_progress <= t + 1e-9) next_progress += kProgressInterval;
          },
          deadline);
    } catch (const BudgetError& e) {
      throw BudgetError(std::string("--max-seconds: ") + e.what());
    }
  }
  if (result.status == DockingStatus::SolverFailure) {
    throw SolverError(oneLine(fmt::format("integrator failed at t = {:.4f} s: {}", result.time, result.message)));
  }

  const Json j = simulateJson(problem, label, result);
  if (out) saveSimulateDirectory(*out, problem, label, result);  // rendered first, then written atomically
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
  sub->add_option("--max-seconds", opt->max_seconds,
                  "Wall-clock budget of the command [s]: when it ends before the flight does, exit 17 and write nothing "
                  "(default: none)")
      ->check(positiveFinite());
  sub->add_option("--out", opt->out, "Write summary.json, trace.csv, trace.svg and speed.svg into this directory");
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runSimulate(*opt, command.json); };
}

}  // namespace symdock::cli
