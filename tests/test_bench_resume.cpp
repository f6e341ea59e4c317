// `symdock bench --resume`: a two-problem suite (17 runs: resolved-rate flights and plans) stopped by
// SIGKILL, SIGINT and SIGTERM in turn and resumed each time ends with the files of an uninterrupted
// campaign: results.csv row for row apart from its timing columns, summary.md up to its compute-time
// section, summary.svg byte for byte, the OMPL logs apart from host, date and times; and no journal.
// A --resume with other seeds or another suite is refused with exit 16.
#include "campaign_child.hpp"
#include "cli_runner.hpp"

#include <nlohmann/json.hpp>

#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace symdock::testing;

namespace {

const std::string kSuite = std::string(SYMDOCK_PROBLEMS_DIR) + "/suite/";
const std::string kTwo = kSuite + "t1_right_inner.yaml " + kSuite + "t1_noisy_sensor.yaml";
const std::string kCampaign = "bench " + kTwo + " --seeds 2 --jobs 2";
const std::vector<std::string> kTimings = {"sampling_time", "compute_time"};

std::string untimedMarkdown(const std::string& md) { return md.substr(0, md.find("\n## Compute time")); }

/// An OMPL log without the lines that hold the host, the date or times.
std::string untimedLog(const std::string& log) {
  std::string out;
  bool runs = false;
  for (const std::string& l : lines(log)) {
    if (l.rfind("Running on", 0) == 0 || l.rfind("Starting at", 0) == 0 || l.find("seconds spent") != std::string::npos) continue;
    if (runs && l != ".") {
      out += l.substr(l.find(';')) + "\n";  // the run's time is its first field
      continue;
    }
    runs = runs || (l.size() > 5 && l.substr(l.size() - 5) == " runs");
    out += l + "\n";
  }
  return out;
}

}  // namespace

TEST(BenchResume, KilledInterruptedAndTerminatedThenResumeEqualsUninterrupted) {
  const fs::path base = scratchDir("bench_resume", "signals");
  const fs::path ref = base / "ref", d = base / "out";
  const RunResult full = runSymdock(kCampaign + " --out '" + ref.string() + "'");
  ASSERT_EQ(full.code, 0) << full.err;
  std::size_t journaled = 0;
  const std::vector<std::pair<int, std::size_t>> stops = {{SIGKILL, 3}, {SIGINT, 2}, {SIGTERM, 2}};
  for (std::size_t k = 0; k < stops.size(); ++k) {
    const std::string dir_option = k == 0 ? " --out '" + d.string() + "'" : " --resume '" + d.string() + "'";
    const ChildRun r = runAndSignal(kCampaign + dir_option + " --progress-interval 0", stops[k].second, stops[k].first);
    ASSERT_TRUE(r.signalled) << r.err;
    if (stops[k].first == SIGKILL) {
      ASSERT_TRUE(r.killedBy(SIGKILL)) << r.err;
    } else {
      ASSERT_EQ(r.exitCode(), 15) << r.err;
      EXPECT_EQ(lines(readFile(d / "results.csv")).size(), journalRuns(d / ".journal") + 1);
    }
    EXPECT_EQ(r.resumed, journaled) << r.err;
    const std::size_t now = journalRuns(d / ".journal");
    EXPECT_GE(now, journaled + stops[k].second);
    EXPECT_LT(now, 17u);
    journaled = now;
  }
  // Other seeds, another suite: refused, the journal left as it is.
  const std::string journal_before = readFile(d / ".journal" / "rank-0.csv");
  const RunResult seeds = runSymdock("bench " + kTwo + " --seeds 3 --resume '" + d.string() + "'");
  EXPECT_EQ(seeds.code, 16) << seeds.err;
  EXPECT_NE(seeds.err.find("seeds is 2 there, 3 here"), std::string::npos) << seeds.err;
  const RunResult suite = runSymdock("bench " + kSuite + "t1_right_inner.yaml --seeds 2 --resume '" + d.string() + "'");
  EXPECT_EQ(suite.code, 16) << suite.err;
  EXPECT_EQ(readFile(d / ".journal" / "rank-0.csv"), journal_before);

  const RunResult last = runSymdock(kCampaign + " --resume '" + d.string() + "' --json");
  ASSERT_EQ(last.code, 0) << last.err;
  EXPECT_NE(last.err.find(std::to_string(journaled) + " resumed from the journal"), std::string::npos) << last.err;
  EXPECT_FALSE(fs::exists(d / ".journal"));
  EXPECT_EQ(withoutColumns(readFile(d / "results.csv"), kTimings), withoutColumns(readFile(ref / "results.csv"), kTimings));
  EXPECT_EQ(lines(readFile(d / "results.csv")).size(), 18u);
  EXPECT_EQ(untimedMarkdown(readFile(d / "summary.md")), untimedMarkdown(readFile(ref / "summary.md")));
  EXPECT_EQ(readFile(d / "summary.svg"), readFile(ref / "summary.svg"));
  for (const auto& e : fs::directory_iterator(ref)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("ompl_", 0) != 0) continue;
    EXPECT_EQ(untimedLog(readFile(d / name)), untimedLog(readFile(e.path()))) << name;
  }
  auto j = nlohmann::json::parse(last.out);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["runs"], 17);
  fs::remove_all(base);
}
