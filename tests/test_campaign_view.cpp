// campaign/view_data.hpp: the viewer's data of a campaign directory (the rows as written, a bench's
// Wilson intervals against wilsonInterval of its rows, the summary and charts) and writeView's
// dispatch and refusals.
#include "campaign/bench.hpp"
#include "campaign/statistics.hpp"
#include "campaign/view_data.hpp"
#include "problems/errors.hpp"

#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace symdock;
namespace fs = std::filesystem;

TEST(CampaignView, ABenchDirectoryIsItsRowsWithTheWilsonIntervalOfEachMethod) {
  const fs::path d = symdock::testing::scratchDir("campaign", "view_bench");
  BenchOptions o;
  o.suite = {SYMDOCK_PROBLEMS_DIR "/matunaga_four_link.yaml", SYMDOCK_PROBLEMS_DIR "/blocked_four_link.yaml"};
  BenchCampaign c = prepareBench(o);
  c.runs.erase(std::remove_if(c.runs.begin(), c.runs.end(), [](const BenchRun& r) { return isPlanMethod(r.method); }),
               c.runs.end());  // the controllers only: quick
  const BenchResult r = runBench(c);
  OutputSet out = OutputSet::directory((d / "b").string(), "results.csv");
  writeBenchFiles(r, out);
  const Json j = campaignViewData(d / "b");
  EXPECT_EQ(j["kind"], "bench");
  ASSERT_EQ(j["rows"].size(), r.runs.size());
  EXPECT_EQ(j["header"], splitCsv(benchHeader()));
  EXPECT_EQ(j["rows"][0], splitCsv(csvLine(r.runs[0])));
  for (const std::string m : {"symmetric", "semisymmetric", "conventional"}) {
    std::size_t n = 0, k = 0;
    for (const BenchRecord& b : r.runs) {
      if (b.method != m) continue;
      ++n;
      k += b.docked;
    }
    const Interval w = wilsonInterval(k, n);
    EXPECT_EQ(j["wilson"][m]["runs"], n) << m;
    EXPECT_EQ(j["wilson"][m]["docked"], k) << m;
    EXPECT_NEAR(j["wilson"][m]["low"].get<double>(), w.low, 1e-9) << m;
    EXPECT_NEAR(j["wilson"][m]["high"].get<double>(), w.high, 1e-9) << m;
  }
  EXPECT_TRUE(j["summary_missing"].is_null());
  EXPECT_EQ(j["charts"].size(), 1u);  // summary.svg
  const Json report = writeView(d / "b");
  EXPECT_EQ(report["kind"], "bench");
  EXPECT_TRUE(fs::exists(d / "b" / "view.html"));
  // A campaign file without its summary: the page says why there is none.
  fs::remove(d / "b" / "summary.md");
  EXPECT_EQ(campaignViewData(d / "b")["summary_missing"], "summary.md not found");
  fs::remove_all(d);
}

TEST(CampaignView, AnyOtherDirectoryIsRefusedBeforeAnythingIsWritten) {
  const fs::path d = symdock::testing::scratchDir("campaign", "view_other");
  fs::create_directories(d / "empty");
  EXPECT_THROW(writeView(d / "empty"), UsageError);
  EXPECT_FALSE(fs::exists(d / "empty" / "view.html"));
  EXPECT_THROW(writeView(d / "missing"), UsageError);
  fs::create_directories(d / "blank");
  std::ofstream(d / "blank" / "runs.csv") << "";
  EXPECT_THROW(campaignViewData(d / "blank"), UsageError);
  fs::remove_all(d);
}
