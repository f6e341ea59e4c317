#include "handoff/verify.hpp"

#include "handoff/checksum.hpp"
#include "handoff/export_format_flight.hpp"
#include "handoff/export_formats.hpp"
#include "handoff/export_metadata.hpp"
#include "handoff/limits.hpp"
#include "handoff/output_set.hpp"
#include "handoff/plan_directory.hpp"
#include "handoff/tracker_log.hpp"

#include "dynamics/contact.hpp"
#include "dynamics/problem_setup.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/flight_tracker.hpp"
#include "planner/validation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace symdock {

namespace {

/// The joint rates of the table replayed open loop on the true chain (kinematic drive) from the
/// problem's initial posture: the rate between samples is the cubic Hermite through (thetadot_k,
/// thetaddot_k). End A error and contact speed at T.
ReplayContact openLoop(const DockingProblem& problem, const SampleTable& tab) {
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
  ReplayContact c;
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

Json contactJson(const ReplayContact& c) {
  return {{"time", roundSig(c.time)}, {"final_error", roundSig(c.final_error)}, {"normal_speed", roundSig(c.normal_speed)},
          {"tangential_speed", roundSig(c.tangential_speed)}};
}

/// A judged tracked flight: its contact, status, error at T, and the two verdicts.
Json trackedJson(const TrackedReplay& tr) {
  Json j = contactJson(tr.contact);
  j["status"] = toString(tr.status);
  j["error_at_T"] = roundSig(tr.error_at_T);
  j["captured_at_T"] = tr.captured_at_T;
  j["inside_window"] = tr.inside_window;
  return j;
}

/// The checks of the file alone (schema, CRC, text, times, limits) into `rep`; throws on failure.
void checkFile(const ExportFile& f, const std::string& where, VerifyReport& rep) {
  const Json& m = f.meta;
  if (!m.contains("schema") || m["schema"] != kExportSchema || !m.contains("schema_version") ||
      !m["schema_version"].is_number_integer()) {
    throw CorruptError(fmt::format("{}: metadata.schema is not \"{}\" with a schema_version", where, kExportSchema));
  }
  if (m["schema_version"].get<int>() != kExportVersion) {
    throw CorruptError(fmt::format("{}: schema_version {} is not supported (this symdock reads version {})", where,
                                   m["schema_version"].get<int>(), kExportVersion));
  }
  // CRC.
  const std::string expected = m.contains(f.content_crc_key) && m[f.content_crc_key].is_string()
                                   ? m[f.content_crc_key].get<std::string>()
                                   : std::string();
  const std::string computed = crcHex(f.content_crc);
  if (expected != computed) {
    throw CorruptError(fmt::format("{}: CRC mismatch: metadata {} = {}, computed from the file's data {}", where,
                                   f.content_crc_key, expected.empty() ? "(missing)" : expected, computed));
  }
  // The same doubles in another spelling: still not the file that was written.
  if (f.text_mismatch) throw CorruptError(fmt::format("{}: {}", where, *f.text_mismatch));
  // Sizes and times.
  const SampleTable& tab = f.table;
  const int rows = tab.rows();
  const Json count = m.value("sample_count", Json());
  if (!count.is_number_integer() || count.get<long long>() != rows) {
    throw CorruptError(fmt::format("{}: {} samples, metadata.sample_count {}", where, rows, count.dump()));
  }
  if (rows < 2) throw CorruptError(fmt::format("{}: fewer than 2 samples", where));
  const Json jperiod = m.value("sample_period", Json()), jduration = m.value("duration", Json());
  if (!jperiod.is_number() || !jduration.is_number()) {
    throw CorruptError(fmt::format("{}: metadata.sample_period / duration missing or not numbers", where));
  }
  const double period = jperiod.get<double>(), duration = jduration.get<double>();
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
    throw CorruptError(fmt::format("{}: the last sample is at t = {:.17g} s, not T = {:.17g} s", where, tab.at(rows - 1, 0),
                                   duration));
  }
  checkRobustMetadata(m, where);
  // Limits.
  if (f.joints) {
    if (const auto violation = checkLimits(tab, limitsFromJson(m.value("limits", Json())))) {
      throw LimitsError(fmt::format("{}: {}", where, *violation));
    }
  }
  rep.format = f.format;
  rep.metadata = m;
  rep.crc32 = m.contains("crc32") && m["crc32"].is_string() ? m["crc32"].get<std::string>() : std::string();
  rep.crc_field = f.content_crc_key;
  rep.crc_value = computed;
  rep.full_table = f.full_table;
  rep.crc_covers = f.full_table ? "the whole sample table"
                                : (m.contains("content_crc32_covers") && m["content_crc32_covers"].is_string()
                                       ? m["content_crc32_covers"].get<std::string>()
                                       : std::string());
  rep.sample_count = rows;
  rep.sample_period = period;
  rep.duration = duration;
  rep.limits_checked = f.joints;
}

/// The problem of a replay: `problem_file`, whose SHA-256 must be the one the metadata records, with
/// the metadata's target; `joints` joints. Throws Error(kExitProblem).
DockingProblem replayProblem(const Json& m, const std::filesystem::path& problem_file, int joints) {
  const std::string pbytes = readBytes(problem_file, kExitProblem);
  const std::string sha = sha256Hex(pbytes);
  const Json recorded = m.contains("problem") && m["problem"].is_object() ? m["problem"].value("sha256", Json()) : Json();
  const std::string want = recorded.is_string() ? recorded.get<std::string>() : std::string();
  if (sha != want) {
    throw Error(kExitProblem,
                fmt::format("{}: SHA-256 {} is not the exported plan's problem ({})", problem_file.string(), sha, want));
  }
  DockingProblem problem = parseProblem(pbytes, problem_file.string());
  const Json target = m.value("target", Json());
  if (target.is_array() && target.size() == 2 && target[0].is_number() && target[1].is_number()) {
    problem.target.position = Vec2(target[0].get<double>(), target[1].get<double>());
  }
  if (problem.chain.numLinks() - 1 != joints) {
    throw Error(kExitProblem, fmt::format("{}: {} joints, the export {}", problem_file.string(), problem.chain.numLinks() - 1,
                                          joints));
  }
  return problem;
}

ReplayReport replayReportOf(const DockingProblem& problem) {
  ReplayReport rr;
  rr.capture_tolerance = problem.control.capture_tolerance;
  rr.window = Vec2(problem.target.capture_speed_min, problem.target.capture_speed_max);
  return rr;
}

/// The tracked flight `flown` of a plan of duration T, judged: it must capture at the sample at T
/// (validatePlan's pure-feedback phase after T would otherwise creep in at V_e and hide a wrong
/// table), inside the capture window.
TrackedReplay trackedOf(const DockingProblem& problem, const ValidationResult& flown, double T) {
  if (flown.status == DockingStatus::SolverFailure) throw SolverError(fmt::format("tracked replay: {}", flown.message));
  const TargetSpec& tg = problem.target;
  TrackedReplay tr;
  tr.contact = {flown.time, flown.final_error, flown.normal_speed, flown.tangential_speed};
  tr.status = flown.status;
  tr.error_at_T = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < flown.t.size(); ++i) {
    if (flown.t[i] <= T + 1e-9) tr.error_at_T = (flown.end_a[i] - (tg.position + tg.velocity * flown.t[i])).norm();
  }
  tr.captured_at_T = flown.status == DockingStatus::Captured && flown.time <= T + 1e-9;
  tr.inside_window =
      tr.captured_at_T && flown.normal_speed >= tg.capture_speed_min && flown.normal_speed <= tg.capture_speed_max;
  return tr;
}

