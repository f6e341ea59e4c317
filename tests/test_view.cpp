// `symdock view` (docs/commands.md "symdock view"): one self-contained HTML file for a plan or a
// campaign directory, checked in a real browser (Debian's chromium headless driven by playwright-core:
// tests/view/run.sh, check.js): no console errors; the summary panel's numbers agree with plan.json,
// summary.json or results.csv and summary.md, and no raw JSON is visible; every time plot has 1-2-5
// tick labels on both axes, gridlines and axis titles with units; the slider moves the structure,
// play advances the time, a click on a run shows it. The screenshots are kept in the test's working
// directory (view_plan.png, view_montecarlo.png, view_bench.png; tests/view/screenshot_plan.png is
// a copy of view_plan.png).
#include "cli_runner.hpp"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using symdock::testing::readFile;
using symdock::testing::runSymdock;
using symdock::testing::scratchDir;

namespace {

const std::string kProblems = SYMDOCK_PROBLEMS_DIR;
const std::string kRunSh = std::string(SYMDOCK_PROBLEMS_DIR) + "/../tests/view/run.sh";

struct Browser {
  int code = -1;
  nlohmann::json result;
  std::string out;
};

/// check.js on `page`, its numbers compared with the files of `dir`.
Browser check(const fs::path& page, const std::string& kind, const fs::path& shot, const fs::path& dir) {
  const fs::path log = fs::temp_directory_path() / ("symdock_view_" + std::to_string(::getpid()) + ".log");
  const int rc = std::system(("'" + kRunSh + "' '" + page.string() + "' " + kind + " '" + shot.string() + "' '" + dir.string() + "' >'" + log.string() +
                              "' 2>&1").c_str());
  Browser b;
  b.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  b.out = readFile(log);
  fs::remove(log);
  if (b.code == 0) {  // check.js's result: the last line (one JSON object)
    const std::size_t end = b.out.find_last_not_of('\n');
    const std::size_t start = end == std::string::npos ? 0 : b.out.rfind('\n', end);
    b.result = nlohmann::json::parse(b.out.substr(start == std::string::npos ? 0 : start + 1));
  }
  return b;
}

/// Self-contained: no external script, style, image or font.
void expectSelfContained(const std::string& html) {
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  for (std::size_t pos = html.find("url("); pos != std::string::npos; pos = html.find("url(", pos + 1)) {
    EXPECT_EQ(html.substr(pos, 5), "url(#") << html.substr(pos, 40);  // only references inside the page
  }
}

/// The summary panel is there, shows the files' numbers and replaces the raw JSON dump.
void expectSummary(const Browser& b, int min_fields) {
  EXPECT_TRUE(b.result["summary_visible"].get<bool>()) << b.out;
  EXPECT_GE(b.result["summary_fields"].get<int>(), min_fields) << b.out;
  EXPECT_TRUE(b.result["summary_mismatches"].empty()) << b.result["summary_mismatches"].dump(2);
  EXPECT_FALSE(b.result["raw_json_visible"].get<bool>()) << b.out;
  EXPECT_FALSE(b.result["raw_markdown_visible"].get<bool>()) << b.out;
}

}  // namespace

