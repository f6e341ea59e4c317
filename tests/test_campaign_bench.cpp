// campaign/bench.hpp in process: the suite's expansion and its refusals (typed errors), the runs of
// a campaign, and a stop requested from the progress callback (the first runs, interrupted, the
// summary of those).
#include "campaign/bench.hpp"
#include "campaign/table.hpp"
#include "problems/errors.hpp"

#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace symdock;
namespace fs = std::filesystem;

namespace {

const std::string kSuite = SYMDOCK_PROBLEMS_DIR "/suite/";

/// A row without its last two cells (sampling_time, compute_time: wall clocks).
std::string withoutClocks(const std::string& row) {
  std::vector<std::string> c = splitCsv(row);
  c.resize(c.size() - 2);
  return joinCsv(c);
}

}  // namespace

TEST(CampaignBench, SuiteExpansionAndRefusals) {
  const fs::path d = symdock::testing::scratchDir("campaign", "suite");
  fs::create_directories(d / "empty");
  std::ofstream(d / "empty" / "notes.txt") << "not a problem";
  EXPECT_THROW(expandSuite({(d / "empty").string()}), UsageError);
  EXPECT_THROW(expandSuite({(d / "missing").string()}), UsageError);
  // A folder: its *.yaml files sorted by name; a file as it is, in argument order.
  fs::create_directories(d / "two");
  std::ofstream(d / "two" / "b.yaml") << "";
  std::ofstream(d / "two" / "a.yaml") << "";
  std::ofstream(d / "two" / "c.yml") << "";
  const std::vector<std::string> files = expandSuite({(d / "two").string(), kSuite + "t1_right_inner.yaml"});
  EXPECT_EQ(files, (std::vector<std::string>{(d / "two" / "a.yaml").string(), (d / "two" / "b.yaml").string(),
                                             kSuite + "t1_right_inner.yaml"}));
  // An invalid problem file: ProblemError before any run.
  std::ofstream(d / "bad.yaml") << "name: bad\n";
  BenchOptions o;
  o.suite = {kSuite + "t1_right_inner.yaml", (d / "bad.yaml").string()};
  EXPECT_THROW(prepareBench(o), ProblemError);
  o.suite = {kSuite + "t1_right_inner.yaml"};
  o.seeds = 0;
  EXPECT_THROW(prepareBench(o), UsageError);
  o.seeds = 1;
  o.jobs = kMaxCampaignJobs + 1;
  EXPECT_THROW(prepareBench(o), UsageError);
  fs::remove_all(d);
}

TEST(CampaignBench, RunsOfACampaign) {
  BenchOptions o;
  o.suite = {kSuite + "t1_right_inner.yaml", kSuite + "t1_noisy_sensor.yaml"};
  o.seeds = 2;
  const BenchCampaign c = prepareBench(o);
  ASSERT_EQ(c.problems.size(), 2u);
  // 3 controllers x 1 + 2 plans x 2 seeds; then with sensor noise 3 controllers x 2 + 2 plans x 2.
  ASSERT_EQ(c.runs.size(), 7u + 10u);
  EXPECT_EQ(c.runs[0].method, "symmetric");
  EXPECT_EQ(c.runs[3].method, "plan_time");
  EXPECT_EQ(c.runs[4].seed, 2u);
  EXPECT_EQ(c.runs[7].problem, 1u);
  EXPECT_EQ(c.runs[8].seed, 2u);  // the noisy problem's symmetric controller, noise seed 2
  EXPECT_EQ(splitCsv(benchHeader()).size(), 21u);
}

TEST(CampaignBench, StopAfterKRunsKeepsTheFirstK) {
  BenchOptions o;
  o.suite = {kSuite + "t1_right_inner.yaml"};
  o.seeds = 3;
  const BenchCampaign c = prepareBench(o);
  const std::size_t k = 2;  // the first two controller flights (no plan: quick)
  StopSource stop;
  CampaignControl control;
  control.stop = stop.token();
  control.progress = [&](const CampaignProgress& p) {
    if (p.done == k) stop.requestStop();
  };
  const BenchResult r = runBench(c, control);
  EXPECT_TRUE(r.interrupted);
  ASSERT_EQ(r.runs.size(), k);
  for (std::size_t i = 0; i < k; ++i) {
    EXPECT_EQ(withoutClocks(csvLine(r.runs[i])), withoutClocks(csvLine(benchRecord(c, i)))) << i;
    EXPECT_EQ(splitCsv(csvLine(r.runs[i])).size(), 21u);
    BenchRecord back;  // a row read back is the same record
    readCsvLine(csvLine(r.runs[i]), back);
    EXPECT_EQ(csvLine(back), csvLine(r.runs[i]));
    EXPECT_EQ(back.method, r.runs[i].method);
    EXPECT_EQ(back.docked, r.runs[i].docked);
  }
  EXPECT_EQ(splitCsv(benchHeader()).size(), 21u);
  EXPECT_EQ(r.summaryJson()["status"], "interrupted");
  EXPECT_EQ(r.summaryJson()["runs"], k);
  EXPECT_EQ(r.summaryJson()["planned_runs"], c.runs.size());
  EXPECT_EQ(r.summaryJson()["methods"]["symmetric"]["runs"], 1);
  EXPECT_EQ(r.summaryJson()["methods"]["semisymmetric"]["runs"], 1);
  EXPECT_FALSE(r.summaryJson()["methods"].contains("plan_time"));
  EXPECT_TRUE(r.summaryJson()["out"].is_null());
  // The files of the runs done: complete, every one.
  const fs::path d = symdock::testing::scratchDir("campaign", "bench_files");
  OutputSet out = OutputSet::directory((d / "out").string(), "results.csv");
  writeBenchFiles(r, out);
  EXPECT_EQ(symdock::testing::readFile(d / "out" / "results.csv"), r.csv());
  EXPECT_EQ(symdock::testing::readFile(d / "out" / "summary.md"), r.markdown);
  EXPECT_NE(symdock::testing::readFile(d / "out" / "summary.svg").find("</svg>"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "out" / "ompl_t1_right_inner.log"));
  fs::remove_all(d);
}

TEST(CampaignBench, RobustMethodIsOptInAndDocksWhenCertified) {
  BenchOptions o;
  o.suite = {SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml"};
  EXPECT_EQ(prepareBench(o).runs.size(), 5u);  // without robust: no plan_robust run
  o.robust = 0.997;
  const BenchCampaign c = prepareBench(o);
  ASSERT_EQ(c.runs.size(), 6u);
  ASSERT_EQ(c.runs[5].method, "plan_robust");
  const BenchRecord robust = benchRecord(c, 5);
  EXPECT_EQ(robust.status, "planned");  // certified
  EXPECT_TRUE(robust.docked);
  ASSERT_TRUE(robust.time && benchRecord(c, 3).time);
  EXPECT_GT(*robust.time, *benchRecord(c, 3).time);  // slower than plan_time: its margins
  const BenchResult r = runBench(c);
  EXPECT_EQ(r.summaryJson()["methods"]["plan_robust"]["docked"], 1);
  EXPECT_EQ(benchIdentity(c)["robust"], 0.997);
}