/// Why a judged flight failed, in one line.
std::string missMessage(std::string_view who, const DockingProblem& problem, const TrackedReplay& tr, double tolerance) {
  const TargetSpec& tg = problem.target;
  return fmt::format("{} {} (end A error at T {:.3f} mm, tolerance {:.3f} mm; v_n = {:.5f} m/s, window [{:g}, {:g}] m/s)",
                     who, tr.captured_at_T ? "captured outside the capture window" : "did not capture at T",
                     1e3 * tr.error_at_T, 1e3 * tolerance, tr.contact.normal_speed, tg.capture_speed_min,
                     tg.capture_speed_max);
}

/// The tracked flight `flown` of a plan of duration T into `rr` and `rep` (and its tracker log).
void trackedInto(const DockingProblem& problem, const ValidationResult& flown, double T, ReplayReport& rr,
                 VerifyReport& rep) {
  const TrackedReplay tr = trackedOf(problem, flown, T);
  rr.tracked = tr;
  rep.replay = rr;
  rep.tracker_log_csv = trackerLogCsv(problem.chain.numLinks() - 1, flown.tracker_log);
  if (!tr.captured_at_T || !tr.inside_window) {
    rep.replay_failed = true;
    rep.replay_message = missMessage("the tracked replay", problem, tr, rr.capture_tolerance);
  }
}

