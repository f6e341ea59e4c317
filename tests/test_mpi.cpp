// symdock-mpi: `mpirun -n 2` (with the flags a root CI needs) writes the same files as the
// single-process run, byte for byte apart from compute times.
#include "cli_runner.hpp"

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using symdock::testing::readFile;
using symdock::testing::runSymdock;
using symdock::testing::scratchDir;

namespace {

const fs::path kMpiBinary = fs::path(SYMDOCK_BINARY).parent_path() / "symdock-mpi";
const std::string kProblems = SYMDOCK_PROBLEMS_DIR;

struct Shell {
  int code = -1;
  std::string out;
};

Shell sh(const std::string& cmd) {
  const fs::path tmp = fs::temp_directory_path() / ("symdock_mpi_sh_" + std::to_string(::getpid()));
  const int rc = std::system((cmd + " >'" + tmp.string() + "' 2>&1").c_str());
  Shell s{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, readFile(tmp)};
  fs::remove(tmp);
  return s;
}

/// A CSV text without the columns whose header starts with one of `drop` (wall clocks).
std::string withoutColumns(const std::string& csv, const std::vector<std::string>& drop) {
  std::stringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> c;
    std::stringstream ls(line);
    std::string x;
    while (std::getline(ls, x, ',')) c.push_back(x);
    if (!line.empty() && line.back() == ',') c.emplace_back();
    if (keep.empty()) {
      for (const auto& h : c) {
        bool k = true;
        for (const auto& d : drop) k = k && h.rfind(d, 0) != 0;
        keep.push_back(k);
      }
    }
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (keep.at(i)) out += c[i] + ",";
    }
    out += "\n";
  }
  return out;
}

std::string mpirun(const std::string& args) {
  // Under `scripts/test --sanitize` the ranks keep AddressSanitizer and UBSan but not LeakSanitizer:
  // OpenMPI 4.1 leaves its own and its dlclose'd MCA components' allocations behind at
  // MPI_Finalize (measured: ~14 kB in ompi_op_base_op_select and "<unknown module>" frames, which
  // no suppression file can name). Without a sanitizer the variable is ignored.
  std::string env;
  if (const char* asan = std::getenv("ASAN_OPTIONS")) env = "-x ASAN_OPTIONS='" + std::string(asan) + ":detect_leaks=0' ";
  return "mpirun --allow-run-as-root --oversubscribe -n 2 " + env + "'" + kMpiBinary.string() + "' " + args;
}

}  // namespace

class Mpi : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kMpiBinary)) GTEST_SKIP() << "symdock-mpi not built (MPI not found at configure time)";
    if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not installed (openmpi-bin)";
  }
};

TEST_F(Mpi, MonteCarloOnTwoRanksEqualsOneProcess) {
  const fs::path d = scratchDir("mpi", "montecarlo");
  const std::string args = "montecarlo '" + kProblems + "/matunaga_four_link.yaml' --runs 30 --seed 7";
  const auto one = runSymdock(args + " --out '" + (d / "one").string() + "'");
  ASSERT_EQ(one.code, 0) << one.err;
  const Shell two = sh(mpirun(args + " --out '" + (d / "two").string() + "'"));
  ASSERT_EQ(two.code, 0) << two.out;
  // Really two ranks (not two single-process copies: the MUMPS MPI stubs trap, apps/CMakeLists.txt).
  EXPECT_NE(two.out.find("symdock-mpi: 2 ranks"), std::string::npos) << two.out;
  EXPECT_NE(two.out.find("(rank 1 of 2)"), std::string::npos) << two.out;
  EXPECT_EQ(withoutColumns(readFile(d / "one" / "runs.csv"), {"compute_time"}),
            withoutColumns(readFile(d / "two" / "runs.csv"), {"compute_time"}));
  for (const char* f : {"summary.json", "hist_time.svg", "hist_normal_speed.svg", "hist_impulse.svg", "hist_clearance.svg",
                        "scatter_speed_impulse.svg"}) {
    EXPECT_EQ(readFile(d / "one" / f), readFile(d / "two" / f)) << f;
  }
  fs::remove_all(d);
}

TEST_F(Mpi, BenchOnTwoRanksEqualsOneProcess) {
  const fs::path d = scratchDir("mpi", "bench");
  const std::string args = "bench '" + kProblems + "/suite/t1_right_inner.yaml' '" + kProblems +
                           "/suite/t1_noisy_sensor.yaml' --seeds 2";
  const auto one = runSymdock(args + " --out '" + (d / "one").string() + "'");
  ASSERT_EQ(one.code, 0) << one.err;
  const Shell two = sh(mpirun(args + " --jobs 1 --out '" + (d / "two").string() + "'"));
  ASSERT_EQ(two.code, 0) << two.out;
  EXPECT_NE(two.out.find("symdock-mpi: 2 ranks"), std::string::npos) << two.out;
  const auto strip = [](const std::string& csv) { return withoutColumns(csv, {"sampling_time", "compute_time"}); };
  EXPECT_EQ(strip(readFile(d / "one" / "results.csv")), strip(readFile(d / "two" / "results.csv")));
  const auto md = [](const std::string& s) { return s.substr(0, s.find("## Compute time")); };
  EXPECT_EQ(md(readFile(d / "one" / "summary.md")), md(readFile(d / "two" / "summary.md")));
  EXPECT_EQ(readFile(d / "one" / "summary.svg"), readFile(d / "two" / "summary.svg"));
  // The OMPL logs differ only in the start date and the times (the first field of a run, the total).
  for (const char* log : {"ompl_t1_right_inner.log", "ompl_t1_noisy_sensor.log"}) {
    auto norm = [](const std::string& s) {
      std::stringstream in(s);
      std::string line, out;
      while (std::getline(in, line)) {
        if (line.rfind("Starting at", 0) == 0 || line.find("seconds spent") != std::string::npos) continue;
        const auto semi = line.find("; ");
        out += (semi != std::string::npos && line.back() == ' ' ? line.substr(semi) : line) + "\n";
      }
      return out;
    };
    EXPECT_EQ(norm(readFile(d / "one" / log)), norm(readFile(d / "two" / log))) << log;
  }
  fs::remove_all(d);
}
