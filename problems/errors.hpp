// symdock — the errors every library throws and the exit code of each cause (docs/exit-codes.md).
//
// A caller's mistake or an expected failure of the environment (a bad file, an unwritable path, a
// corrupt export) is a typed exception derived from Error; its code() is the exit code the CLI
// returns for it and the Python module's `exit_code`. Outcomes that are results rather than errors
// (no path found, the NLP did not converge, the flight missed the target) come back as statuses.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace symdock {

/// The exit codes of every symdock command, 0 only on success. Stable: scripts depend on them.
enum ExitCode : int {
  kExitSuccess = 0,
  kExitInternal = 1,          ///< unexpected error (a bug)
  kExitUsage = 2,             ///< bad command line or argument
  kExitProblem = 3,           ///< invalid or unreadable problem (or dispersion) file
  kExitOutput = 4,            ///< an output file or directory could not be written
  kExitInfeasibleTarget = 5,  ///< the target is outside the workspace, or no goal posture exists
  kExitSingular = 6,          ///< simulate: stopped by the singularity guard
  kExitTimeout = 7,           ///< simulate: time limit reached without capture
  kExitNoPath = 8,            ///< plan: no collision-free path found
  kExitNlpFailed = 9,         ///< plan: trajectory optimisation failed
  kExitValidationFailed = 10, ///< plan: the optimised plan failed on the true dynamics
  kExitSolver = 11,           ///< a numerical solver (integrator) failed
  kExitCrc = 12,              ///< verify: CRC mismatch, corrupt file or wrong schema version
  kExitLimits = 13,           ///< export, verify: a sample beyond a joint, rate, acceleration or torque limit
  kExitReplay = 14,           ///< verify --problem: the replay misses the capture tolerance or window
  kExitInterrupted = 15,      ///< a campaign stopped early (signal or stop request); its files hold the runs done
  kExitResumeMismatch = 16,   ///< a campaign's --resume found the journal of another campaign
  kExitBudget = 17,           ///< simulate, plan: the command's --max-seconds budget ended first (no output written)
  kExitNotCertified = 18,     ///< plan --robust: no plan within the budget proved the required docked rate
  kExitPil = 19,              ///< verify --pil: the processor-in-the-loop flight could not run (tool, build, emulator)
};

/// `bytes` as valid UTF-8 on one line: every byte that is not part of a well-formed UTF-8 sequence,
/// and every control character (line breaks included), is written as \xNN. Error messages that
/// quote file content go through it.
std::string printable(std::string_view bytes);

/// The base of symdock's typed errors. what() is one printable line (printable()).
class Error : public std::runtime_error {
 public:
  Error(ExitCode code, std::string_view message);
  ExitCode code() const noexcept { return code_; }

 private:
  ExitCode code_;
};

/// A bad argument given by the user through a front end (an unknown format, a rate <= 0, a path
/// that is not a plan directory).
class UsageError : public Error {
 public:
  explicit UsageError(std::string_view message) : Error(kExitUsage, message) {}
};

/// An invalid or unreadable input file: "<file>: <field.path>: <reason>", e.g.
/// "problems/x.yaml: structure.links[2].mass: must be > 0, got -1".
class ProblemError : public Error {
 public:
  ProblemError(const std::string& file, const std::string& field, const std::string& reason);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }  ///< e.g. "structure.links[2].mass"
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, field_, reason_;
};

/// An output file or directory that cannot be written (nothing partial is left behind).
class OutputError : public Error {
 public:
  explicit OutputError(std::string_view message) : Error(kExitOutput, message) {}
};

/// A numerical solver failed (the integrator, or a solver's set-up).
class SolverError : public Error {
 public:
  explicit SolverError(std::string_view message) : Error(kExitSolver, message) {}
};

/// A file that is corrupt or not what it claims: a CRC mismatch, a wrong schema or version, a
/// malformed table.
class CorruptError : public Error {
 public:
  explicit CorruptError(std::string_view message) : Error(kExitCrc, message) {}
};

/// A sample beyond a joint, rate, acceleration or torque limit.
class LimitsError : public Error {
 public:
  explicit LimitsError(std::string_view message) : Error(kExitLimits, message) {}
};

/// A replay of an export on the true dynamics that misses the capture tolerance or window.
class ReplayError : public Error {
 public:
  explicit ReplayError(std::string_view message) : Error(kExitReplay, message) {}
};

/// A command's own budget (Deadline, `--max-seconds`) ended before its work did: the message names
/// the budget and the stage that was running. Nothing is written.
class BudgetError : public Error {
 public:
  explicit BudgetError(std::string_view message) : Error(kExitBudget, message) {}
};

/// A broken invariant that the caller cannot fix (a bug).
class InternalError : public Error {
 public:
  explicit InternalError(std::string_view message) : Error(kExitInternal, message) {}
};

}  // namespace symdock
