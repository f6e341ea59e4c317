// `symdock montecarlo --resume`: a 200-run Table 1 campaign killed with SIGKILL at five
// pseudo-random points (a fixed seed) and resumed each time, then stopped by SIGINT and SIGTERM and
// resumed, ends with the files of an uninterrupted campaign (runs.csv row for row apart from
// compute_time; summary.json and the SVGs byte for byte) and no journal; a --resume of another
// campaign (seed, problem, run count) is refused with exit 16 and leaves the directory as it was.
#include "campaign_child.hpp"
#include "cli_runner.hpp"

#include <nlohmann/json.hpp>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace symdock::testing;

namespace {

const std::string kProblem = std::string(SYMDOCK_PROBLEMS_DIR) + "/matunaga_four_link.yaml";
const std::string kCampaign = "montecarlo '" + kProblem + "' --runs 200 --seed 3";
const std::vector<std::string> kFiles = {"summary.json", "hist_time.svg", "hist_normal_speed.svg", "hist_impulse.svg",
                                         "hist_clearance.svg", "scatter_speed_impulse.svg"};

/// The uninterrupted campaign's directory (computed once per test binary).
const fs::path& reference() {
  static const fs::path d = [] {
    const fs::path r = scratchDir("mc_resume", "reference");
    const RunResult run = runSymdock(kCampaign + " --out '" + r.string() + "'");
    EXPECT_EQ(run.code, 0) << run.err;
    EXPECT_FALSE(fs::exists(r / ".journal"));
    return r;
  }();
  return d;
}

void expectSameFiles(const fs::path& dir) {
  const fs::path& ref = reference();
  EXPECT_FALSE(fs::exists(dir / ".journal"));
  const std::string runs = readFile(dir / "runs.csv"), ref_runs = readFile(ref / "runs.csv");
  ASSERT_EQ(lines(runs).size(), 201u);
  EXPECT_EQ(withoutColumns(runs, {"compute_time"}), withoutColumns(ref_runs, {"compute_time"}));
  for (const std::string& f : kFiles) EXPECT_EQ(readFile(dir / f), readFile(ref / f)) << f;
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

}  // namespace

TEST(MontecarloResume, SigkillAtFivePointsThenResumeEqualsUninterrupted) {
  reference();
  const fs::path d = scratchDir("mc_resume", "sigkill") / "out";
  std::mt19937 pick(18);  // the kill points: a fixed seed
  std::size_t journaled = 0;
  for (int k = 0; k < 5; ++k) {
    const std::size_t target = std::uniform_int_distribution<std::size_t>(1, 30)(pick);
    const std::string dir_option = k == 0 ? " --out '" + d.string() + "'" : " --resume '" + d.string() + "'";
    const ChildRun r = runAndSignal(kCampaign + dir_option + " --progress-interval 0", target, SIGKILL);
    ASSERT_TRUE(r.signalled) << "kill " << k << ": the progress never reached " << target << "\n" << r.err;
    ASSERT_TRUE(r.killedBy(SIGKILL)) << r.err;
    EXPECT_EQ(r.resumed, journaled) << "kill " << k << "\n" << r.err;  // this session took every journaled run
    EXPECT_FALSE(fs::exists(d / "runs.csv"));                          // SIGKILL: no file but the journal
    const std::size_t now = journalRuns(d / ".journal");
    EXPECT_GE(now, journaled + target) << "kill " << k;
    EXPECT_LT(now, 200u);
    journaled = now;
  }
  const fs::path json = d.parent_path() / "out.json";
  const ChildRun last = runAndSignal(kCampaign + " --resume '" + d.string() + "' --json", 0, 0, json);
  ASSERT_EQ(last.exitCode(), 0) << last.err;
  EXPECT_EQ(last.resumed, journaled);
  expectSameFiles(d);
  EXPECT_EQ(nlohmann::json::parse(readFile(json)), nlohmann::json::parse(readFile(reference() / "summary.json")));
  fs::remove_all(d.parent_path());
}

TEST(MontecarloResume, SigintAndSigtermThenResumeEqualsUninterrupted) {
  reference();
  const fs::path d = scratchDir("mc_resume", "sigint");
  std::size_t journaled = 0;
  const std::vector<std::pair<int, std::size_t>> stops = {{SIGINT, 12}, {SIGTERM, 25}};
  for (std::size_t k = 0; k < stops.size(); ++k) {
    const std::string dir_option = k == 0 ? " --out '" + d.string() + "'" : " --resume '" + d.string() + "'";
    const fs::path json = d.parent_path() / ("sigint_" + std::to_string(::getpid()) + ".json");
    const ChildRun r = runAndSignal(kCampaign + dir_option + " --progress-interval 0 --json", stops[k].second, stops[k].first, json);
    ASSERT_TRUE(r.signalled) << r.err;
    ASSERT_EQ(r.exitCode(), 15) << r.err;  // the files of the runs done, and the journal kept
    EXPECT_EQ(r.resumed, journaled);
    const std::size_t now = journalRuns(d / ".journal");
    EXPECT_GE(now, journaled + stops[k].second);
    const auto j = nlohmann::json::parse(readFile(json));
    EXPECT_EQ(j["status"], "interrupted");
    EXPECT_EQ(j["runs"], now);
    EXPECT_EQ(lines(readFile(d / "runs.csv")).size(), now + 1);
    fs::remove(json);
    journaled = now;
  }
  const RunResult last = runSymdock(kCampaign + " --resume '" + d.string() + "'");
  ASSERT_EQ(last.code, 0) << last.err;
  EXPECT_NE(last.err.find(std::to_string(journaled) + " resumed from the journal"), std::string::npos) << last.err;
  expectSameFiles(d);
  fs::remove_all(d);
}

TEST(MontecarloResume, AnotherCampaignIsRefused) {
  const fs::path d = scratchDir("mc_resume", "refuse");
  const ChildRun r = runAndSignal(kCampaign + " --out '" + d.string() + "' --progress-interval 0", 5, SIGKILL);
  ASSERT_TRUE(r.killedBy(SIGKILL)) << r.err;
  const std::string journal = readFile(d / ".journal" / "rank-0.csv");
  ASSERT_FALSE(journal.empty());
  // The same problem with one more comment line: other bytes, so another campaign.
  const fs::path copy = d.parent_path() / ("mc_resume_copy_" + std::to_string(::getpid()) + ".yaml");
  { std::ofstream(copy) << readFile(kProblem) << "# another file\n"; }
  struct Case {
    std::string args, names;
  };
  const std::vector<Case> cases = {
      {"montecarlo '" + kProblem + "' --runs 200 --seed 4", "seed is 3 there, 4 here"},
      {"montecarlo '" + kProblem + "' --runs 201 --seed 3", "runs is 200 there, 201 here"},
      {"montecarlo '" + copy.string() + "' --runs 200 --seed 3", "problem_sha256 differs"},
  };
  for (const Case& c : cases) {
    const RunResult bad = runSymdock(c.args + " --resume '" + d.string() + "' --json");
    EXPECT_EQ(bad.code, 16) << c.args << "\n" << bad.err;
    const std::vector<std::string> err = lines(bad.err);
    ASSERT_FALSE(err.empty());
    EXPECT_EQ(err.back().rfind("symdock: error: ", 0), 0u) << bad.err;
    EXPECT_NE(err.back().find(c.names), std::string::npos) << bad.err;
    EXPECT_EQ(nlohmann::json::parse(bad.out)["exit_code"], 16);
    EXPECT_EQ(readFile(d / ".journal" / "rank-0.csv"), journal) << c.args;  // untouched
    EXPECT_FALSE(fs::exists(d / "runs.csv"));
  }
  // --out and --resume must name one directory.
  const RunResult both = runSymdock(kCampaign + " --out '" + (d / "other").string() + "' --resume '" + d.string() + "'");
  EXPECT_EQ(both.code, 2) << both.err;
  EXPECT_EQ(lineCount(both.err), 1) << both.err;
  fs::remove(copy);
  fs::remove_all(d);
}