/// The processor-in-the-loop flight of the folder `dir` on `target` (verify --pil) into `rep`:
/// the board's flight judged as the host's `host` is, and compared with it.
void pilInto(const std::filesystem::path& dir, PilTarget target, const DockingProblem& problem, const FlightCRead& fr,
             const ValidationOptions& vo, const ValidationResult& host, VerifyReport& rep, const ProgressFn& progress) {
  if (progress) {
    progress(fmt::format("verify: building the folder's example firmware for {} and flying it in QEMU {} (processor in the loop)",
                         toString(target), pilMachine(target)));
  }
  PilTracker board(dir, target, {}, problem.chain.numLinks() - 1);
  const ValidationResult flown = validatePlanWith(problem, fr.plan, fr.data.trajectory, board, vo);
  PilReport pr;
  pr.target = target;
  pr.clock_hz = pilClockHz(target);
  pr.console = board.finish();
  pr.hello = board.hello();
  const PilCost& cost = board.cost();
  pr.samples = static_cast<int>(cost.step.size());
  for (const std::uint32_t n : cost.step) {
    pr.step_mean += n;
    pr.step_max = std::max(pr.step_max, static_cast<double>(n));
  }
  if (pr.samples > 0) pr.step_mean /= pr.samples;
  pr.rate_calls = cost.rate_calls;
  pr.rate_mean = cost.rate_calls > 0 ? static_cast<double>(cost.rate_sum) / cost.rate_calls : 0.0;
  pr.rate_max = cost.rate_max;
  pr.cpu_load = pr.step_max / (pr.clock_hz * fr.plan.sampling_time);
  pr.tracked = trackedOf(problem, flown, fr.plan.duration());
  pr.comparison = comparePil(fr.plan, pilReal(target), flown.tracker_log, host.tracker_log,
                             closedLoopSensitivity(problem, fr.plan, fr.data.trajectory, vo, host.tracker_log));
  rep.tracker_log_csv = trackerLogCsv(problem.chain.numLinks() - 1, flown.tracker_log);
  if (!rep.replay_failed) {
    if (!pr.tracked.captured_at_T || !pr.tracked.inside_window) {
      rep.replay_failed = true;
      rep.replay_message = missMessage(fmt::format("the {} flight", toString(target)), problem, pr.tracked,
                                       problem.control.capture_tolerance);
    } else if (!pr.comparison.passed) {
      rep.replay_failed = true;
      const PilComparison& c = pr.comparison;
      rep.replay_message = fmt::format(
          "the {} flight differs from the host's: {} rows against {}, {} mode and {} status mismatches with the host's tracker "
          "on its measurements, {}; closed loop: {} mismatches, deviation {:.3g} (allowance {:.3g})",
          toString(target), c.rows, c.host_rows, c.mode_mismatches, c.status_mismatches,
          pilReal(target) == FlightReal::Double ? fmt::format("relative deviation {:.3g} (at most 1e-12)", c.max_relative_deviation)
                                                : fmt::format("deviation / float bound {:.3g} (at most 1)", c.max_bound_ratio),
          c.closed_loop_mismatches, c.closed_loop_deviation, c.closed_loop_allowance);
    }
  }
  rep.pil = std::move(pr);
}

/// The replay of `f` on `problem_file`'s problem into `rep`.
void replay(const ExportFile& f, const std::filesystem::path& problem_file, VerifyReport& rep, const ProgressFn& progress) {
  const SampleTable& tab = f.table;
  const DockingProblem problem = replayProblem(f.meta, problem_file, tab.joints);
  ReplayReport rr = replayReportOf(problem);
  rr.possible = f.joints;
  if (!f.joints) {
    rep.replay_message = fmt::format("not possible: {} carries the attitude only (problem hash matches)", f.format);
    rep.replay = rr;
    return;
  }
  if (progress) progress("verify: replaying on the true dynamics (kinematic drive): open loop, then with the tracker");
  rr.open_loop = openLoop(problem, tab);
  trackedInto(problem, tracked(problem, tab), tab.at(tab.rows() - 1, 0), rr, rep);
}

