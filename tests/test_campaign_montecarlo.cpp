// campaign/montecarlo.hpp in process, on Table 1 (problems/matunaga_four_link.yaml): the same rows
// for one and two threads, a stop requested from the progress callback after k runs (the first k
// runs, interrupted, the summary of those), the summary against the rows, and the output files.
#include "campaign/montecarlo.hpp"
#include "campaign/table.hpp"
#include "handoff/json_numbers.hpp"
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
  ASSERT_EQ(one.runs.size(), 10u);
  ASSERT_EQ(two.runs.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(dropLast(csvLine(one.runs[i])), dropLast(csvLine(two.runs[i]))) << i;
    EXPECT_EQ(one.runs[i].run, i);
  }
  EXPECT_EQ(splitCsv(one.csv()).size(), splitCsv(montecarloHeader(campaign_->nominal)).size() * 11 - 10);  // 11 lines
  EXPECT_EQ(one.csv().substr(0, one.csv().find('\n')), montecarloHeader(campaign_->nominal));
  EXPECT_EQ(one.summaryJson(), two.summaryJson());  // from the runs as printed, compute times excluded
  EXPECT_FALSE(one.interrupted);
  EXPECT_EQ(one.summaryJson()["status"], "completed");
  EXPECT_EQ(one.summaryJson()["runs"], 10);
  // A row is a function of (seed, r): run 4 alone gives run 4's row.
  EXPECT_EQ(dropLast(csvLine(montecarloRun(*campaign_, 4))), dropLast(csvLine(one.runs[4])));
}

TEST_F(CampaignMontecarlo, ARunReadBackFromItsLineIsTheSameRecord) {
  const MonteCarloRun run = montecarloRun(*campaign_, 2);
  MonteCarloRun back = MonteCarloRun::sized(campaign_->nominal.chain.numLinks());
  readCsvLine(csvLine(run), back);
  EXPECT_EQ(csvLine(back), csvLine(run));
  EXPECT_EQ(back.run, 2u);
  EXPECT_EQ(back.draw.noise_seed, run.draw.noise_seed);  // a 64-bit seed, not a double
  EXPECT_EQ(back.draw.jitter_seed, run.draw.jitter_seed);
  EXPECT_EQ(back.flights[0].status, run.flights[0].status);
  EXPECT_EQ(back.flights[0].captured, run.flights[0].captured);
  EXPECT_FALSE(back.flights[0].peak_rate_change.has_value());  // the plan honours max_accel: not measured
  ASSERT_TRUE(back.flights[1].peak_rate_change.has_value());
  EXPECT_NEAR(*back.flights[1].peak_rate_change, *run.flights[1].peak_rate_change, 1e-9 * *run.flights[1].peak_rate_change);
  EXPECT_NEAR(back.flights[1].time, run.flights[1].time, 1e-9 * run.flights[1].time);
  // The columns a front end gets are the fields, by name, in column order.
  const std::vector<RecordColumn> cols = recordColumns(std::vector<MonteCarloRun>{run, back}, back);
  const std::vector<std::string> header = splitCsv(montecarloHeader(campaign_->nominal));
  ASSERT_EQ(cols.size(), header.size());
  for (std::size_t c = 0; c < cols.size(); ++c) {
    EXPECT_EQ(headerCell(cols[c].name, cols[c].unit), header[c]);
    EXPECT_EQ(cols[c].is_text ? cols[c].texts.size() : cols[c].numbers.size(), 2u) << cols[c].name;
  }
  EXPECT_EQ(cols[0].numbers, (std::vector<double>{2.0, 2.0}));
  EXPECT_TRUE(recordColumns(std::vector<MonteCarloRun>{}, back).at(0).numbers.empty());
}

TEST(CampaignMontecarloRecords, MalformedLinesAreRefusedNamingTheColumn) {
  MonteCarloRun r = MonteCarloRun::sized(4);
  std::vector<std::string> cells = splitCsv(csvLine(r));
  const std::vector<std::string> names = splitCsv(csvHeader(r));
  auto refused = [&](std::size_t column, const std::string& text) {
    std::vector<std::string> c = cells;
    c.at(column) = text;
    MonteCarloRun back = MonteCarloRun::sized(4);
    try {
      readCsvLine(joinCsv(c), back);
    } catch (const CorruptError& e) {
      return std::string(e.what()).find(names[column].substr(0, names[column].find(" ["))) != std::string::npos;
    }
    return false;
  };
  const auto at = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return i;
    }
    throw std::invalid_argument(name);
  };
  EXPECT_TRUE(refused(at("run"), "-1"));
  EXPECT_TRUE(refused(at("noise_seed"), "18446744073709551616"));  // 2^64
  EXPECT_TRUE(refused(at("mass_1 [kg]"), "heavy"));
  EXPECT_TRUE(refused(at("tracker_captured"), "yes"));
  EXPECT_TRUE(refused(at("tracker_status"), "docked"));
  MonteCarloRun back = MonteCarloRun::sized(4);
  EXPECT_THROW(readCsvLine(csvLine(r) + ",1", back), CorruptError);                   // a cell too many
  EXPECT_THROW(readCsvLine(csvLine(MonteCarloRun::sized(3)), back), CorruptError);   // a chain of another size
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
  ASSERT_EQ(r.runs.size(), k);
  for (std::size_t i = 0; i < k; ++i) {
    EXPECT_EQ(r.runs[i].run, i);
    EXPECT_EQ(dropLast(csvLine(r.runs[i])), dropLast(csvLine(montecarloRun(*campaign_, i)))) << i;
  }
  EXPECT_EQ(r.summaryJson()["status"], "interrupted");
  EXPECT_EQ(r.summaryJson()["runs"], k);
  EXPECT_EQ(r.summaryJson()["requested_runs"], 10);
  EXPECT_EQ(r.planned, 10u);
}

TEST_F(CampaignMontecarlo, SummaryCountsTheRows) {
  const MonteCarloResult r = runMontecarlo(withJobs(2));
  const std::string text = r.csv();
  std::vector<std::string> lines;
  for (std::size_t at = text.find('\n') + 1; at < text.size(); at = text.find('\n', at) + 1) {
    lines.push_back(text.substr(at, text.find('\n', at) - at));
  }
  const CsvTable t(montecarloHeader(campaign_->nominal), lines);
  const Json s = r.summaryJson();
  for (const std::string& m : montecarloMethods()) {
    std::size_t captured = 0, docked = 0;
    for (std::size_t i = 0; i < t.rows(); ++i) {
      captured += t.text(i, m + "_captured") == "1";
      docked += t.text(i, m + "_docked") == "1";
    }
    EXPECT_EQ(s["methods"][m]["captured"], captured) << m;
    EXPECT_EQ(s["methods"][m]["docked"], docked) << m;
  }
  EXPECT_EQ(s["seed"], 3);
  EXPECT_EQ(s["problem"], campaign_->nominal.name);
  EXPECT_EQ(s["dispersions"], dispersionsJson(Dispersions{}));
}

TEST_F(CampaignMontecarlo, WritesTheFiles) {
  MonteCarloCampaign c = withJobs(2);
  c.options.runs = 3;
  const MonteCarloResult r = runMontecarlo(c);
  const fs::path d = symdock::testing::scratchDir("campaign", "montecarlo_files");
  OutputSet out = OutputSet::directory((d / "out").string(), "runs.csv");
  writeMontecarloFiles(r, out);
  EXPECT_EQ(symdock::testing::readFile(d / "out" / "runs.csv"), r.csv());
  EXPECT_EQ(symdock::testing::readFile(d / "out" / "summary.json"), r.summaryJson().dump(2) + "\n");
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
