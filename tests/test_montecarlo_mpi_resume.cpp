// `symdock-mpi montecarlo --resume` after a lost MPI rank: rank 1 of a 2-rank campaign is killed
// with SIGKILL mid-run (mpirun then ends the job), the journal of both ranks is resumed by one
// process and then, after another lost rank, by two ranks again; the files equal the
// single-process campaign's (runs.csv apart from compute_time, summary.json byte for byte).
#include "campaign_child.hpp"
#include "cli_runner.hpp"

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace symdock::testing;

namespace {

const fs::path kMpiBinary = fs::path(SYMDOCK_BINARY).parent_path() / "symdock-mpi";
const std::string kCampaign = "montecarlo '" + std::string(SYMDOCK_PROBLEMS_DIR) + "/matunaga_four_link.yaml' --runs 400 --seed 11";

std::string mpirun(const std::string& args) {
  // As tests/test_mpi.cpp: under the sanitizers the ranks run without LeakSanitizer (OpenMPI's own leaks).
  std::string env;
  if (const char* asan = std::getenv("ASAN_OPTIONS")) env = "-x ASAN_OPTIONS='" + std::string(asan) + ":detect_leaks=0' ";
  return "exec mpirun --allow-run-as-root --oversubscribe -n 2 " + env + "'" + kMpiBinary.string() + "' " + args + " >/dev/null";
}

/// The child processes of `pid` that run symdock-mpi (the ranks mpirun started).
std::vector<pid_t> ranksOf(pid_t pid) {
  std::vector<pid_t> out;
  std::ifstream children("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  for (pid_t c; children >> c;) {
    const std::string cmdline = readFile("/proc/" + std::to_string(c) + "/cmdline");
    if (cmdline.find("symdock-mpi") != std::string::npos) out.push_back(c);
  }
  return out;
}

/// Kills one rank of the job `mpirun_pid` with SIGKILL (the rank with the larger pid: rank 1 as a rule,
/// either will do).
bool killOneRank(pid_t mpirun_pid) {
  const std::vector<pid_t> ranks = ranksOf(mpirun_pid);
  if (ranks.size() != 2) return false;
  return ::kill(std::max(ranks[0], ranks[1]), SIGKILL) == 0;
}

}  // namespace

TEST(MontecarloMpiResume, LostRankThenResumeOnOneAndTwoRanksEqualsOneProcess) {
  if (!fs::exists(kMpiBinary)) GTEST_SKIP() << "symdock-mpi not built (MPI not found at configure time)";
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not installed (openmpi-bin)";
  const fs::path base = scratchDir("mpi_resume", "lost_rank");
  const fs::path ref = base / "ref", d = base / "out";
  const RunResult one = runSymdock(kCampaign + " --out '" + ref.string() + "'");
  ASSERT_EQ(one.code, 0) << one.err;

  bool killed = false;
  const ChildRun lost = runAndAct(mpirun(kCampaign + " --out '" + d.string() + "' --progress-interval 0"), 20,
                                  [&](pid_t pid) { killed = killOneRank(pid); });
  ASSERT_TRUE(lost.signalled) << lost.err;
  ASSERT_TRUE(killed) << lost.err;
  EXPECT_NE(lost.exitCode(), 0) << lost.err;  // mpirun ends the job when a rank dies
  EXPECT_FALSE(fs::exists(d / "runs.csv"));
  EXPECT_TRUE(fs::exists(d / ".journal" / "rank-0.csv"));
  EXPECT_TRUE(fs::exists(d / ".journal" / "rank-1.csv"));
  const std::size_t after_first = journalRuns(d / ".journal");
  ASSERT_GE(after_first, 20u);
  ASSERT_LT(after_first, 400u);

  // One process takes both ranks' journals and is stopped again (SIGKILL) ...
  const ChildRun single = runAndSignal(kCampaign + " --resume '" + d.string() + "' --progress-interval 0", 30, SIGKILL);
  ASSERT_TRUE(single.killedBy(SIGKILL)) << single.err;
  EXPECT_EQ(single.resumed, after_first);
  const std::size_t after_second = journalRuns(d / ".journal");
  ASSERT_GE(after_second, after_first + 30);

  // ... and two ranks finish the campaign.
  const ChildRun last = runAndAct(mpirun(kCampaign + " --resume '" + d.string() + "'"), 0, [](pid_t) {});
  ASSERT_EQ(last.exitCode(), 0) << last.err;
  EXPECT_NE(last.err.find("(rank 1 of 2)"), std::string::npos) << last.err;
  EXPECT_NE(last.err.find(std::to_string(after_second) + " resumed from the journal"), std::string::npos) << last.err;
  EXPECT_FALSE(fs::exists(d / ".journal"));
  EXPECT_EQ(withoutColumns(readFile(d / "runs.csv"), {"compute_time"}), withoutColumns(readFile(ref / "runs.csv"), {"compute_time"}));
  EXPECT_EQ(readFile(d / "summary.json"), readFile(ref / "summary.json"));
  fs::remove_all(base);
}