TEST(View, PlanPageInABrowser) {
  const fs::path d = scratchDir("view", "plan");
  const auto p = runSymdock("plan '" + kProblems + "/blocked_four_link.yaml' --out '" + (d / "plan").string() + "'");
  ASSERT_EQ(p.code, 0) << p.err;
  const auto v = runSymdock("view '" + (d / "plan").string() + "' --json");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out)["kind"], "plan");
  const std::string html = readFile(d / "plan" / "view.html");
  expectSelfContained(html);
  const Browser b = check(d / "plan" / "view.html", "plan", fs::current_path() / "view_plan.png", d / "plan");
  if (b.code == 77) GTEST_SKIP() << b.out;
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_TRUE(b.result["errors"].empty()) << b.out;
  EXPECT_TRUE(b.result["structure_moved"].get<bool>()) << b.out;
  EXPECT_TRUE(b.result["play_advanced"].get<bool>()) << b.out;
  EXPECT_EQ(b.result["points"], 5);  // the four-link chain's joint points
  expectSummary(b, 24);  // status, T, bound, gap, window, and the plan / flown / resolved-rate table
  // the time plots: joint angles, joint rates, end A speed, each with its unit on the y axis
  const auto& plots = b.result["plots"];
  ASSERT_EQ(plots.size(), 3u) << b.out;
  const char* units[] = {"[deg]", "[deg/s]", "[mm/s]"};
  for (std::size_t i = 0; i < plots.size(); ++i) {
    EXPECT_TRUE(plots[i]["problems"].empty()) << plots[i].dump(2);
    EXPECT_GE(plots[i]["x_ticks"].get<int>(), 3) << plots[i].dump(2);
    EXPECT_GE(plots[i]["y_ticks"].get<int>(), 3) << plots[i].dump(2);
    EXPECT_NE(plots[i]["y_title"].get<std::string>().find(units[i]), std::string::npos) << plots[i].dump(2);
  }
  EXPECT_TRUE(fs::exists(fs::current_path() / "view_plan.png"));
  fs::remove_all(d);
}

TEST(View, CampaignPageInABrowser) {
  const fs::path d = scratchDir("view", "campaign");
  const auto m = runSymdock("montecarlo '" + kProblems + "/matunaga_four_link.yaml' --runs 12 --out '" + (d / "mc").string() + "'");
  ASSERT_EQ(m.code, 0) << m.err;
  ASSERT_EQ(runSymdock("view '" + (d / "mc").string() + "' --out '" + (d / "mc.html").string() + "'").code, 0);
  expectSelfContained(readFile(d / "mc.html"));
  const Browser b = check(d / "mc.html", "campaign", fs::current_path() / "view_montecarlo.png", d / "mc");
  if (b.code == 77) GTEST_SKIP() << b.out;
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_TRUE(b.result["errors"].empty()) << b.out;
  EXPECT_EQ(b.result["rows"], 12);
  EXPECT_TRUE(b.result["detail_changed"].get<bool>());
  EXPECT_EQ(b.result["charts"], 5);  // four histograms and the scatter
  EXPECT_EQ(b.result["campaign"], "montecarlo");
  // status, nominal plan, and per method: counts, rates, Wilson bounds, 18 percentiles
  expectSummary(b, 6 + 2 * (2 + 6 + 18));
  fs::remove_all(d);
}

TEST(View, BenchPageInABrowser) {
  const fs::path d = scratchDir("view", "bench");
  const auto r = runSymdock("bench '" + kProblems + "/matunaga_four_link.yaml' '" + kProblems + "/blocked_four_link.yaml' --out '" +
                            (d / "bench").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto v = runSymdock("view '" + (d / "bench").string() + "' --json");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_EQ(nlohmann::json::parse(v.out)["kind"], "bench");
  expectSelfContained(readFile(d / "bench" / "view.html"));
  const Browser b = check(d / "bench" / "view.html", "campaign", fs::current_path() / "view_bench.png", d / "bench");
  if (b.code == 77) GTEST_SKIP() << b.out;
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_TRUE(b.result["errors"].empty()) << b.out;
  EXPECT_EQ(b.result["campaign"], "bench");
  EXPECT_EQ(b.result["rows"], 10);  // 2 problems x 5 methods
  EXPECT_TRUE(b.result["detail_changed"].get<bool>());
  expectSummary(b, 3 + 5 * 3);  // status, best rate, only-the-planner count; rate and Wilson bounds per method
  fs::remove_all(d);
}

TEST(View, Refusals) {
  EXPECT_EQ(runSymdock("view no/such/dir").code, 2);
  const fs::path d = scratchDir("view", "refuse");
  EXPECT_EQ(runSymdock("view '" + d.string() + "'").code, 2);  // neither a plan nor a campaign
  fs::remove_all(d);
}
