// `symdock verify FILE|DIR [--problem PROBLEM] [--out DIR] [--json]`: the front end of verifyExport
// (handoff/verify.hpp): schema, version and CRC (exit 12), the fixed period (exit 12), the recorded
// limits (exit 13); a flight-c folder: its manifest, sources and plan source (exit 12); with
// --problem (whose SHA-256 must be the plan's, else exit 3) the replay on the true dynamics, exit 14
// when the tracked replay misses the capture tolerance or window; --out DIR: its tracker_log.csv;
// --pil cortex-m7|cortex-m4f (a flight-c folder): the folder's example firmware flies the plan in
// QEMU against the host's true dynamics (exit 14 when it misses or differs from the host's flight,
// 19 when it cannot run).
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/export_metadata.hpp"
#include "handoff/verify.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace symdock::cli {

namespace {

struct VerifyCliOptions {
  std::string file;
  std::string problem;
  std::string out;
  std::string pil;
};

void printHuman(const VerifyCliOptions& opt, const VerifyReport& r) {
  std::cout << fmt::format("symdock verify: {} ({}, {} {})\n", opt.file, r.format, kExportSchema, kExportVersion);
  if (r.format == "flight-c") {
    std::cout << fmt::format("  files    every file's SHA-256 ok; tracker sources are this symdock's; plan source regenerated and equal\n");
    std::cout << fmt::format("  crc      {} ok ({}); sdf_init accepts the plan\n", r.crc_value, r.crc_covers);
    std::cout << fmt::format("  plan     {} knots, dT = {:g} s, T = {:.4f} s\n", r.sample_count, r.sample_period, r.duration);
    std::cout << "  limits   the plan sampled at 50 Hz within the recorded limits\n";
  } else {
    std::cout << fmt::format("  crc      {} {} ok ({}); table crc32 {}\n", r.crc_field, r.crc_value,
                             r.full_table ? "recomputed from the whole table" : "recomputed from the file's data", r.crc32);
    std::cout << fmt::format("  samples  {}, period {:g} s, t = 0 .. {:.4f} s, fixed period ok\n", r.sample_count,
                             r.sample_period, r.duration);
    std::cout << fmt::format("  limits   {}\n", r.limits_checked ? "every sample within the recorded limits"
                                                                  : "not carried by this format (attitude only)");
  }
  if (!r.replay) return;
  const ReplayReport& rp = *r.replay;
  std::cout << fmt::format("  problem  {}: SHA-256 matches\n", opt.problem);
  if (!rp.open_loop || !rp.tracked) {
    std::cout << fmt::format("  replay   {}\n", r.replay_message);
    return;
  }
  const ReplayContact& open = *rp.open_loop;
  const TrackedReplay& tr = *rp.tracked;
  std::cout << fmt::format("  open     open-loop replay: end A error {:.3f} mm at T = {:.3f} s, v_n = {:.5f} m/s, v_t = {:.5f} m/s\n",
                           1e3 * open.final_error, open.time, open.normal_speed, open.tangential_speed);
  std::cout << fmt::format("  tracked  {} at t = {:.3f} s, end A error {:.3f} mm at T (tolerance {:.3f} mm), v_n = {:.5f} m/s in [{:g}, {:g}]: {}\n",
                           toString(tr.status), tr.contact.time, 1e3 * roundSig(tr.error_at_T), 1e3 * rp.capture_tolerance,
                           tr.contact.normal_speed, rp.window.x(), rp.window.y(), tr.captured_at_T && tr.inside_window ? "yes" : "no");
  if (r.pil) {
    const PilReport& p = *r.pil;
    const PilComparison& c = p.comparison;
    std::cout << fmt::format("  pil      {} ({}, QEMU {}): {} at t = {:.3f} s, end A error {:.3f} mm at T, v_n = {:.5f} m/s: {}\n",
                             toString(p.target), toString(pilReal(p.target)), pilMachine(p.target), toString(p.tracked.status),
                             p.tracked.contact.time, 1e3 * roundSig(p.tracked.error_at_T), p.tracked.contact.normal_speed,
                             p.tracked.captured_at_T && p.tracked.inside_window ? "yes" : "no");
    std::cout << fmt::format("  same     host tracker on the board's measurements: {} mode / {} status mismatches, {}\n",
                             c.mode_mismatches, c.status_mismatches,
                             pilReal(p.target) == FlightReal::Double
                                 ? fmt::format("max relative deviation {:.2e} (<= 1e-12)", c.max_relative_deviation)
                                 : fmt::format("max deviation / float bound {:.3f} (<= 1)", c.max_bound_ratio));
    std::cout << fmt::format("  loop     {} rows against the host flight's {}, {} mode or status mismatches, deviation {:.2e}{}: {}\n",
                             c.rows, c.host_rows, c.closed_loop_mismatches, c.closed_loop_deviation,
                             pilReal(p.target) == FlightReal::Double ? fmt::format(" (<= {:.2e})", c.closed_loop_allowance)
                                                                     : std::string(" (float: not judged)"),
                             c.passed ? "pass" : "FAIL");
    std::cout << fmt::format("  cost     sdf_init {} instructions; sdf_step mean {:.0f} max {:.0f}; sdf_rate mean {:.0f} max {:.0f} ({} calls); "
                             "CPU load {:.4f} % at {:g} MHz, dT = {:g} s\n",
                             p.hello.init_instructions, p.step_mean, p.step_max, p.rate_mean, p.rate_max, p.rate_calls,
                             100.0 * p.cpu_load, p.clock_hz / 1e6, r.sample_period);
  }
  if (r.tracker_log) std::cout << fmt::format("  log      {}\n", r.tracker_log->string());
}

int runVerify(const VerifyCliOptions& opt, bool json) {
  const VerifyReport r = verifyExport(
      opt.file, opt.problem.empty() ? std::nullopt : std::optional<std::filesystem::path>(opt.problem), progress,
      opt.out.empty() ? std::nullopt : std::optional<std::filesystem::path>(opt.out),
      opt.pil.empty() ? std::nullopt : std::optional<PilTarget>(parsePilTarget(opt.pil)));
  if (json) {
    std::cout << verifyReportJson(r).dump(2) << '\n';
  } else {
    printHuman(opt, r);
  }
  if (r.replay_failed) std::cerr << printable(oneLine(fmt::format("symdock: error: {}: {}", opt.file, r.replay_message))) << '\n';
  return r.exitCode();
}

}  // namespace

void addVerifyCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<VerifyCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "verify", "Check an export (any format): schema, CRC, fixed period, limits; with --problem replay it on the true dynamics");
  sub->add_option("file", opt->file, "A file or flight-c folder written by `symdock export`")->required()->check(CLI::ExistingPath);
  sub->add_option("--problem", opt->problem, "The plan's problem file (its SHA-256 must match): replay the trajectory")
      ->check(CLI::ExistingFile);
  sub->add_option("--out", opt->out, "Write the tracked replay's tracker_log.csv into this directory (needs --problem)");
  sub->add_option("--pil", opt->pil,
                  "Fly a flight-c folder's example firmware in QEMU on this processor against the true dynamics "
                  "(needs --problem)")
      ->check(CLI::IsMember({"cortex-m7", "cortex-m4f"}));
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runVerify(*opt, command.json); };
}

}  // namespace symdock::cli
