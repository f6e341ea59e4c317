// `symdock export PLAN_DIR --format csv|json|c-header|ros2|hdf5|ccsds-aem|flight-c [--rate HZ]
//   [--out FILE|DIR] [--epoch ISO8601] [--real double|float] [--json]`: the front end of exportPlan
// (handoff/export.hpp), which samples a plan written by `symdock plan --out`, re-checks every limit
// on the samples (exit 13) and writes one file in the chosen format atomically, or for flight-c the
// folder of the C tracker and its plan (whole or not at all).
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/export.hpp"
#include "handoff/export_format_flight.hpp"
#include "handoff/export_formats.hpp"
#include "handoff/iso8601.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace symdock::cli {

namespace {

struct ExportCliOptions {
  std::string plan_dir;
  std::string format;
  double rate = kDefaultExportRate;
  std::string out;
  std::string epoch;
  std::string real;
};

int runExport(const ExportCliOptions& opt, bool json) {
  const ExportReport r = exportPlan(opt.plan_dir, opt.format, opt.rate,
                                    opt.out.empty() ? std::nullopt : std::optional<std::filesystem::path>(opt.out),
                                    opt.epoch, progress,
                                    opt.real.empty() ? std::nullopt : std::optional<FlightReal>(flightRealOf(opt.real)));
  if (json) {
    std::cout << exportReportJson(r).dump(2) << '\n';
    return kExitSuccess;
  }
  const Limits& limits = r.limits;
  std::cout << fmt::format("symdock export: {} ({}) -> {}\n", r.problem, opt.plan_dir, r.file.string());
  if (!r.real.empty()) {
    std::cout << fmt::format("  format   flight-c, default build {}, {} knots, T = {:.4f} s\n", r.real, r.knots,
                             r.planned_duration);
    std::cout << fmt::format("  limits   {} samples at {:g} Hz within every limit\n", r.sample_count, r.rate);
    std::cout << fmt::format("  crc      double {} / {}, float {} / {} (header_crc / crc)\n",
                             r.plan_crc["double"]["header_crc"].get<std::string>(), r.plan_crc["double"]["crc"].get<std::string>(),
                             r.plan_crc["float"]["header_crc"].get<std::string>(), r.plan_crc["float"]["crc"].get<std::string>());
    std::cout << fmt::format("  folder   {} files, {} bytes in {:.3f} s\n", r.files.size(), r.bytes, r.time);
    return kExitSuccess;
  }
  std::cout << fmt::format("  format   {}, {} samples at {:g} Hz (period {:g} s, the last at T = {:.4f} s)\n", r.format,
                           r.sample_count, r.rate, r.sample_period, r.duration);
  std::cout << fmt::format("  peaks    {:.9g} rad/s, {:.9g} rad/s^2{} (exact, between the knots; retimed by the planner by {:.9f})\n",
                           r.peaks.rate, r.peaks.accel, limits.torque ? fmt::format(", {:.6g} N m", r.peaks.torque) : std::string(),
                           r.time_scale);
  std::cout << fmt::format("  table    {} columns: t, {} joints x (theta, thetadot, thetaddot, tau), end A, base attitude and rate\n",
                           r.columns, r.joint_count);
  std::cout << fmt::format("  limits   every sample within [{:g}, {:g}] deg, {:g} rad/s, {:g} rad/s^2{} (tolerance {:g} relative)\n",
                           limits.position_min * kRadToDeg, limits.position_max * kRadToDeg, limits.rate, limits.accel,
                           limits.torque ? fmt::format(", {:g} N m", *limits.torque) : std::string(", no torque limit"),
                           kLimitTolerance);
  std::cout << fmt::format("  crc32    {} (CRC-32/ISO-HDLC of the table as little-endian float64)\n", r.crc32);
  std::cout << fmt::format("  file     {} bytes in {:.3f} s\n", r.bytes, r.time);
  return kExitSuccess;
}

CLI::Validator iso8601() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return parseIso8601(text) ? std::string() : "not an ISO 8601 UTC time YYYY-MM-DDTHH:MM:SS[.fff][Z]: " + text;
      },
      "ISO8601");
}

}  // namespace

void addExportCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<ExportCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "export", "Sample a plan (symdock plan --out DIR) at a fixed rate, re-check its limits, and write it for flight software");
  sub->add_option("plan_dir", opt->plan_dir, "Directory written by `symdock plan --out`")->required();
  sub->add_option("--format", opt->format, "csv, json, c-header, ros2, hdf5, ccsds-aem or flight-c (a folder)")
      ->required()
      ->check(oneOf(exportFormatNames()));
  sub->add_option("--rate", opt->rate, fmt::format("Sample rate [Hz] in [{:g}, {:g}] (default {:g})", kMinExportRate,
                                                   kMaxExportRate, kDefaultExportRate))
      ->check(positiveFinite())
      ->check(CLI::Range(kMinExportRate, kMaxExportRate));
  sub->add_option("--out", opt->out, "Output file (default PLAN_DIR/export.<ext>); flight-c: the folder (default PLAN_DIR/flight-c)");
  sub->add_option("--epoch", opt->epoch, "UTC epoch of t = 0 for the ccsds-aem epochs, ISO 8601 (default: the creation time)")
      ->check(iso8601());
  sub->add_option("--real", opt->real, "flight-c: the Makefile's default build and the metadata's real type (default double)")
      ->check(oneOf({"double", "float"}));
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runExport(*opt, command.json); };
}

}  // namespace symdock::cli
