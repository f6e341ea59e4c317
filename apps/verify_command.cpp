// `symdock verify FILE [--problem PROBLEM] [--json]`: reads an export back (any of the six formats,
// detected from the content: export_formats.hpp) and checks, in order: the schema and its version
// and the CRC (exit 12), the sample times (t_0 = 0, a fixed period, the last sample at T; exit 12),
// the limits recorded in the metadata on every sample that carries joints (exit 13); then, with
// --problem (whose SHA-256 must be the plan's, else exit 3), replays the joint trajectory on the
// true asymmetric dynamics with the kinematic drive, open loop and with the plan's tracker
// (validatePlan, planner/validation.hpp), and reports the end A error and contact speed: exit 14
// when the tracked replay misses the capture tolerance or the capture window.
#include "cli_common.hpp"
#include "commands.hpp"
#include "export_formats.hpp"
#include "export_table.hpp"

#include "dynamics/contact.hpp"
#include "dynamics/controllers.hpp"
#include "dynamics/problem_setup.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/validation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <iostream>
#include <memory>

namespace symdock::cli {

namespace {

namespace fs = std::filesystem;

struct VerifyCliOptions {
  std::string file;
  std::string problem;
};

struct Contact {
  double time = 0.0, final_error = 0.0, normal_speed = 0.0, tangential_speed = 0.0;
};

/// The joint rates of the table replayed open loop on the true chain (kinematic drive) from the
/// problem's initial posture: the rate between samples is the cubic Hermite through (thetadot_k,
/// thetaddot_k). End A error and contact speed at T.
Contact openLoop(const DockingProblem& problem, const SampleTable& tab) {
  const ChainModel& chain = problem.chain;
  const int J = tab.joints, rows = tab.rows();
  SimulatorOptions so;
  so.drive = Drive::Kinematic;
  Simulator sim(chain, so);
  const VecX& theta0 = problem.initial.joints;
  sim.resetFromJoints(initialBaseAngle(chain, theta0, 0.0), theta0, VecX::Zero(J));
  std::vector<double> times(static_cast<std::size_t>(rows));
  for (int r = 0; r < rows; ++r) times[static_cast<std::size_t>(r)] = tab.at(r, 0);
  const RateSchedule schedule = [&tab, &times, J, rows](double t, RefVec out) {
    auto it = std::upper_bound(times.begin(), times.end(), t);
    int k = std::clamp(static_cast<int>(it - times.begin()) - 1, 0, rows - 2);
    const double h = times[static_cast<std::size_t>(k) + 1] - times[static_cast<std::size_t>(k)];
    const double s = std::clamp((t - times[static_cast<std::size_t>(k)]) / h, 0.0, 1.0);
    const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s, h01 = -2 * s * s * s + 3 * s * s,
                 h11 = s * s * s - s * s;
    for (int j = 0; j < J; ++j) {
      out(j) = h00 * tab.at(k, tab.colRate(j)) + h10 * h * tab.at(k, tab.colAccel(j)) +
               h01 * tab.at(k + 1, tab.colRate(j)) + h11 * h * tab.at(k + 1, tab.colAccel(j));
    }
  };
  const double T = times.back();
  const Trace trace = sim.replay(schedule, T, T, times);
  if (trace.status.status == SimStatus::Failure) throw SolverError(fmt::format("open-loop replay: {}", trace.status.message));
  Contact c;
  c.time = sim.t();
  const Vec2 target = problem.target.position + problem.target.velocity * c.time;
  c.final_error = (sim.endA() - target).norm();
  const ContactState contact = contactState(problem.chain, problem.target, sim.points(), sim.endAVelocity());
  c.normal_speed = contact.normal_speed;
  c.tangential_speed = contact.tangential_speed;
  return c;
}

/// The table as the plan's symmetric Trajectory (mirrored joints averaged, cubic Hermite through
/// the samples' (q, qdot)), flown with the plan's tracker (validatePlan, kinematic drive).
ValidationResult tracked(const DockingProblem& problem, const SampleTable& tab) {
  const int n = problem.chain.numLinks(), J = tab.joints, rows = tab.rows();
  const int N = makeSymmetricModel(problem.chain).N;
  VecX times(rows), th(J), q(N);
  MatX Q(N, rows), Qd(N, rows), Qdd(N, rows);
  for (int r = 0; r < rows; ++r) {
    times(r) = tab.at(r, 0);
    for (int b = 0; b < 3; ++b) {
      for (int j = 0; j < J; ++j) th(j) = tab.at(r, 1 + b * J + j);
      symmetricJoints(n, th, q);
      (b == 0 ? Q : b == 1 ? Qd : Qdd).col(r) = q;
    }
  }
  const Trajectory traj(times, Q, Qd, Qdd, Interpolation::CubicHermite);
  ValidationOptions vo;
  vo.simulator.drive = Drive::Kinematic;
  return validatePlan(problem, traj, vo);
}

Json contactJson(const Contact& c) {
  return {{"time", roundSig(c.time)}, {"final_error", roundSig(c.final_error)}, {"normal_speed", roundSig(c.normal_speed)},
          {"tangential_speed", roundSig(c.tangential_speed)}};
}

int runVerify(const VerifyCliOptions& opt, bool json) {
  const std::string bytes = readBytes(opt.file, kExitUsage);
  progress(fmt::format("verify: reading {} ({} bytes)", opt.file, bytes.size()));
  const ExportFile f = readExport(opt.file, bytes);
  const Json& m = f.meta;
  const std::string where = fmt::format("{} ({})", opt.file, f.format);
  if (m.value("schema", "") != kExportSchema || !m.contains("schema_version") || !m["schema_version"].is_number_integer()) {
    throw CorruptError(fmt::format("{}: metadata.schema is not \"{}\" with a schema_version", where, kExportSchema));
  }
  if (m["schema_version"].get<int>() != kExportVersion) {
    throw CorruptError(fmt::format("{}: schema_version {} is not supported (this symdock reads version {})", where,
                                         m["schema_version"].get<int>(), kExportVersion));
  }
  // CRC.
  const std::string expected = m.value(f.content_crc_key, "");
  const std::string computed = crcHex(f.content_crc);
  if (expected != computed) {
    throw CorruptError(fmt::format("{}: CRC mismatch: metadata {} = {}, computed from the file's data {}", where,
                                         f.content_crc_key, expected.empty() ? "(missing)" : expected, computed));
  }
  // Sizes and times.
  const SampleTable& tab = f.table;
  const int rows = tab.rows();
  if (rows != m.value("sample_count", -1)) {
    throw CorruptError(fmt::format("{}: {} samples, metadata.sample_count {}", where, rows, m.value("sample_count", -1)));
  }
  if (rows < 2) throw CorruptError(fmt::format("{}: fewer than 2 samples", where));
  const double period = m.value("sample_period", 0.0), duration = m.value("duration", 0.0);
  // csv, json, c-header, hdf5 times are k / rate exactly; ros2 and ccsds-aem round to 1 ns.
  const double tol = std::max(1e-9 * period, 2e-9);
  if (tab.at(0, 0) != 0.0) throw CorruptError(fmt::format("{}: the first sample is at t = {:.17g} s, not 0", where, tab.at(0, 0)));
  for (int r = 1; r < rows; ++r) {
    const double dt = tab.at(r, 0) - tab.at(r - 1, 0);
    const bool last = r == rows - 1;
    if (!(dt > 0.0) || dt > period + tol || (!last && std::abs(dt - period) > tol)) {
      throw CorruptError(fmt::format("{}: sample {} at t = {:.17g} s: interval {:.17g} s, not the fixed period {:.17g} s{}",
                                           where, r + 1, tab.at(r, 0), dt, period, dt > 0.0 ? "" : " (time not increasing)"));
    }
  }
  if (std::abs(tab.at(rows - 1, 0) - duration) > tol) {
    throw CorruptError(fmt::format("{}: the last sample is at t = {:.17g} s, not T = {:.17g} s", where, tab.at(rows - 1, 0), duration));
  }
  // Limits.
  if (f.joints) {
    if (const auto violation = checkLimits(tab, limitsFromJson(m.value("limits", Json())))) {
      throw LimitsError(fmt::format("{}: {}", where, *violation));
    }
  }
  progress(fmt::format("verify: {} {} samples, {} {} ok, times ok{}", f.format, rows, f.content_crc_key, computed,
                       f.joints ? ", limits ok" : " (no joints in this format: limits not checked)"));

  Json j;
  j["status"] = "verified";
  j["file"] = opt.file;
  j["format"] = f.format;
  j["schema"] = kExportSchema;
  j["schema_version"] = kExportVersion;
  j["problem"] = m.value("problem", Json());
  j["crc32"] = m.value("crc32", "");
  j["crc_checked"] = {{"field", f.content_crc_key}, {"value", computed}, {"covers", f.full_table ? "the whole sample table" : m.value("content_crc32_covers", "")}};
  j["sample_count"] = rows;
  j["sample_period"] = period;
  j["duration"] = duration;
  j["limits_checked"] = f.joints;
  j["replay"] = nullptr;
  int code = kExitSuccess;
  std::string replay_line;
  std::optional<Contact> open;
  std::optional<ValidationResult> flown;
  DockingProblem problem;
  if (!opt.problem.empty()) {
    const std::string pbytes = readBytes(opt.problem, kExitProblem);
    const std::string sha = sha256Hex(pbytes);
    const std::string want = m.value("problem", Json::object()).value("sha256", "");
    if (sha != want) {
      throw Error(kExitProblem, fmt::format("{}: SHA-256 {} is not the exported plan's problem ({})", opt.problem, sha, want));
    }
    problem = parseProblem(pbytes, opt.problem);
    if (m.contains("target") && m["target"].is_array() && m["target"].size() == 2) {
      problem.target.position = Vec2(m["target"][0].get<double>(), m["target"][1].get<double>());
    }
    if (problem.chain.numLinks() - 1 != tab.joints) {
      throw Error(kExitProblem, fmt::format("{}: {} joints, the export {}", opt.problem, problem.chain.numLinks() - 1, tab.joints));
    }
    if (!f.joints) {
      replay_line = fmt::format("not possible: {} carries the attitude only (problem hash matches)", f.format);
      j["replay"] = {{"problem_sha256_match", true}, {"open_loop", nullptr}, {"tracked", nullptr}};
    } else {
      progress("verify: replaying on the true dynamics (kinematic drive): open loop, then with the tracker");
      open = openLoop(problem, tab);
      flown = tracked(problem, tab);
      if (flown->status == DockingStatus::SolverFailure) throw SolverError(fmt::format("tracked replay: {}", flown->message));
      const TargetSpec& tg = problem.target;
      // The plan docks AT T: the tracked flight must capture at the sample at T (validatePlan's
      // pure-feedback phase after T would otherwise creep in at V_e and hide a wrong table).
      const double T = tab.at(rows - 1, 0);
      double error_at_T = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < flown->t.size(); ++i) {
        if (flown->t[i] <= T + 1e-9) error_at_T = (flown->end_a[i] - (tg.position + tg.velocity * flown->t[i])).norm();
      }
      const bool captured = flown->status == DockingStatus::Captured && flown->time <= T + 1e-9;
      const bool in_window = captured && flown->normal_speed >= tg.capture_speed_min && flown->normal_speed <= tg.capture_speed_max;
      Contact tc{flown->time, flown->final_error, flown->normal_speed, flown->tangential_speed};
      Json tj = contactJson(tc);
      tj["status"] = toString(flown->status);
      tj["error_at_T"] = roundSig(error_at_T);
      tj["captured_at_T"] = captured;
      tj["inside_window"] = in_window;
      j["replay"] = {{"problem_sha256_match", true},
                     {"drive", toString(Drive::Kinematic)},
                     {"capture_tolerance", roundSig(problem.control.capture_tolerance)},
                     {"window", {roundSig(tg.capture_speed_min), roundSig(tg.capture_speed_max)}},
                     {"open_loop", contactJson(*open)},
                     {"tracked", tj}};
      if (!captured || !in_window) {
        code = kExitReplay;
        j["status"] = "replay_failed";
        replay_line = fmt::format("the tracked replay {} (end A error at T {:.3f} mm, tolerance {:.3f} mm; v_n = {:.5f} m/s, window [{:g}, {:g}] m/s)",
                                  captured ? "captured outside the capture window" : "did not capture at T", 1e3 * error_at_T,
                                  1e3 * problem.control.capture_tolerance, flown->normal_speed, tg.capture_speed_min, tg.capture_speed_max);
      }
    }
  }
  if (json) {
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << fmt::format("symdock verify: {} ({}, {} {})\n", opt.file, f.format, kExportSchema, kExportVersion);
    std::cout << fmt::format("  crc      {} {} ok ({}); table crc32 {}\n", f.content_crc_key, computed,
                             f.full_table ? "recomputed from the whole table" : "recomputed from the file's data", m.value("crc32", ""));
    std::cout << fmt::format("  samples  {}, period {:g} s, t = 0 .. {:.4f} s, fixed period ok\n", rows, period, duration);
    std::cout << fmt::format("  limits   {}\n", f.joints ? "every sample within the recorded limits" : "not carried by this format (attitude only)");
    if (!opt.problem.empty()) {
      std::cout << fmt::format("  problem  {}: SHA-256 matches\n", opt.problem);
      if (open && flown) {
        std::cout << fmt::format("  open     open-loop replay: end A error {:.3f} mm at T = {:.3f} s, v_n = {:.5f} m/s, v_t = {:.5f} m/s\n",
                                 1e3 * open->final_error, open->time, open->normal_speed, open->tangential_speed);
        std::cout << fmt::format("  tracked  {} at t = {:.3f} s, end A error {:.3f} mm at T (tolerance {:.3f} mm), v_n = {:.5f} m/s in [{:g}, {:g}]: {}\n",
                                 toString(flown->status), flown->time, 1e3 * j["replay"]["tracked"]["error_at_T"].get<double>(),
                                 1e3 * problem.control.capture_tolerance, flown->normal_speed, problem.target.capture_speed_min,
                                 problem.target.capture_speed_max, code == kExitSuccess ? "yes" : "no");
      } else {
        std::cout << fmt::format("  replay   {}\n", replay_line);
      }
    }
  }
  if (code != kExitSuccess) std::cerr << oneLine(fmt::format("symdock: error: {}: {}", opt.file, replay_line)) << '\n';
  return code;
}

}  // namespace

void addVerifyCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<VerifyCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "verify", "Check an export (any format): schema, CRC, fixed period, limits; with --problem replay it on the true dynamics");
  sub->add_option("file", opt->file, "A file written by `symdock export`")->required()->check(CLI::ExistingFile);
  sub->add_option("--problem", opt->problem, "The plan's problem file (its SHA-256 must match): replay the trajectory")
      ->check(CLI::ExistingFile);
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runVerify(*opt, command.json); };
}

}  // namespace symdock::cli
