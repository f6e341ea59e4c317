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

/// The one table of exit codes (docs/exit-codes.md): X(code, enumerator, name, Python class,
/// description) per code. `name` is a stable identifier; the Python class is the symdock.Error
/// subclass the Python module raises for the code ("": none of its own, the outcomes that are
/// statuses, or codes of commands Python does not run); the description is one line. The enum
/// below, the Python module's exception classes (symdock/__init__.py builds them from
/// kExitCodes) and the documentation's tables (checked by python/tests/test_package.py) come from
/// it. Stable: scripts depend on the codes.
#define SYMDOCK_EXIT_CODES(X) \
  X(0, kExitSuccess, "success", "", "success") \
  X(1, kExitInternal, "internal", "InternalError", "an unexpected error (a bug)") \
  X(2, kExitUsage, "usage", "UsageError", "a bad command line or argument") \
  X(3, kExitProblem, "problem", "ProblemError", "an invalid or unreadable problem, plan directory or dispersion file") \
  X(4, kExitOutput, "output", "OutputError", "an output file or directory could not be written") \
  X(5, kExitInfeasibleTarget, "infeasible_target", "", \
    "plan: the target is outside the workspace, or no goal posture exists") \
  X(6, kExitSingular, "singular", "", "simulate: stopped by the singularity guard") \
  X(7, kExitTimeout, "timeout", "", "simulate: time limit reached without capture") \
  X(8, kExitNoPath, "no_path", "", "plan: no collision-free path found") \
  X(9, kExitNlpFailed, "nlp_failed", "", "plan: trajectory optimisation failed") \
  X(10, kExitValidationFailed, "validation_failed", "", "plan: the optimised plan failed on the true dynamics") \
  X(11, kExitSolver, "solver", "SolverError", "a numerical solver (the integrator) failed") \
  X(12, kExitCrc, "corrupt", "CorruptError", \
    "a corrupt file: CRC mismatch, wrong schema or version, malformed content, a corrupt journal") \
  X(13, kExitLimits, "limits", "LimitsError", "a sample beyond a joint, rate, acceleration or torque limit") \
  X(14, kExitReplay, "replay", "ReplayError", "verify --problem: the replay misses the capture tolerance or window") \
  X(15, kExitInterrupted, "interrupted", "InterruptedError", \
    "stopped early by Ctrl-C or SIGTERM (plan, simulate: nothing written; a campaign's files hold the runs done)") \
  X(16, kExitResumeMismatch, "resume_mismatch", "ResumeError", "a campaign's --resume found the journal of another campaign") \
  X(17, kExitBudget, "budget", "BudgetError", "simulate, plan: the --max-seconds budget ended first (no output written)") \
  X(18, kExitNotCertified, "not_certified", "", \
    "plan --robust: no plan within the budget proved the required docked rate") \
  X(19, kExitPil, "pil", "", "verify --pil: the processor-in-the-loop flight could not run (tool, build, emulator)") \
  X(20, kExitModule, "module", "", \
    "a run-time module of symdock (the OMPL or Ipopt module) or libcrypto could not be loaded: a broken installation")

/// The exit codes of every symdock command, 0 only on success (SYMDOCK_EXIT_CODES).
enum ExitCode : int {
#define SYMDOCK_EXIT_ENUMERATOR(code, id, name, python_class, description) id = code,
  SYMDOCK_EXIT_CODES(SYMDOCK_EXIT_ENUMERATOR)
#undef SYMDOCK_EXIT_ENUMERATOR
};

/// One row of SYMDOCK_EXIT_CODES.
struct ExitCodeInfo {
  ExitCode code;
  const char* name;          ///< a stable identifier, e.g. "budget"
  const char* python_class;  ///< the symdock.Error subclass of the Python module, "" for none
  const char* description;   ///< one line
};

/// Every exit code, in increasing order (kExitCodes[c].code == c).
inline constexpr ExitCodeInfo kExitCodes[] = {
#define SYMDOCK_EXIT_ROW(code, id, name, python_class, description) ExitCodeInfo{id, name, python_class, description},
    SYMDOCK_EXIT_CODES(SYMDOCK_EXIT_ROW)
#undef SYMDOCK_EXIT_ROW
};
static_assert([] {
  int c = 0;
  for (const ExitCodeInfo& e : kExitCodes) {
    if (e.code != c++) return false;
  }
  return true;
}(), "SYMDOCK_EXIT_CODES: the codes are 0, 1, 2, ... in order");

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

/// A stop request (Ctrl-C or SIGTERM, or Python's KeyboardInterrupt) ended a command before its
/// work did: a Deadline's stop flag (problems/deadline.hpp). The message names the stage. Nothing
/// is written.
class InterruptedError : public Error {
 public:
  explicit InterruptedError(std::string_view message) : Error(kExitInterrupted, message) {}
};

/// A broken invariant that the caller cannot fix (a bug).
class InternalError : public Error {
 public:
  explicit InternalError(std::string_view message) : Error(kExitInternal, message) {}
};

}  // namespace symdock
