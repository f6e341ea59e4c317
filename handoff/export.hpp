// symdock — export as one call (what `symdock export` does): samples a plan directory's plan at a
// fixed rate with the optimiser's own interpolant (handoff/sample_table.hpp), re-checks every limit
// on the samples (a violation is a LimitsError, never a silent export), and writes one file in one
// of the six formats (handoff/export_formats.hpp) atomically: nothing is left behind on failure;
// or, for the format flight-c, the folder of handoff/export_format_flight.hpp (whole or not at all).
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/limits.hpp"
#include "handoff/sample_table.hpp"

#include "planner/flight_tracker.hpp"

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

/// Receives one progress line (the CLI prints it on stderr).
using ProgressFn = std::function<void(const std::string& line)>;

inline constexpr double kMinExportRate = 1.0;     ///< [Hz]
inline constexpr double kMaxExportRate = 1000.0;  ///< [Hz]
inline constexpr double kDefaultExportRate = 50.0;

/// What exportPlan wrote.
struct ExportReport {
  std::string format;
  std::filesystem::path file;
  std::size_t bytes = 0;
  std::string problem, problem_sha256;
  double rate = 0.0, sample_period = 0.0;  ///< [Hz], [s]
  int sample_count = 0, columns = 0, joint_count = 0;
  double duration = 0.0;          ///< the last sample's t [s]
  double planned_duration = 0.0;  ///< the plan's T [s] (the same: the export never retimes)
  double time_scale = 1.0;        ///< the planner's retime factor (1 for files written before it retimed)
  PlanPeaks peaks;                ///< the plan's exact peaks between the knots
  Limits limits;                  ///< the limits every sample was checked against
  std::string crc32;              ///< the table's CRC, "0x%08x"
  std::string epoch;              ///< UTC of t = 0, ISO 8601 without zone letter
  double time = 0.0;              ///< wall clock of the export [s]
  // flight-c only (file is the folder, bytes the sum over its files, crc32 the plan's CRC of the
  // default build; the sample fields describe the table the limits were checked on):
  std::string real;               ///< the folder's default build, "double" or "float"
  int knots = 0;                  ///< the plan's knots K
  Json plan_crc;                  ///< {"double": {"header_crc", "crc"}, "float": {...}}
  std::vector<std::string> files; ///< the folder's files
};

/// Exports the plan in `plan_dir` (written by `symdock plan --out`, or savePlanDirectory) in
/// `format` at `rate` Hz into `out` (default plan_dir / defaultExportName(format)). `epoch` is the
/// ISO 8601 UTC time of t = 0 for the ccsds-aem epochs (empty: the creation time).
/// Throws UsageError (an unknown format, a rate outside [kMinExportRate, kMaxExportRate], an epoch
/// that is not ISO 8601, a plan_dir that is no plan directory), Error(kExitProblem) (an invalid
/// plan_data.json, a problem.yaml changed after planning), OutputError (`out` cannot be written;
/// checked before the sampling), LimitsError (a sample beyond a limit: nothing is written).
/// flight-c: `out` is the folder (default plan_dir / "flight-c"), `real` its default build (double
/// when not given; UsageError for another format), `rate` the rate of the limit check's samples and
/// `epoch` unused; std::invalid_argument from makeFlightPlanData becomes a UsageError.
ExportReport exportPlan(const std::filesystem::path& plan_dir, const std::string& format,
                        double rate = kDefaultExportRate,
                        const std::optional<std::filesystem::path>& out = std::nullopt, const std::string& epoch = "",
                        const ProgressFn& progress = {}, std::optional<FlightReal> real = std::nullopt);

/// The `export --json` object (docs/commands.md "symdock export"; the field names and their order
/// are a contract): status "exported", format, file, bytes, problem, problem_sha256, rate,
/// sample_period, sample_count, columns, joint_count, duration, planned_duration, time_scale, peaks,
/// crc32, limits, epoch, time; for flight-c also real, knots, plan_crc, files.
Json exportReportJson(const ExportReport& report);

}  // namespace symdock
