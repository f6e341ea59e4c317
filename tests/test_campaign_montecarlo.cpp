// campaign/montecarlo.hpp in process, on Table 1 (problems/matunaga_four_link.yaml): the same rows
// for one and two threads, a stop requested from the progress callback after k runs (the first k
// runs, interrupted, the summary of those), the summary against the rows, and the output files.
#include "campaign/montecarlo.hpp"
#include "campaign/table.hpp"
#include "problems/errors.hpp"

#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

using namespace symdock;
namespace fs = std::filesystem;

namespace {

/// The row without its last cell (compute_time, a wall clock).
std::string dropLast(const std::string& row) { return row.substr(0, row.rfind(',')); }

class CampaignMontecarlo : public ::testing::Test {
 protected:
  /// One nominal plan for every test (prepareMontecarlo plans; the runs use it read-only).
  static void SetUpTestSuite() {
    MonteCarloOptions o;
    o.problem = SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml";
    o.runs = 10;
    o.seed = 3;
    campaign_ = std::make_unique<MonteCarloCampaign>(prepareMontecarlo(o));
  }
  static void TearDownTestSuite() { campaign_.reset(); }
  static MonteCarloCampaign withJobs(int jobs) {
    MonteCarloCampaign c = *campaign_;
    c.options.jobs = jobs;
    return c;
  }
  static std::unique_ptr<MonteCarloCampaign> campaign_;
};

std::unique_ptr<MonteCarloCampaign> CampaignMontecarlo::campaign_;

}  // namespace

TEST_F(CampaignMontecarlo, SameRowsForOneAndTwoThreads) {
  const MonteCarloResult one = runMontecarlo(withJobs(1));
  const MonteCarloResult two = runMontecarlo(withJobs(2));
  ASSERT_EQ(one.rows.size(), 10u);
  ASSERT_EQ(two.rows.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(dropLast(one.rows[i]), dropLast(two.rows[i])) << i;
    EXPECT_EQ(splitCsv(one.rows[i]).front(), std::to_string(i));  // the run column
  }
  EXPECT_EQ(one.header, montecarloHeader(campaign_->nominal));
  EXPECT_EQ(one.summary, two.summary);  // from the rows' text, compute times excluded
  EXPECT_FALSE(one.interrupted);
  EXPECT_EQ(one.summary["status"], "completed");
  EXPECT_EQ(one.summary["runs"], 10);
  // A row is a function of (seed, r): run 4 alone gives run 4's row.
  EXPECT_EQ(dropLast(montecarloRow(*campaign_, 4)), dropLast(one.rows[4]));
}

TEST_F(CampaignMontecarlo, StopAfterKRunsKeepsTheFirstK) {
  const std::size_t k = 3;
  StopSource stop;
  CampaignControl control;
  control.stop = stop.token();
  control.progress = [&](const CampaignProgress& p) {
    if (p.done == k) stop.requestStop();
  };
  const MonteCarloResult r = runMontecarlo(withJobs(1), control);
  EXPECT_TRUE(r.interrupted);
  ASSERT_EQ(r.rows.size(), k);
  EXPECT_EQ(r.index, (std::vector<std::size_t>{0, 1, 2}));
  for (std::size_t i = 0; i < k; ++i) EXPECT_EQ(dropLast(r.rows[i]), dropLast(montecarloRow(*campaign_, i))) << i;
  EXPECT_EQ(r.summary["status"], "interrupted");
  EXPECT_EQ(r.summary["runs"], k);
  EXPECT_EQ(r.summary["requested_runs"], 10);
  EXPECT_EQ(r.planned, 10u);
}

TEST_F(CampaignMontecarlo, SummaryCountsTheRows) {
  const MonteCarloResult r = runMontecarlo(withJobs(2));
  const CsvTable t(r.header, r.rows);
  for (const std::string& m : montecarloMethods()) {
    std::size_t captured = 0, docked = 0;
    for (std::size_t i = 0; i < t.rows(); ++i) {
      captured += t.text(i, m + "_captured") == "1";
      docked += t.text(i, m + "_docked") == "1";
    }
    EXPECT_EQ(r.summary["methods"][m]["captured"], captured) << m;
    EXPECT_EQ(r.summary["methods"][m]["docked"], docked) << m;
  }
  EXPECT_EQ(r.summary["seed"], 3);
  EXPECT_EQ(r.summary["problem"], campaign_->nominal.name);
  EXPECT_EQ(r.summary["dispersions"], dispersionsJson(Dispersions{}));
}

TEST_F(CampaignMontecarlo, WritesTheFiles) {
  MonteCarloCampaign c = withJobs(2);
  c.options.runs = 3;
  const MonteCarloResult r = runMontecarlo(c);
  const fs::path d = symdock::testing::scratchDir("campaign", "montecarlo_files");
  OutputSet out = OutputSet::directory((d / "out").string(), "runs.csv");
  writeMontecarloFiles(r, out);
  EXPECT_EQ(symdock::testing::readFile(d / "out" / "runs.csv"), r.csv());
  EXPECT_EQ(symdock::testing::readFile(d / "out" / "summary.json"), r.summary.dump(2) + "\n");
  for (const char* svg : {"hist_time.svg", "hist_normal_speed.svg", "hist_impulse.svg", "hist_clearance.svg",
                          "scatter_speed_impulse.svg"}) {
    EXPECT_NE(symdock::testing::readFile(d / "out" / svg).find("</svg>"), std::string::npos) << svg;
  }
  fs::remove_all(d);
}

TEST(CampaignMontecarloOptions, Refusals) {
  MonteCarloOptions o;
  o.problem = SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml";
  o.runs = 0;
  EXPECT_THROW(prepareMontecarlo(o), UsageError);
  o.runs = 2;
  o.jobs = 0;
  EXPECT_THROW(prepareMontecarlo(o), UsageError);
  o.jobs = 1;
  o.problem = SYMDOCK_PROBLEMS_DIR "/no_such_problem.yaml";
  EXPECT_THROW(prepareMontecarlo(o), ProblemError);
}
