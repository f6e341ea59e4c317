// symdock CLI — what the campaign commands (bench, montecarlo; also symdock-mpi) share on top of the
// campaign library: progress lines on stderr, Ctrl-C as a stop request, and the --out check.
#pragma once

#include "campaign/runner.hpp"
#include "handoff/output_set.hpp"
#include "problems/errors.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <optional>
#include <string>

namespace symdock::cli {

/// Prints "<label>: done/total runs, rate runs/s, elapsed, ETA" on stderr at most once every
/// `interval` seconds (0: after every run) and at the end, then "<label>: interrupted after k of n
/// runs" when stopped. "(rank r of n)" follows the label on more than one rank; ", R resumed from
/// the journal" ends the line when runs came from the journal (done and total count this session's
/// runs only).
ProgressCallback progressPrinter(const std::string& label, double interval = 1.0);

/// The --out and --resume options of a campaign command.
struct CampaignDirs {
  std::string out;     ///< --out DIR
  std::string resume;  ///< --resume DIR
  double progress_interval = 1.0;  ///< --progress-interval S
};

/// Adds --out (with `out_help`), --resume and --progress-interval to a campaign command.
void addCampaignDirOptions(CLI::App& sub, CampaignDirs& dirs, const std::string& out_help);

/// The output directory (--out, or --resume's when only that is given) and the journal options:
/// a journal in that directory whenever there is one, resumed with --resume (campaignDirectory).
/// Throws UsageError when --out and --resume name different directories.
CampaignDirectory journalOf(const CampaignDirs& dirs);

/// While it lives, SIGINT and SIGTERM request a stop on token() (the campaign finishes its running
/// runs and returns the rows done); the handler then restores the default action, so a second
/// signal ends the process at once (no output file is ever partial: they are written atomically).
/// One at a time (the handler serves the latest one).
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  StopToken token() const { return stop_.token(); }

 private:
  using Handler = void (*)(int);
  StopSource stop_;
  Handler old_int_, old_term_;
};

/// The --out directory of a campaign (campaignOutput: checked on rank 0, agreed by every rank);
/// none for an empty `out`.
std::optional<OutputSet> campaignOutputOf(const std::string& out, const std::string& probe_file, Distribution& distribution);

/// The exit code of a campaign that ran to its end or was stopped.
inline int campaignExitCode(const CampaignOutcome& outcome) { return outcome.interrupted ? kExitInterrupted : kExitSuccess; }

}  // namespace symdock::cli
