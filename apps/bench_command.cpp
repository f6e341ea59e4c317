// `symdock bench SUITE... [--seeds K] [--jobs J] [--out DIR] [--json]`: the benchmark campaign of
// campaign/bench.hpp (planned docking against resolved-rate control over a suite of problem files).
// Options, output and exit codes: docs/commands.md.
#include "campaign_cli.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

#include "campaign/bench.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>

namespace symdock::cli {

namespace {

struct BenchCommandOptions {
  BenchOptions bench;
  CampaignDirs dirs;
};

int runBenchCommand(const BenchCommandOptions& opt, bool json, Distribution& dist) {
  const auto [out_dir, journal] = journalOf(opt.dirs);
  std::optional<OutputSet> out = campaignOutputOf(out_dir, "results.csv", dist);
  BenchOptions bo = opt.bench;
  bo.journal = journal;
  const BenchCampaign campaign = prepareBench(bo);
  if (dist.rank() == 0) {
    progress(fmt::format("symdock bench: {} problems, {} runs, {} job{} x {}", campaign.problems.size(), campaign.runs.size(),
                         opt.bench.jobs, opt.bench.jobs == 1 ? "" : "s", dist.name()));
  }
  BenchResult result;
  {
    const StopOnSignal stop;
    result = runBench(campaign, {progressPrinter("symdock bench", opt.dirs.progress_interval), stop.token(), &dist});
  }
  if (!result.root) return campaignExitCode(result);
  if (out) {
    writeBenchFiles(result, *out);
    result.summary.out = out->dir().string();
  }
  if (json) {
    std::cout << result.summaryJson().dump(2) << '\n';
  } else {
    const std::string& md = result.markdown;
    std::cout << md.substr(0, md.find("\n## Problems where"));
    std::cout << fmt::format("\n{} runs in {:.1f} s wall clock{}\n", result.runs.size(), result.wall_time,
                             out ? fmt::format(", output {}", out->dir().string()) : "");
  }
  return campaignExitCode(result);
}

}  // namespace

void addBenchCommand(CLI::App& app, Command& command, Distribution& dist) {
  auto opt = std::make_shared<BenchCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "bench", "Benchmark campaign: resolved-rate controllers and both planner objectives over a suite of problems");
  sub->add_option("suite", opt->bench.suite, "Problem files or folders of *.yaml files")->required();
  sub->add_option("--seeds", opt->bench.seeds, fmt::format("Seeds K in [1, {}] for the randomised runs (default 1)", kMaxBenchSeeds))
      ->transform(decimalUnsigned())
      ->check(CLI::Range(1, kMaxBenchSeeds));
  sub->add_option("--jobs", opt->bench.jobs, fmt::format("Threads J in [1, {}] (default 1)", kMaxCampaignJobs))
      ->transform(decimalUnsigned())
      ->check(CLI::Range(1, kMaxCampaignJobs));
  sub->add_option("--robust", opt->bench.robust,
                  "P: also the method plan_robust, each problem planned robust at docked rate P (plan --robust P; "
                  "docked when certified)")
      ->check(CLI::Range(0.5, 0.9999));
  addCampaignDirOptions(*sub, opt->dirs,
                        "Write results.csv, summary.md, summary.svg and ompl_<problem>.log (OMPL benchmark logs) into this directory");
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  command.app = sub;
  command.run = [opt, &command, &dist] { return runBenchCommand(*opt, command.json, dist); };
}

}  // namespace symdock::cli
