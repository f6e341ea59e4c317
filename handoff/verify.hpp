// symdock — verification of an export as one call (what `symdock verify` does). Reads the file back
// (any of the six formats, detected from the content: handoff/export_formats.hpp) and checks, in
// order: the schema and its version, the CRC, the table's text (csv, c-header: exactly the %.17g
// text of its values), the sample times (t_0 = 0, a fixed period, the last sample at T), the limits
// recorded in the metadata on every sample that carries joints; then, with the plan's problem file
// (whose SHA-256 must be the plan's), replays the joint trajectory on the true asymmetric dynamics
// with the kinematic drive, open loop and with the plan's tracker (validatePlan,
// planner/validation.hpp), and reports the end A error and contact speed.
//
// Failures of the file are thrown: CorruptError (schema, version, CRC, text, times; exit 12),
// LimitsError (exit 13), Error(kExitProblem) (a problem file that is not the plan's or cannot be
// read; exit 3), SolverError (the replay's integrator failed). A replay that misses is an outcome,
// not an error: the report holds its numbers, replay_failed is set and exitCode() is kExitReplay
// (14), so that the caller sees how far it missed.
//
// A flight-c folder (handoff/export_format_flight.hpp) is checked by readFlightCFolder (manifest,
// SHA-256 of every file, the tracker sources, the plan source regenerated from the recorded plan,
// the CRCs, sdf_init; CorruptError), then the limits on the recorded plan sampled at
// kDefaultExportRate; its replay flies the recorded plan itself (not a table) with the C tracker
// (validatePlan, double build) on the true dynamics, and the open-loop replay uses that sample table.
// With `out`, the tracked replay's tracker log is written as out/tracker_log.csv (every format).
#pragma once

#include "handoff/export.hpp"
#include "handoff/json_numbers.hpp"
#include "handoff/pil.hpp"

#include "dynamics/controllers.hpp"
#include "problems/errors.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace symdock {

/// End A error and contact speed of a replay at its end.
struct ReplayContact {
  double time = 0.0;         ///< [s]
  double final_error = 0.0;  ///< |end A - target| [m]
  double normal_speed = 0.0, tangential_speed = 0.0;  ///< [m/s]
};

/// The replay with the plan's tracker.
struct TrackedReplay {
  ReplayContact contact;
  DockingStatus status = DockingStatus::Timeout;
  double error_at_T = 0.0;     ///< end A error at the last sample time T or before [m]
  bool captured_at_T = false;  ///< captured, no later than T
  bool inside_window = false;  ///< captured with v_n in the target's capture window
};

/// The replay part of a verification (a problem file was given).
struct ReplayReport {
  bool problem_sha256_match = true;  ///< always true in a report (a mismatch is thrown)
  /// The format carries the joints (not ccsds-aem): the replay ran. Otherwise only the problem's
  /// hash was checked and open_loop and tracked are empty.
  bool possible = false;
  Drive drive = Drive::Kinematic;
  double capture_tolerance = 0.0;  ///< the problem's control.capture_tolerance [m]
  Vec2 window = Vec2::Zero();      ///< the target's capture speed window [m/s]
  std::optional<ReplayContact> open_loop;
  std::optional<TrackedReplay> tracked;
};

/// The processor-in-the-loop flight of a flight-c folder (verify --pil, handoff/pil.hpp).
struct PilReport {
  PilTarget target = PilTarget::CortexM7;
  double clock_hz = 0.0;          ///< the clock the CPU load is stated for [Hz]
  PilHello hello;                 ///< the board's build and its sdf_init
  int samples = 0;                ///< sdf_step calls
  double step_mean = 0.0, step_max = 0.0;  ///< instructions per sdf_step
  int rate_calls = 0;
  double rate_mean = 0.0, rate_max = 0.0;  ///< instructions per sdf_rate
  /// The worst sdf_step's share of one control period at clock_hz, one instruction per cycle.
  double cpu_load = 0.0;
  TrackedReplay tracked;          ///< the board's flight, judged as the host's
  PilComparison comparison;       ///< against the host's flight (handoff/pil.hpp)
  std::string console;            ///< the firmware's console text (UART0)
};

/// What verifyExport found.
struct VerifyReport {
  std::string file, format;
  Json metadata;  ///< the file's metadata object
  std::string crc32;             ///< the table's CRC recorded in the metadata
  std::string crc_field;         ///< "crc32" or "content_crc32": the CRC that was recomputed
  std::string crc_value;         ///< its recomputed value (equal to the recorded one)
  std::string crc_covers;        ///< what it covers
  bool full_table = false;       ///< the format carries the whole table
  int sample_count = 0;
  double sample_period = 0.0, duration = 0.0;  ///< [s], from the metadata
  bool limits_checked = false;   ///< the format carries the joints: every sample was within the limits
  std::optional<ReplayReport> replay;  ///< with a problem file
  bool replay_failed = false;    ///< the tracked replay did not capture at T inside the window
  /// One line: why the replay failed, or why it was not possible (ccsds-aem); empty otherwise.
  std::string replay_message;
  /// The tracked replay's tracker log (trackerLogCsv, docs/flight.md §6); empty without a replay.
  std::string tracker_log_csv;
  std::optional<std::filesystem::path> tracker_log;  ///< where it was written (verify --out)
  std::optional<PilReport> pil;  ///< with --pil: the processor-in-the-loop flight (its log is tracker_log_csv)
  ExitCode exitCode() const { return replay_failed ? kExitReplay : kExitSuccess; }
};

/// Verifies the export `file` (a file, or a flight-c folder); with `problem`, replays it (file
/// comment); with `out` (which needs `problem`, else UsageError), writes out/tracker_log.csv
/// (OutputSet: checked before the replay, OutputError). With `pil` (a flight-c folder and `problem`,
/// else UsageError) the folder's example firmware also flies the plan on that emulated processor
/// (handoff/pil.hpp): its flight must capture as the host's does and agree with it (comparePil),
/// else replay_failed; tracker_log_csv is then the board's log. PilError when it cannot run. Throws as the file comment says, and
/// Error(kExitUsage) when `file` cannot be read.
VerifyReport verifyExport(const std::filesystem::path& file,
                          const std::optional<std::filesystem::path>& problem = std::nullopt,
                          const ProgressFn& progress = {},
                          const std::optional<std::filesystem::path>& out = std::nullopt,
                          const std::optional<PilTarget>& pil = std::nullopt);
/// The same for the bytes of an export; `file` names it in the report and the errors.
VerifyReport verifyExportBytes(const std::string& bytes, const std::string& file,
                               const std::optional<std::filesystem::path>& problem = std::nullopt,
                               const ProgressFn& progress = {});

/// The `verify --json` object (docs/commands.md "symdock verify"; the field names and their order
/// are a contract): status ("verified" or "replay_failed"), file, format, schema, schema_version,
/// problem, crc32, crc_checked, sample_count, sample_period, duration, limits_checked, replay,
/// tracker_log (the written path or null), pil (null without --pil).
Json verifyReportJson(const VerifyReport& report);

}  // namespace symdock