/// A flight-c folder: readFlightCFolder's checks, the limits, and with a problem the flight of the
/// recorded plan with the C tracker (validatePlan) on the true dynamics.
VerifyReport verifyFlightC(const std::filesystem::path& dir, const std::optional<std::filesystem::path>& problem_file,
                           const ProgressFn& progress, const std::optional<PilTarget>& pil) {
  if (progress) progress(fmt::format("verify: reading the flight-c folder {}", dir.string()));
  const FlightCRead fr = readFlightCFolder(dir);
  const std::string where = fmt::format("{} ({})", dir.string(), kFlightCFormat);
  VerifyReport rep;
  rep.file = dir.string();
  rep.format = kFlightCFormat;
  rep.metadata = fr.meta;
  rep.crc32 = crcHex(fr.crc);
  rep.crc_field = "crc32";
  rep.crc_value = crcHex(fr.crc);
  rep.crc_covers = fmt::format("the flight plan's serialisation for the {} build, docs/flight.md §2.3", toString(fr.real));
  rep.full_table = false;
  rep.sample_count = fr.plan.numKnots();
  rep.sample_period = fr.plan.sampling_time;
  rep.duration = fr.plan.duration();
  checkRobustMetadata(fr.meta, where);
  const SampleTable table = sampleTable(fr.problem, fr.data, kDefaultExportRate);
  try {
    if (const auto violation = checkLimits(table, limitsFromJson(fr.meta.value("limits", Json())))) {
      throw LimitsError(fmt::format("{}: {}", where, *violation));
    }
  } catch (const Json::exception& e) {
    throw CorruptError(fmt::format("{}: metadata: {}", where, e.what()));
  }
  rep.limits_checked = true;
  if (progress) {
    progress(fmt::format("verify: flight-c {} files, sources and plan source ok, crc32 {} ok, sdf_init ok, limits ok",
                         fr.meta["files"].size() + 1, rep.crc_value));
  }
  if (!problem_file) return rep;
  const DockingProblem problem = replayProblem(fr.meta, *problem_file, fr.problem.chain.numLinks() - 1);
  ReplayReport rr = replayReportOf(problem);
  rr.possible = true;
  if (progress) progress("verify: flying the folder's plan with the C tracker on the true dynamics (kinematic drive)");
  rr.open_loop = openLoop(problem, table);
  ValidationOptions vo = onboardOptions(fr.data);  // as `symdock plan` validates (kinematic drive): the same log
  vo.simulator = simulatorOptions(problem, Drive::Kinematic);
  const ValidationResult host = validatePlan(problem, fr.data.trajectory, vo);
  trackedInto(problem, host, fr.plan.duration(), rr, rep);
  if (pil) pilInto(dir, *pil, problem, fr, vo, host, rep, progress);
  return rep;
}

}  // namespace

VerifyReport verifyExport(const std::filesystem::path& file, const std::optional<std::filesystem::path>& problem,
                          const ProgressFn& progress, const std::optional<std::filesystem::path>& out,
                          const std::optional<PilTarget>& pil) {
  if (out && !problem) throw UsageError("--out needs --problem: the replay writes tracker_log.csv");
  if (pil && !problem) throw UsageError("--pil needs --problem: the processor-in-the-loop flight flies the plan on it");
  std::error_code ec;
  const bool folder = std::filesystem::is_directory(file, ec);
  if (pil && !folder) {
    throw UsageError(fmt::format("--pil: {} is not a flight-c folder (symdock export PLAN --format flight-c)", file.string()));
  }
  std::optional<OutputSet> output;
  if (out) output = OutputSet::directory(out->string(), kPlanTrackerLogFile);  // checked before the replay
  VerifyReport rep = folder ? verifyFlightC(file, problem, progress, pil)
                         : verifyExportBytes(readBytes(file, kExitUsage), file.string(), problem, progress);
  if (output && !rep.tracker_log_csv.empty()) {
    output->add(kPlanTrackerLogFile, rep.tracker_log_csv);
    output->commit();
    rep.tracker_log = output->dir() / kPlanTrackerLogFile;
  }
  return rep;
}

