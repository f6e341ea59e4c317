// `symdock bench`: row counts, the same rows for --jobs 1 and 2 (apart from compute times), the
// summary computed from the rows, the OMPL benchmark logs loaded by Debian's ompl_benchmark_statistics
// into SQLite and queried, SIGINT leaving complete files, and the usual refusals.
#include "cli_runner.hpp"
#include "campaign_child.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using symdock::testing::cells;
using symdock::testing::ChildRun;
using symdock::testing::lineCount;
using symdock::testing::lines;
using symdock::testing::readFile;
using symdock::testing::runSymdock;
using symdock::testing::runAndSignal;
using symdock::testing::scratchDir;

namespace {

const std::string kSuite = std::string(SYMDOCK_PROBLEMS_DIR) + "/suite/";
// Two quick four-link problems: one without noise (3 + 2 K runs), one with sensor noise (3 K + 2 K).
const std::string kTwo = kSuite + "t1_right_inner.yaml " + kSuite + "t1_noisy_sensor.yaml";

/// results.csv without its last two columns (sampling_time, compute_time: wall clocks).
std::string withoutComputeTimes(const std::string& csv) {
  std::string out;
  for (const std::string& l : lines(csv)) {
    std::vector<std::string> c = cells(l);
    c.resize(c.size() - 2);
    for (std::size_t i = 0; i < c.size(); ++i) out += (i ? "," : "") + c[i];
    out += "\n";
  }
  return out;
}

std::string beforeComputeSection(const std::string& md) { return md.substr(0, md.find("## Compute time")); }

std::string sh(const std::string& cmd) {
  const fs::path tmp = fs::temp_directory_path() / ("symdock_bench_sh_" + std::to_string(::getpid()));
  const int rc = std::system((cmd + " >'" + tmp.string() + "' 2>&1").c_str());
  std::string out = readFile(tmp);
  fs::remove(tmp);
  return "rc=" + std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1) + "\n" + out;
}

}  // namespace

TEST(Bench, RowsAndSummariesIdenticalForOneAndTwoJobs) {
  const fs::path d = scratchDir("bench", "jobs");
  const auto r1 = runSymdock("bench " + kTwo + " --seeds 2 --jobs 1 --out '" + (d / "j1").string() + "'");
  const auto r2 = runSymdock("bench " + kTwo + " --seeds 2 --jobs 2 --json --out '" + (d / "j2").string() + "'");
  ASSERT_EQ(r1.code, 0) << r1.err;
  ASSERT_EQ(r2.code, 0) << r2.err;
  const std::string csv1 = readFile(d / "j1" / "results.csv"), csv2 = readFile(d / "j2" / "results.csv");
  // 3 controllers x 1 + 2 plans x 2 seeds, then 3 controllers x 2 noise seeds + 2 plans x 2 seeds.
  EXPECT_EQ(lineCount(csv1), 1 + 7 + 10);
  EXPECT_EQ(withoutComputeTimes(csv1), withoutComputeTimes(csv2));
  const std::vector<std::string> rows = lines(csv1);
  const std::size_t columns = cells(rows.front()).size();
  EXPECT_EQ(columns, 21u);
  for (const std::string& row : rows) EXPECT_EQ(cells(row).size(), columns) << row;
  EXPECT_EQ(beforeComputeSection(readFile(d / "j1" / "summary.md")), beforeComputeSection(readFile(d / "j2" / "summary.md")));
  EXPECT_EQ(readFile(d / "j1" / "summary.svg"), readFile(d / "j2" / "summary.svg"));
  EXPECT_TRUE(fs::exists(d / "j1" / "ompl_t1_right_inner.log"));
  EXPECT_TRUE(fs::exists(d / "j1" / "ompl_t1_noisy_sensor.log"));

  // The JSON summary counts what the CSV holds: docked rows per method.
  const auto j = nlohmann::json::parse(r2.out);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["runs"], 17);
  std::map<std::string, int> docked, runs;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto c = cells(rows[i]);
    ++runs[c[2]];
    docked[c[2]] += c[6] == "1";
  }
  for (const auto& [method, n] : runs) {
    EXPECT_EQ(j["methods"][method]["runs"], n) << method;
    EXPECT_EQ(j["methods"][method]["docked"], docked[method]) << method;
  }
  // The noise seed changes the noisy problem's controller flights; the plans are seeded and repeat.
  ASSERT_EQ(cells(rows[8])[2], "symmetric");
  ASSERT_EQ(cells(rows[9])[3], "2");
  EXPECT_NE(cells(rows[8])[9], cells(rows[9])[9]);  // final error
  fs::remove_all(d);
}

