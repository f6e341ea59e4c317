// `symdock montecarlo PROBLEM --runs R [--dispersions FILE] [--seed S] [--jobs J] [--out DIR] [--json]`:
// the Monte Carlo campaign of campaign/montecarlo.hpp (the nominal plan's tracker and resolved-rate
// control on R dispersed true chains). Options, output and exit codes: docs/commands.md; the
// dispersion file: docs/file-formats.md.
#include "campaign_cli.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

#include "campaign/montecarlo.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

namespace symdock::cli {

namespace {

struct MonteCarloCommandOptions {
  std::string problem;
  std::string plan;
  std::size_t runs = 100;
  std::string dispersions;
  std::uint64_t seed = 1;
  int jobs = 1;
  CampaignDirs dirs;
};

void printText(const MonteCarloResult& result, const MonteCarloCampaign& campaign, const std::optional<OutputSet>& out) {
  const MonteCarloSummary& s = result.summary;
  std::cout << fmt::format("symdock montecarlo: {} ({}), {} runs, seed {}\n", result.problem_name, campaign.options.problem,
                           result.runs.size(), campaign.options.seed);
  std::cout << fmt::format("  nominal plan  {} objective, T = {:.4f} s{}\n", toString(campaign.nominal_plan.objective),
                           campaign.trajectory().duration(),
                           campaign.plan_dir.empty() ? std::string() : fmt::format(" (the plan of {})", campaign.plan_dir));
  auto pv = [](double x) { return std::isfinite(x) ? fmt::format("{:.4g}", roundSig(x)) : std::string("-"); };
  for (std::size_t k = 0; k < kMontecarloMethods; ++k) {
    const MethodSummary& m = s.methods[k];
    std::cout << fmt::format("  {:<13} captured {:.1f} % (sensed), {:.1f} % (true), docked {:.2f} % [{:.2f}, {:.2f}] (95 % "
                             "Wilson); time p50 {} s, p95 {} s; v_n p50 {} m/s; min clearance {} m\n",
                             kMontecarloMethodNames[k], 100.0 * roundSig(m.captured.rate), 100.0 * roundSig(m.true_captured.rate),
                             100.0 * roundSig(m.docked.rate), 100.0 * roundSig(m.docked.low), 100.0 * roundSig(m.docked.high),
                             pv(m.time.p50), pv(m.time.p95), pv(m.normal_speed.p50), pv(m.min_clearance.min));
  }
  if (out) std::cout << fmt::format("  output        {}\n", out->dir().string());
}

int runMonteCarloCommand(const MonteCarloCommandOptions& opt, bool json, Distribution& dist) {
  const auto [out_dir, journal] = journalOf(opt.dirs);
  std::optional<OutputSet> out = campaignOutputOf(out_dir, "runs.csv", dist);
  MonteCarloOptions mo;
  mo.journal = journal;
  if (opt.problem.empty() == opt.plan.empty()) {
    throw UsageError("montecarlo: give either PROBLEM (plan it) or --plan DIR (fly a saved plan), not both or neither");
  }
  mo.problem = opt.problem;
  mo.plan = opt.plan;
  mo.runs = opt.runs;
  if (!opt.dispersions.empty()) mo.dispersions = loadDispersions(opt.dispersions);
  mo.seed = opt.seed;
  mo.jobs = opt.jobs;
  const MonteCarloCampaign campaign = prepareMontecarlo(mo);  // every rank plans: deterministic, nothing to broadcast
  if (dist.rank() == 0) {
    progress(fmt::format("symdock montecarlo: nominal {} plan T = {:.4f} s; {} dispersed runs, seed {}, {} job{} x {}",
                         toString(campaign.nominal_plan.objective), campaign.trajectory().duration(), mo.runs, mo.seed,
                         mo.jobs, mo.jobs == 1 ? "" : "s", dist.name()));
  }
  MonteCarloResult result;
  {
    const StopOnSignal stop;
    result = runMontecarlo(campaign, {progressPrinter("symdock montecarlo", opt.dirs.progress_interval), stop.token(), &dist});
  }
  if (!result.root) return campaignExitCode(result);
  if (out) writeMontecarloFiles(result, *out);
  if (json) {
    std::cout << result.summaryJson().dump(2) << '\n';
  } else {
    printText(result, campaign, out);
  }
  return campaignExitCode(result);
}

}  // namespace

void addMontecarloCommand(CLI::App& app, Command& command, Distribution& dist) {
  auto opt = std::make_shared<MonteCarloCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "montecarlo", "Monte Carlo campaign: the nominal plan's tracker and resolved-rate control on dispersed true chains");
  sub->add_option("problem", opt->problem, "Problem file (YAML): plan it and fly that plan (or give --plan)");
  sub->add_option("--plan", opt->plan,
                  "Fly the plan of this plan directory (`symdock plan --out`, robust or not) instead of planning; its "
                  "problem.yaml is the nominal problem");
  sub->add_option("--runs", opt->runs, fmt::format("Dispersed runs R in [1, {}]", kMaxMontecarloRuns))
      ->required()
      ->transform(decimalUnsigned())
      ->check(CLI::Range(std::size_t{1}, kMaxMontecarloRuns));
  sub->add_option("--dispersions", opt->dispersions, "Dispersion file (YAML; docs/file-formats.md)");
  sub->add_option("--seed", opt->seed, "Seed of the draws (default 1): run r depends only on (seed, r)")->transform(decimalUnsigned());
  sub->add_option("--jobs", opt->jobs, fmt::format("Threads J in [1, {}] (default 1)", kMaxCampaignJobs))
      ->transform(decimalUnsigned())
      ->check(CLI::Range(1, kMaxCampaignJobs));
  addCampaignDirOptions(*sub, opt->dirs, "Write runs.csv, summary.json and the SVG histograms and scatter into this directory");
  sub->add_flag("--json", command.json, "Print summary.json on stdout");
  command.app = sub;
  command.run = [opt, &command, &dist] { return runMonteCarloCommand(*opt, command.json, dist); };
}

}  // namespace symdock::cli
