// symdock campaign — `bench`: planned docking against resolved-rate control over a suite of problem
// files. The command and its options: docs/commands.md; results.csv, summary.md, summary.svg and the
// OMPL benchmark logs: docs/file-formats.md.
//
// Runs, for every problem (in suite order, folders expanded to their *.yaml files by name):
//   symmetric, semisymmetric, conventional  the resolved-rate controllers (dynamics/controllers.hpp)
//                                           flown on the true chain from the problem's start, blind
//                                           to obstacles and joint limits, one run, or `seeds` when
//                                           the problem has sensor noise (noise seed 1..seeds);
//   plan_time, plan_impact                  plan() with each objective and its validation flight,
//                                           sampling seed 1..seeds (and noise seed = the same seed);
//   plan_robust (BenchOptions::robust)      planRobust (campaign/robust.hpp) with the problem's
//                                           objective: docked when certified.
// Drive: torque (the joint servos, saturating at max_torque) when the problem has
// structure.joints.max_torque, kinematic otherwise, for every method.
// A run DOCKS when it captures collision-free (certified clearance of the true chain >= 0), with
// its joints within their limits and its contact normal speed inside target.capture_speed; for the
// planner that is status "planned". Rows and summaries: campaign/runner.hpp (determinism).
#pragma once

#include "campaign/runner.hpp"
#include "handoff/bench_records.hpp"
#include "handoff/output_set.hpp"
#include "problems/problem.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

inline constexpr int kMaxBenchSeeds = 100000;

struct BenchOptions {
  std::vector<std::string> suite;  ///< problem files and folders of *.yaml files
  int seeds = 1;                   ///< seeds of the randomised runs, in [1, kMaxBenchSeeds]
  int jobs = 1;                    ///< threads, in [1, kMaxCampaignJobs]
  /// Also the method plan_robust: the problem's objective planned robust at this docked rate
  /// (campaign/robust.hpp planRobust, the default dispersions, certificate seed = the run's seed);
  /// it docks when certified. None: not run.
  std::optional<double> robust;
  /// Journal the finished runs into journal.dir/.journal, and with journal.resume continue the runs
  /// found there (campaign/journal.hpp; runCampaign).
  JournalOptions journal;
};

/// The methods in table order: the three resolved-rate controllers, then plan_time, plan_impact and
/// plan_robust (run only with BenchOptions::robust).
const std::vector<std::string>& benchMethods();
/// A planner method (plan_time, plan_impact, plan_robust).
bool isPlanMethod(const std::string& method);

/// The problem files of suite arguments: a file as is, a folder's *.yaml files sorted by name (not
/// recursive). Throws UsageError for a missing path or a folder without *.yaml files.
std::vector<std::string> expandSuite(const std::vector<std::string>& args);

/// One run of a bench campaign.
struct BenchRun {
  std::size_t problem = 0;  ///< index into BenchCampaign::problems
  std::string method;       ///< one of benchMethods()
  std::uint64_t seed = 1;   ///< sampling seed (plans) and noise seed
};

/// A bench campaign with its problems loaded and checked, and its runs in index order: per problem,
/// per method, per seed.
struct BenchCampaign {
  BenchOptions options;
  std::vector<std::string> files;         ///< expandSuite(options.suite)
  std::vector<DockingProblem> problems;   ///< one per file
  std::vector<std::string> sha256;        ///< of each file's bytes
  std::vector<BenchRun> runs;
};

/// Expands the suite and loads every problem before any run. Throws UsageError (bad options, a
/// missing path, an empty folder) and ProblemError (an invalid problem file).
BenchCampaign prepareBench(const BenchOptions& options);

/// What decides the rows (campaign/journal.hpp): "bench", each problem file's SHA-256 in suite
/// order, seeds, the run count and results.csv's header.
CampaignIdentity benchIdentity(const BenchCampaign& campaign);

/// The header of results.csv (21 columns).
const std::string& benchHeader();
/// Run `index` (< runs.size()): a function of the campaign and the index alone, apart from its
/// compute_time and sampling_time (wall clocks). Thread-safe.
BenchRecord benchRecord(const BenchCampaign& campaign, std::size_t index);

/// The outcome of a bench campaign: its runs and summaries, on rank 0 only.
struct BenchResult : CampaignOutcome {
  std::size_t problems = 0;        ///< problems of the campaign
  std::vector<BenchRecord> runs;   ///< the runs done, by index: the numbers as results.csv prints them
  /// results.csv's text.
  std::string csv() const { return resultsCsv(runs); }
  BenchSummary summary;            ///< `symdock bench --json`'s content (out set by whoever writes the files)
  /// `symdock bench --json`'s object.
  Json summaryJson() const { return benchSummaryJson(summary); }
  std::string markdown;            ///< summary.md
};

/// Runs every run of `campaign` (runCampaign with options.jobs threads, and its journal) and
/// computes the summaries from the rows. Throws ResumeError for a journal of another campaign.
BenchResult runBench(const BenchCampaign& campaign, const CampaignControl& control = {});
/// prepareBench, then runBench.
BenchResult bench(const BenchOptions& options, const CampaignControl& control = {});

/// Adds results.csv, summary.md, summary.svg and one ompl_<problem>.log (the sampling stage of the
/// plan_time runs as an OMPL benchmark log, ompl_benchmark_statistics' input) per problem to `out`
/// and commits it (OutputError when a file cannot be written); then, for a completed campaign with
/// a journal, removes the journal. Rank 0 only.
void writeBenchFiles(const BenchResult& result, OutputSet& out);

}  // namespace symdock
