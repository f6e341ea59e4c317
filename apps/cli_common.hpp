// symdock CLI — shared plumbing: exit codes, atomic output files, error reporting, option
// validators, JSON number helpers.
#pragma once

#include "kinematics/types.hpp"
#include "planner/plan.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace symdock::cli {

/// Exit codes: stable, documented in the README. 0 only on success.
enum ExitCode : int {
  kExitSuccess = 0,
  kExitInternal = 1,         ///< unexpected error (a bug): please report
  kExitUsage = 2,            ///< bad command line
  kExitProblem = 3,          ///< invalid or unreadable problem file
  kExitOutput = 4,           ///< an output file or directory could not be written
  kExitInfeasibleTarget = 5, ///< the target is outside the workspace (simulate, plan)
  kExitSingular = 6,         ///< simulate: stopped by the singularity guard
  kExitTimeout = 7,          ///< simulate: time limit reached without capture
  kExitNoPath = 8,           ///< plan: no collision-free path found
  kExitNlpFailed = 9,        ///< plan: trajectory optimisation failed
  kExitValidationFailed = 10,///< plan: the optimised plan failed on the true dynamics
  kExitSolver = 11,          ///< a numerical solver (integrator) failed
  kExitCrc = 12,             ///< verify: CRC mismatch or corrupt export file (also a wrong schema version)
  kExitLimits = 13,          ///< export, verify: a sample beyond a joint, rate, acceleration or torque limit
  kExitReplay = 14,          ///< verify --problem: the replay misses the capture tolerance or window
};

using Json = nlohmann::ordered_json;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

/// An error the CLI reports as one line and maps to an exit code.
class CliError : public std::runtime_error {
 public:
  CliError(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

/// Writes `content` to `path` atomically: a temporary file in the same directory, then rename.
/// Nothing is left behind on failure. Throws CliError(kExitOutput) naming the path and the cause.
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);

/// Checks up front that `path` can be created (its directory exists and is writable), so that long
/// work does not run only to fail at the end. Throws CliError(kExitOutput).
void checkWritable(const std::filesystem::path& path);

/// The whole of `text` as a finite double, or nothing.
std::optional<double> finiteNumber(const std::string& text);
/// "X,Y" as a point; nothing unless both are finite numbers.
std::optional<Vec2> finitePoint(const std::string& text);

// CLI11 checks (Option::check): a bad value is a CLI::ValidationError, reported by main() as one
// line with exit code kExitUsage. The checks see the text before CLI11 converts it.
/// A decimal integer without sign or spaces that fits in 64 bits (CLI11 alone takes "-1", "0x10"
/// and reads "010" as octal). Use it with Option::transform: it drops leading zeros.
CLI::Validator decimalUnsigned();
/// A finite number > 0.
CLI::Validator positiveFinite();
/// "X,Y" with two finite numbers (finitePoint()).
CLI::Validator pointXY();
/// One of `names` (the library's spellings), listed in --help and in the error.
CLI::Validator oneOf(const std::vector<std::string>& names);
/// The spellings of --drive: toString(Drive) of every drive (parseDrive() reads them).
std::vector<std::string> driveNames();

/// The exit code of a plan status (0 only for Planned): plan and montecarlo's nominal plan.
int planExitCode(PlanStatus s);

/// Reports an error as one line on stderr ("<program>: error: ..."), and with --json also as
/// {"status": "error", "exit_code", "error"} on stdout; returns `code`. Both mains use it.
int reportError(const std::string& program, bool json, int code, const std::string& text);

/// `s` with its line breaks replaced by spaces: error reports stay one line.
std::string oneLine(std::string s);

/// Prints a progress line on stderr (stdout stays clean for --json).
void progress(const std::string& line);

/// Rounds a double for JSON output to `digits` significant digits (stable, readable numbers).
double roundSig(double v, int digits = 10);
/// A vector as a JSON array of roundSig(scale * v_i).
Json vecJson(const VecX& v, double scale = 1.0);
/// A planar point as [X, Y].
Json pointJson(const Vec2& p);

}  // namespace symdock::cli