TEST(Bench, OmplBenchmarkLogLoadsIntoSqlite) {
  if (std::system("command -v ompl_benchmark_statistics >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "ompl_benchmark_statistics not installed (Debian package ompl-demos, scripts/setup)";
  }
  const fs::path d = scratchDir("bench", "ompl");
  const auto r = runSymdock("bench " + kTwo + " --seeds 3 --jobs 2 --out '" + (d / "out").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string db = (d / "bench.db").string();
  const std::string conv = sh("cd '" + d.string() + "' && ompl_benchmark_statistics out/ompl_t1_right_inner.log "
                              "out/ompl_t1_noisy_sensor.log -d '" + db + "'");
  ASSERT_EQ(conv.substr(0, 5), "rc=0\n") << conv;
  // One experiment per problem, one planner, three runs each: every one solved, with the path length
  // and goal-state count of its plan_time row in results.csv.
  const std::string q = sh(
      "python3 -c \"import sqlite3; c = sqlite3.connect('" + db + "'); "
      "print(c.execute('SELECT COUNT(*) FROM experiments').fetchone()[0]); "
      "[print(*row) for row in c.execute('SELECT e.name, p.name, COUNT(*), SUM(r.solved), SUM(r.status = 0), "
      "printf(\\\"%.10g\\\", MIN(r.solution_length)), printf(\\\"%.10g\\\", MAX(r.solution_length)), MIN(r.goal_states), "
      "SUM(r.seed) FROM runs r JOIN experiments e ON r.experimentid = e.id JOIN plannerConfigs p ON r.plannerid = p.id "
      "GROUP BY e.name ORDER BY e.name')]\"");
  const std::vector<std::string> out = lines(q);
  ASSERT_EQ(out.size(), 4u) << q;
  EXPECT_EQ(out[0], "rc=0");
  EXPECT_EQ(out[1], "2");
  // Expected from results.csv: the plan_time rows of each problem.
  std::map<std::string, std::vector<std::vector<std::string>>> plan_rows;
  for (const std::string& row : lines(readFile(d / "out" / "results.csv"))) {
    const auto c = cells(row);
    if (c[2] == "plan_time") plan_rows[c[0]].push_back(c);
  }
  std::size_t k = 2;
  for (const auto& [problem, rows] : plan_rows) {  // std::map: sorted by name, as the query
    ASSERT_EQ(rows.size(), 3u);
    double lo = 1e300, hi = -1e300;
    for (const auto& c : rows) {
      lo = std::min(lo, std::stod(c[16]));
      hi = std::max(hi, std::stod(c[16]));
    }
    char expect[256];
    std::snprintf(expect, sizeof(expect), "%s geometric_RRTConnect 3 3 3 %.10g %.10g %s 6", problem.c_str(), lo, hi,
                  rows[0][18].c_str());
    EXPECT_EQ(out[k], expect) << q;
    ++k;
  }
  fs::remove_all(d);
}

TEST(Bench, CtrlCLeavesCompleteFiles) {
  // The in-process stop (tests/test_campaign_bench.cpp) covers which runs are kept; this covers the
  // signal path: SIGINT once the progress shows a finished run, then complete files of the runs done.
  const fs::path d = scratchDir("bench", "sigint");
  const fs::path out = d / "out", json = d / "out.json";
  // The child's stderr is a pipe: runAndSignal blocks on it (no sleeping, no polling) until a
  // progress line "k/n runs" with k >= 1 shows a finished run inside the campaign, where the handler
  // is installed; then it sends SIGINT and reads on to the end of the output.
  const ChildRun r = runAndSignal("bench " + kTwo + " --seeds 200 --jobs 2 --json --out '" + out.string() + "'", 1, SIGINT, json);
  ASSERT_TRUE(r.signalled) << r.err;
  ASSERT_TRUE(WIFEXITED(r.status)) << r.err;
  ASSERT_EQ(WEXITSTATUS(r.status), 15) << r.err;
  const std::vector<std::string> rows = lines(readFile(out / "results.csv"));
  ASSERT_GE(rows.size(), 2u);
  EXPECT_LT(rows.size(), 1u + 3 + 2 * 200 + 3 * 200 + 2 * 200);
  for (const std::string& row : rows) EXPECT_EQ(cells(row).size(), 21u) << row;
  const auto j = nlohmann::json::parse(readFile(json));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["runs"], rows.size() - 1);
  EXPECT_EQ(j["planned_runs"], 3 + 2 * 200 + 3 * 200 + 2 * 200);
  EXPECT_NE(readFile(out / "summary.svg").find("</svg>"), std::string::npos);
  for (const auto& e : fs::directory_iterator(out)) EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  fs::remove_all(d);
}

TEST(Bench, Refusals) {
  // A missing suite path: a bad command line; an invalid problem: exit 3 before any run.
  const auto missing = runSymdock("bench no/such/suite --json");
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(nlohmann::json::parse(missing.out)["exit_code"], 2);
  const fs::path d = scratchDir("bench", "refuse");
  std::ofstream(d / "bad.yaml") << "name: bad\n";
  const auto bad = runSymdock("bench '" + kSuite + "t1_right_inner.yaml' '" + (d / "bad.yaml").string() + "'");
  EXPECT_EQ(bad.code, 3);
  EXPECT_EQ(lineCount(bad.err), 1) << bad.err;
  EXPECT_EQ(runSymdock("bench " + kTwo + " --seeds 0").code, 2);
  EXPECT_EQ(runSymdock("bench " + kTwo + " --jobs 0").code, 2);
  symdock::testing::expectOutFileRefused("bench " + kTwo);
  fs::remove_all(d);
}

TEST(Suite, EveryProblemLoadsAndTheSuiteCoversTheIssue) {
  // >= 24 problems, each accepted by the loader (workspace --json reads and validates it), 4 to 101 links.
  int count = 0, min_links = 1000, max_links = 0;
  for (const auto& e : fs::directory_iterator(kSuite)) {
    if (e.path().extension() != ".yaml") continue;
    ++count;
    const auto r = runSymdock("workspace '" + e.path().string() + "' --json");
    ASSERT_EQ(r.code, 0) << e.path() << r.err;
    const auto j = nlohmann::json::parse(r.out);
    min_links = std::min(min_links, j["model"]["links"].get<int>());
    max_links = std::max(max_links, j["model"]["links"].get<int>());
    EXPECT_TRUE(j["target"]["inside_workspace"].get<bool>()) << e.path();
  }
  EXPECT_GE(count, 24);
  EXPECT_EQ(min_links, 4);
  EXPECT_EQ(max_links, 101);
}
