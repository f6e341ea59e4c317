// `symdock export PLAN_DIR --format csv|json|c-header|ros2|hdf5|ccsds-aem [--rate HZ] [--out FILE]
//   [--epoch ISO8601] [--json]`: samples a plan written by `symdock plan --out` (plan_data.json +
// problem.yaml, export_table.hpp) at a fixed rate with the optimiser's own interpolant, re-checks
// every limit on the samples (a violation is exit 13, never a silent export) and writes one file in
// the chosen format (export_formats.hpp) atomically (OutputSet: nothing is left behind on failure).
#include "cli_common.hpp"
#include "commands.hpp"
#include "export_formats.hpp"
#include "export_table.hpp"
#include "handoff/output_set.hpp"

#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <memory>

namespace symdock::cli {

namespace {

namespace fs = std::filesystem;

constexpr double kMinRate = 1.0, kMaxRate = 1000.0;  // --rate [Hz]

struct ExportCliOptions {
  std::string plan_dir;
  std::string format;
  double rate = 50.0;
  std::string out;
  std::string epoch;
};

/// The problem stored in PLAN_DIR, checked against the hash plan_data.json recorded.
DockingProblem storedProblem(const fs::path& dir, const PlanData& data) {
  const fs::path file = dir / kPlanProblemFile;
  const std::string bytes = readBytes(file, kExitProblem);
  const std::string sha = sha256Hex(bytes);
  if (sha != data.problem_sha256) {
    throw Error(kExitProblem, fmt::format("{}: SHA-256 {} is not the planned problem's {} (the file was changed after "
                                             "`symdock plan`)", file.string(), sha, data.problem_sha256));
  }
  DockingProblem problem = parseProblem(bytes, file.string());
  if (data.target_override) problem.target.position = *data.target_override;
  return problem;
}

int runExport(const ExportCliOptions& opt, bool json) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path dir(opt.plan_dir);
  const PlanData data = readPlanData(dir);
  const DockingProblem problem = storedProblem(dir, data);
  const fs::path out_path = opt.out.empty() ? dir / defaultExportName(opt.format) : fs::path(opt.out);
  OutputSet out = OutputSet::file(out_path);  // checked before the work
  const std::string created = utcNow();
  std::string epoch = created.substr(0, created.size() - 1);  // CCSDS: no zone letter, UTC
  if (!opt.epoch.empty()) {
    const auto e = parseIso8601(opt.epoch).value();  // checked by the option's validator
    epoch = formatIso8601(e.first, e.second);
  }

  progress(fmt::format("export: sampling {} at {:g} Hz (T = {:.4f} s)", problem.name, opt.rate, data.trajectory.duration()));
  const SampleTable table = sampleTable(problem, data, opt.rate);
  const Limits limits = limitsOf(problem);
  if (const auto violation = checkLimits(table, limits)) {
    // A plan now respects its limits on the whole trajectory (plan.hpp "Retiming"); one written
    // before the planner retimed may not between its knots: re-planning is the fix.
    throw LimitsError(fmt::format("{}: not exported: {}{}", opt.plan_dir, *violation,
                                            data.retime_factor ? std::string()
                                                               : fmt::format("; {} has no retime_factor: it was written before "
                                                                             "`symdock plan` retimed its plans to their limits, "
                                                                             "re-run `symdock plan --out`",
                                                                             kPlanDataFile)));
  }
  const PlanPeaks peaks = planPeaks(problem, data);
  Json meta = exportMetadata(problem, data, table, opt.rate, opt.format, created, epoch);
  progress(fmt::format("export: {} samples x {} columns within every limit, writing {}", table.rows(), table.cols(), opt.format));
  const std::string bytes = renderExport(opt.format, meta, table);
  out.add(out_path.filename().string(), bytes);
  out.commit();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (json) {
    Json j;
    j["status"] = "exported";
    j["format"] = opt.format;
    j["file"] = out_path.string();
    j["bytes"] = bytes.size();
    j["problem"] = problem.name;
    j["problem_sha256"] = data.problem_sha256;
    j["rate"] = opt.rate;
    j["sample_period"] = 1.0 / opt.rate;
    j["sample_count"] = table.rows();
    j["columns"] = table.cols();
    j["joint_count"] = table.joints;
    j["duration"] = table.at(table.rows() - 1, 0);
    j["planned_duration"] = data.trajectory.duration();
    j["time_scale"] = meta["time_scale"];
    j["peaks"] = {{"rate", roundSig(peaks.rate)}, {"acceleration", roundSig(peaks.accel)},
                  {"torque", limits.torque ? Json(roundSig(peaks.torque)) : Json(nullptr)}};
    j["crc32"] = crcHex(table.crc());
    j["limits"] = limitsJson(limits);
    j["epoch"] = epoch;
    j["time"] = roundSig(elapsed, 4);
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << fmt::format("symdock export: {} ({}) -> {}\n", problem.name, opt.plan_dir, out_path.string());
    std::cout << fmt::format("  format   {}, {} samples at {:g} Hz (period {:g} s, the last at T = {:.4f} s)\n", opt.format,
                             table.rows(), opt.rate, 1.0 / opt.rate, table.at(table.rows() - 1, 0));
    std::cout << fmt::format("  peaks    {:.9g} rad/s, {:.9g} rad/s^2{} (exact, between the knots; retimed by the planner by {:.9f})\n",
                             peaks.rate, peaks.accel, limits.torque ? fmt::format(", {:.6g} N m", peaks.torque) : std::string(),
                             meta["time_scale"].get<double>());
    std::cout << fmt::format("  table    {} columns: t, {} joints x (theta, thetadot, thetaddot, tau), end A, base attitude and rate\n",
                             table.cols(), table.joints);
    std::cout << fmt::format("  limits   every sample within [{:g}, {:g}] deg, {:g} rad/s, {:g} rad/s^2{} (tolerance {:g} relative)\n",
                             limits.position_min * kRadToDeg, limits.position_max * kRadToDeg, limits.rate, limits.accel,
                             limits.torque ? fmt::format(", {:g} N m", *limits.torque) : std::string(", no torque limit"),
                             kLimitTolerance);
    std::cout << fmt::format("  crc32    {} (CRC-32/ISO-HDLC of the table as little-endian float64)\n", crcHex(table.crc()));
    std::cout << fmt::format("  file     {} bytes in {:.3f} s\n", bytes.size(), elapsed);
  }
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
  sub->add_option("--format", opt->format, "csv, json, c-header, ros2, hdf5 or ccsds-aem")->required()->check(oneOf(exportFormats()));
  sub->add_option("--rate", opt->rate, fmt::format("Sample rate [Hz] in [{:g}, {:g}] (default 50)", kMinRate, kMaxRate))
      ->check(positiveFinite())
      ->check(CLI::Range(kMinRate, kMaxRate));
  sub->add_option("--out", opt->out, "Output file (default PLAN_DIR/export.<ext>)");
  sub->add_option("--epoch", opt->epoch, "UTC epoch of t = 0 for the ccsds-aem epochs, ISO 8601 (default: the creation time)")
      ->check(iso8601());
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command] { return runExport(*opt, command.json); };
}

}  // namespace symdock::cli
