// `symdock verify FILE|DIR [--problem PROBLEM] [--out DIR] [--json]`: the front end of verifyExport
// (handoff/verify.hpp): schema, version and CRC (exit 12), the fixed period (exit 12), the recorded
// limits (exit 13); a flight-c folder: its manifest, sources and plan source (exit 12); with
// --problem (whose SHA-256 must be the plan's, else exit 3) the replay on the true dynamics, exit 14
// when the tracked replay misses the capture tolerance or window; --out DIR: its tracker_log.csv.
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
                           tr.contact.normal_speed, rp.window.x(), rp.window.y(), r.replay_failed ? "no" : "yes");
  if (r.tracker_log) std::cout << fmt::format("  log      {}\n", r.tracker_log->string());
}

int runVerify(const VerifyCliOptions& opt, bool json) {
  const VerifyReport r = verifyExport(
      opt.file, opt.problem.empty() ? std::nullopt : std::optional<std::filesystem::path>(opt.problem), progress,
      opt.out.empty() ? std::nullopt : std::optional<std::filesystem::path>(opt.out));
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
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runVerify(*opt, command.json); };
}

}  // namespace symdock::cli
