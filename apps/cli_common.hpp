// symdock CLI — shared plumbing: option validators, exit codes of plan statuses, error reporting,
// progress lines. The JSON reports and their number helpers (Json, roundSig, vecJson, pointJson)
// are the handoff library's (handoff/json_numbers.hpp).
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/output_set.hpp"
#include "kinematics/types.hpp"
#include "problems/errors.hpp"
#include "planner/plan.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <filesystem>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace symdock::cli {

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

/// Reports an error as one line on stderr ("<program>: error: ..."), and with --json also as
/// {"status": "error", "exit_code", "error"} on stdout; returns `code`. Both mains use it.
int reportError(const std::string& program, bool json, int code, const std::string& text);

/// The exit codes for --help: one line per row of SYMDOCK_EXIT_CODES (problems/errors.hpp),
/// "  <code>  <name>: <description>", under "Exit codes (docs/exit-codes.md):".
std::string exitCodeHelp();

/// `s` with its line breaks replaced by spaces: error reports stay one line.
std::string oneLine(std::string s);

/// Prints a progress line on stderr (stdout stays clean for --json).
void progress(const std::string& line);

/// While it lives, SIGINT and SIGTERM set flag(), the stop flag of a command's Deadline
/// (problems/deadline.hpp: plan, simulate), whose running stage then ends at its next check with
/// InterruptedError (exit 15, nothing written); the handler then restores the default action, so a
/// second signal ends the process at once. One at a time.
class InterruptOnSignal {
 public:
  InterruptOnSignal();
  ~InterruptOnSignal();
  InterruptOnSignal(const InterruptOnSignal&) = delete;
  InterruptOnSignal& operator=(const InterruptOnSignal&) = delete;
  const std::atomic<bool>* flag() const;

 private:
  using Handler = void (*)(int);
  Handler old_int_, old_term_;
};

}  // namespace symdock::cli
