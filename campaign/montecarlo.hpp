// symdock campaign — `montecarlo`: plans once on the nominal problem (sampling seed 1), then flies
// the plan's tracker (validatePlan) and the symmetric resolved-rate controller on dispersed TRUE
// chains, one per run (campaign/dispersions.hpp). The command: docs/commands.md; runs.csv,
// summary.json and the figures: docs/file-formats.md.
//
// A run is CAPTURED when |P_T - P_A| falls below control.capture_tolerance at a sample, and DOCKED
// when captured, with the certified clearance of the true chain >= 0, the joints within their limits
// (resolved-rate control) and the contact normal speed inside target.capture_speed.
// Row r depends only on (seed, r): campaign/runner.hpp (determinism).
#pragma once

#include "campaign/dispersions.hpp"
#include "campaign/runner.hpp"
#include "handoff/montecarlo_records.hpp"
#include "handoff/output_set.hpp"
#include "planner/flight_tracker.hpp"
#include "planner/plan.hpp"
#include "problems/problem.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace symdock {

inline constexpr std::size_t kMaxMontecarloRuns = 10000000;

struct MonteCarloOptions {
  std::string problem;       ///< the problem file (YAML)
  std::size_t runs = 100;    ///< dispersed runs, in [1, kMaxMontecarloRuns]
  Dispersions dispersions;   ///< the defaults, or loadDispersions(file)
  std::uint64_t seed = 1;    ///< seed of the draws: run r depends only on (seed, r)
  int jobs = 1;              ///< threads, in [1, kMaxCampaignJobs]
  /// A plan directory (`symdock plan --out`, robust or not) whose plan the campaign flies instead of
  /// planning the problem; its problem.yaml is the nominal problem (`problem` is then not read).
  std::string plan;
  /// Journal the finished runs into journal.dir/.journal, and with journal.resume continue the runs
  /// found there (campaign/journal.hpp; runCampaign). Needs the problem file (prepareMontecarlo(options)).
  JournalOptions journal;
};

/// The flown methods in column order: kMontecarloMethodNames (handoff/montecarlo_records.hpp).
const std::vector<std::string>& montecarloMethods();

/// A Monte Carlo campaign ready to run: the nominal problem and its plan.
struct MonteCarloCampaign {
  MonteCarloOptions options;
  DockingProblem nominal;
  PlanResult nominal_plan;  ///< status Planned, with its optimisation
  std::string problem_sha256;  ///< of the problem file's bytes; empty for a problem given in memory
  /// What the plan's tracker flies in every run: makeFlightPlanData of the nominal problem and plan
  /// (an export's sdf_plan), never the dispersed truth.
  FlightPlanData onboard;
  /// The plan directory flown (MonteCarloOptions::plan), empty when the campaign planned; and its
  /// robust certificate (plan.json's "robust"), null for a nominal plan.
  std::string plan_dir;
  nlohmann::ordered_json plan_robust;
  std::string plan_data_sha256;  ///< of the plan directory's plan_data.json (empty when planned)
  const Trajectory& trajectory() const { return nominal_plan.optimization->trajectory; }
};

/// With options.plan: reads the plan directory (readPlanDirectory) and flies its plan. Otherwise:
/// loads the problem and plans it (the problem's objective, sampling seed 1, validated with the
/// dispersions' drive). Throws UsageError (bad options), ProblemError (an invalid problem file),
/// and an Error whose code() is the exit code of the plan status when the nominal plan fails
/// (kExitInfeasibleTarget, kExitNoPath, kExitNlpFailed, kExitValidationFailed).
MonteCarloCampaign prepareMontecarlo(const MonteCarloOptions& options);
/// The same for a problem already loaded (options.problem is not read).
MonteCarloCampaign prepareMontecarlo(const MonteCarloOptions& options, DockingProblem nominal);

/// What decides the rows (campaign/journal.hpp): "montecarlo", the problem file's SHA-256, seed,
/// runs, the effective dispersions and runs.csv's header; with a plan directory also the SHA-256 of
/// its plan_data.json (plan_data_sha256).
CampaignIdentity montecarloIdentity(const MonteCarloCampaign& campaign);

/// The header of runs.csv for `nominal` (its link and joint counts set the drawn columns).
std::string montecarloHeader(const DockingProblem& nominal);
/// Run `r` (< options.runs): a function of (seed, r) alone, apart from its compute_time (a wall
/// clock). Thread-safe.
MonteCarloRun montecarloRun(const MonteCarloCampaign& campaign, std::size_t r);

/// The outcome of a Monte Carlo campaign: its runs and summary, on rank 0 only.
struct MonteCarloResult : CampaignOutcome {
  std::string problem_name;        ///< the nominal problem's name
  int links = 0;                   ///< the nominal chain's links (the runs' sizes)
  std::vector<MonteCarloRun> runs; ///< the runs done, by run index: the numbers as runs.csv prints them
  MonteCarloSummary summary;       ///< summary.json's content
  /// runs.csv's text.
  std::string csv() const { return runsCsv(runs, links); }
  /// summary.json's object (`symdock montecarlo --json` prints summaryJson().dump(2)).
  Json summaryJson() const { return montecarloSummaryJson(summary); }
};

/// The summary of `runs` of `campaign` (interrupted: a stop left runs unstarted).
MonteCarloSummary summariseMontecarlo(const MonteCarloCampaign& campaign, const std::vector<MonteCarloRun>& runs,
                                      bool interrupted);

/// Runs every run of `campaign` (runCampaign with options.jobs threads, and its journal) and
/// computes the summary from the rows. Throws UsageError for a journal without the problem file,
/// ResumeError for a journal of another campaign.
MonteCarloResult runMontecarlo(const MonteCarloCampaign& campaign, const CampaignControl& control = {});
/// prepareMontecarlo, then runMontecarlo.
MonteCarloResult montecarlo(const MonteCarloOptions& options, const CampaignControl& control = {});

/// Adds runs.csv, summary.json, hist_time.svg, hist_normal_speed.svg, hist_impulse.svg,
/// hist_clearance.svg and scatter_speed_impulse.svg to `out` and commits it (OutputError when a
/// file cannot be written); then, for a completed campaign with a journal, removes the journal.
/// Rank 0 only.
void writeMontecarloFiles(const MonteCarloResult& result, OutputSet& out);

}  // namespace symdock