VerifyReport verifyExportBytes(const std::string& bytes, const std::string& file,
                               const std::optional<std::filesystem::path>& problem, const ProgressFn& progress) {
  if (progress) progress(fmt::format("verify: reading {} ({} bytes)", file, bytes.size()));
  const ExportFile f = readExport(file, bytes);
  const std::string where = fmt::format("{} ({})", file, f.format);
  VerifyReport rep;
  rep.file = file;
  try {
    checkFile(f, where, rep);
  } catch (const Json::exception& e) {  // a metadata field of an unexpected type
    throw CorruptError(fmt::format("{}: metadata: {}", where, e.what()));
  }
  if (progress) {
    progress(fmt::format("verify: {} {} samples, {} {} ok, times ok{}", f.format, rep.sample_count, rep.crc_field,
                         rep.crc_value, f.joints ? ", limits ok" : " (no joints in this format: limits not checked)"));
  }
  if (problem) replay(f, *problem, rep, progress);
  return rep;
}

Json verifyReportJson(const VerifyReport& r) {
  Json j;
  j["status"] = r.replay_failed ? "replay_failed" : "verified";
  j["file"] = textJson(r.file);
  j["format"] = r.format;
  j["schema"] = kExportSchema;
  j["schema_version"] = kExportVersion;
  j["problem"] = r.metadata.value("problem", Json());
  j["crc32"] = r.crc32;
  j["crc_checked"] = {{"field", r.crc_field}, {"value", r.crc_value}, {"covers", r.crc_covers}};
  j["sample_count"] = r.sample_count;
  j["sample_period"] = r.sample_period;
  j["duration"] = r.duration;
  j["limits_checked"] = r.limits_checked;
  j["replay"] = nullptr;
  if (r.replay) {
    const ReplayReport& rr = *r.replay;
    if (!rr.possible) {
      j["replay"] = {{"problem_sha256_match", rr.problem_sha256_match}, {"open_loop", nullptr}, {"tracked", nullptr}};
    } else {
      const TrackedReplay& tr = *rr.tracked;
      j["replay"] = {{"problem_sha256_match", rr.problem_sha256_match},
                     {"drive", toString(rr.drive)},
                     {"capture_tolerance", roundSig(rr.capture_tolerance)},
                     {"window", {roundSig(rr.window.x()), roundSig(rr.window.y())}},
                     {"open_loop", contactJson(*rr.open_loop)},
                     {"tracked", trackedJson(tr)}};
    }
  }
  j["tracker_log"] = r.tracker_log ? Json(textJson(r.tracker_log->string())) : Json(nullptr);
  j["pil"] = nullptr;
  if (r.pil) {
    const PilReport& p = *r.pil;
    const PilComparison& c = p.comparison;
    j["pil"] = {{"target", toString(p.target)},
                {"machine", pilMachine(p.target)},
                {"real", toString(pilReal(p.target))},
                {"tracker_bytes", p.hello.tracker_bytes},
                {"init_instructions", p.hello.init_instructions},
                {"samples", p.samples},
                {"step_instructions", {{"mean", roundSig(p.step_mean)}, {"max", p.step_max}}},
                {"rate_calls", p.rate_calls},
                {"rate_instructions", {{"mean", roundSig(p.rate_mean)}, {"max", p.rate_max}}},
                {"clock_hz", p.clock_hz},
                {"cpu_load", roundSig(p.cpu_load)},
                {"tracked", trackedJson(p.tracked)},
                {"host_comparison",
                 {{"rows", c.rows},
                  {"host_rows", c.host_rows},
                  {"mode_mismatches", c.mode_mismatches},
                  {"status_mismatches", c.status_mismatches},
                  {"max_relative_deviation", c.max_relative_deviation},
                  {"max_bound_ratio", c.max_bound_ratio},
                  {"closed_loop_mismatches", c.closed_loop_mismatches},
                  {"closed_loop_deviation", c.closed_loop_deviation},
                  {"closed_loop_allowance", c.closed_loop_allowance},
                  {"passed", c.passed}}}};
  }
  return j;
}

}  // namespace symdock
