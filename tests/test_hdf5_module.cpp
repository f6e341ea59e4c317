// The HDF5 module (docs/architecture.md "The HDF5 module"): no symdock binary links libhdf5 (the
// module does); a process maps libhdf5 only once it writes or reads the hdf5 format; a binary
// copied where the module is not (or is broken) refuses the hdf5 format with one line naming the
// module's path and dlerror(), exit 4 for export and 12 for verify, and nothing written, while every
// other format works; the module is found beside the binary (../lib/symdock), never through
// LD_LIBRARY_PATH.
#include "cli_runner.hpp"
#include "handoff_fixtures.hpp"

#include "handoff/export_formats.hpp"
#include "handoff/export_metadata.hpp"
#include "handoff/hdf5_module_detail.hpp"
#include "handoff/sample_table.hpp"
#include "problems/errors.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using symdock::testing::lineCount;
using symdock::testing::readFile;
using symdock::testing::RunResult;

const fs::path kBinary = SYMDOCK_BINARY;
const fs::path kTable1 = fs::path(SYMDOCK_PROBLEMS_DIR) / "matunaga_four_link.yaml";

using symdock::testing::lastLine;
using symdock::testing::needed;
using symdock::testing::shell;

/// The one error line of a refused hdf5 export or verify: it names `module` and dlerror's cause.
void expectModuleError(const RunResult& r, int code, const fs::path& module, const std::string& cause) {
  EXPECT_EQ(r.code, code) << r.err;
  const std::string line = lastLine(r.err);
  EXPECT_EQ(line.rfind("symdock: error: ", 0), 0u) << r.err;
  EXPECT_NE(line.find("the HDF5 module " + module.string() + " cannot be loaded: "), std::string::npos) << r.err;
  EXPECT_NE(line.find(cause), std::string::npos) << r.err;
  EXPECT_EQ(lineCount(r.err.substr(r.err.find("symdock: error: "))), 1) << r.err;
}

TEST(H5Module, NoSymdockBinaryLinksHdf5ButTheModuleDoes) {
  symdock::testing::expectNoCoreBinaryLoads(kBinary, {"libhdf5"});
  const std::string module = symdock::export_detail::hdf5Module().path;
  ASSERT_TRUE(fs::exists(module)) << module;
  EXPECT_NE(needed(module).find("libhdf5_serial.so"), std::string::npos) << needed(module);
  const RunResult symbols = shell("nm -D --defined-only '" + module + "' | grep -c ' T '");
  EXPECT_EQ(symbols.out, "1\n") << "the module exports one function";
}

/// Whether libhdf5 is mapped into this process.
bool hdf5Mapped() { return symdock::testing::mapped("libhdf5"); }

TEST(H5Module, LoadedOnTheFirstHdf5WriteOnly) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // a fresh process, which has loaded nothing yet
  EXPECT_EXIT(
      {
        using namespace symdock;
        const std::string bytes = readBytes(kTable1, kExitProblem);
        const DockingProblem problem = parseProblem(bytes, kTable1.string());
        const PlanData data = handoff_test::smoothPlan(problem, bytes, 3.3);
        const SampleTable table = sampleTable(problem, data, 50.0);
        auto render = [&](const std::string& format) {
          return renderExport(format, exportMetadata(problem, data, table, 50.0, format, "2026-12-17T11:00:00.000Z",
                                                     "2026-12-17T12:00:00.000000000"),
                              table);
        };
        for (const std::string format : {"csv", "json", "c-header", "ros2", "ccsds-aem"}) {
          readExport("x", render(format));
          if (hdf5Mapped()) std::exit(1);
        }
        const ExportFile f = readExport("x.h5", render("hdf5"));
        const export_detail::Hdf5Module& m = export_detail::hdf5Module();
        const bool besideTheBinaries = fs::path(m.path).parent_path().filename() == "symdock" &&
                                       fs::equivalent(fs::path(m.path).parent_path().parent_path().parent_path(),
                                                      kBinary.parent_path().parent_path());
        std::exit(hdf5Mapped() && m.api != nullptr && f.table.crc() == table.crc() && besideTheBinaries ? 0 : 2);
      },
      ::testing::ExitedWithCode(0), "");
}

class H5ModuleCopy : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = symdock::testing::scratchDir("h5module", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    bin_ = dir_ / "bin" / "symdock";
    plan_ = dir_ / "plan";
    h5_ = dir_ / "plan.h5";
    fs::create_directories(dir_ / "bin");
    fs::copy_file(kBinary, bin_);
    const RunResult p = shell("'" + kBinary.string() + "' plan '" + kTable1.string() + "' --out '" + plan_.string() + "'");
    ASSERT_EQ(p.code, 0) << p.err;
    const RunResult e = shell("'" + kBinary.string() + "' export '" + plan_.string() + "' --format hdf5 --out '" + h5_.string() + "'");
    ASSERT_EQ(e.code, 0) << e.err;
    // The module's place for the copy: named by the error of a copy that has none.
    const RunResult r = run("export '" + plan_.string() + "' --format hdf5 --out '" + (dir_ / "x.h5").string() + "'");
    const std::string line = lastLine(r.err), head = "the HDF5 module ";
    const auto a = line.find(head);
    ASSERT_NE(a, std::string::npos) << r.err;
    module_ = line.substr(a + head.size(), line.find(' ', a + head.size()) - a - head.size());
  }
  void TearDown() override { fs::remove_all(dir_); }
  RunResult run(const std::string& args, const std::string& env = "") const {
    return shell(env + " '" + bin_.string() + "' " + args);
  }

  fs::path dir_, bin_, plan_, h5_;
  fs::path module_;  ///< where the copied binary looks for the module (its library folder)
};

TEST_F(H5ModuleCopy, WithoutTheModuleHdf5IsOneLineWithItsExitCodeAndTheOtherFormatsWork) {
  // The library folder beside bin/, as in the build tree.
  EXPECT_EQ(fs::relative(module_, dir_), fs::relative(symdock::export_detail::hdf5Module().path, kBinary.parent_path().parent_path()));
  const fs::path out = dir_ / "out.h5";
  const std::string cause = module_.string() + ": cannot open shared object file: No such file or directory";
  const RunResult e = run("export '" + plan_.string() + "' --format hdf5 --out '" + out.string() + "'");
  expectModuleError(e, symdock::kExitOutput, module_, cause);
  EXPECT_NE(e.err.find("(searched " + (dir_ / "bin").string() + ", " + module_.parent_path().string() + ")"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(out));
  const RunResult j = run("export '" + plan_.string() + "' --format hdf5 --json --out '" + out.string() + "'");
  EXPECT_EQ(j.code, symdock::kExitOutput);
  const nlohmann::json error = nlohmann::json::parse(j.out);  // the one error object (docs/exit-codes.md)
  EXPECT_EQ(error["status"], "error");
  EXPECT_EQ(error["exit_code"], symdock::kExitOutput);
  EXPECT_EQ("symdock: error: " + error["error"].get<std::string>(), lastLine(j.err));
  EXPECT_NE(error["error"].get<std::string>().find(cause), std::string::npos) << j.out;
  EXPECT_FALSE(fs::exists(out));
  expectModuleError(run("verify '" + h5_.string() + "'"), symdock::kExitCrc, module_, cause);
  // Never through LD_LIBRARY_PATH: the build tree's module there is not used.
  expectModuleError(run("export '" + plan_.string() + "' --format hdf5 --out '" + out.string() + "'",
                        "LD_LIBRARY_PATH='" + module_.parent_path().string() + ":" +
                            fs::path(symdock::export_detail::hdf5Module().path).parent_path().string() + "'"),
                    symdock::kExitOutput, module_, cause);
  for (const std::string format : {"csv", "json", "c-header", "ros2", "ccsds-aem", "flight-c"}) {
    const fs::path o = dir_ / ("out." + format);
    const RunResult x = run("export '" + plan_.string() + "' --format " + format + " --out '" + o.string() + "'");
    EXPECT_EQ(x.code, 0) << format << ": " << x.err;
    const RunResult v = run("verify '" + o.string() + "'");
    EXPECT_EQ(v.code, 0) << format << ": " << v.err;
  }
  EXPECT_EQ(run("--version").code, 0);
  EXPECT_EQ(run("workspace '" + kTable1.string() + "'").code, 0);
}

TEST_F(H5ModuleCopy, ABrokenModuleIsNamedWithDlerror) {
  fs::create_directories(module_.parent_path());
  std::ofstream(module_) << std::string(200, 'x');  // longer than an ELF header
  const fs::path out = dir_ / "out.h5";
  const RunResult e = run("export '" + plan_.string() + "' --format hdf5 --out '" + out.string() + "'");
  expectModuleError(e, symdock::kExitOutput, module_, module_.string() + ": invalid ELF header");
  EXPECT_FALSE(fs::exists(out));
  // A shared object without the module's function.
  fs::remove(module_);
  const RunResult libm = shell("ldd '" + kBinary.string() + "' | awk '/libm\\.so/ {print $3}'");
  fs::copy_file(libm.out.substr(0, libm.out.find('\n')), module_);
  expectModuleError(run("verify '" + h5_.string() + "'"), symdock::kExitCrc, module_, "undefined symbol: symdock_hdf5_module_api");
}

TEST_F(H5ModuleCopy, TheModuleBesideTheCopiedBinaryIsFound) {
  fs::create_directories(module_.parent_path());
  fs::copy_file(symdock::export_detail::hdf5Module().path, module_);
  const fs::path out = dir_ / "out.h5";
  const RunResult e = run("export '" + plan_.string() + "' --format hdf5 --out '" + out.string() + "'", "env -u LD_LIBRARY_PATH");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(readFile(out).rfind("\x89HDF\r\n\x1a\n", 0), 0u);
  const RunResult v = run("verify '" + out.string() + "' --problem '" + kTable1.string() + "'");
  EXPECT_EQ(v.code, 0) << v.err;
  // Through a symbolic link to the binary too (the module is beside the real file).
  fs::create_directories(dir_ / "links");
  fs::create_symlink(bin_, dir_ / "links" / "symdock");
  const RunResult s = shell("'" + (dir_ / "links" / "symdock").string() + "' verify '" + out.string() + "'");
  EXPECT_EQ(s.code, 0) << s.err;
}

}  // namespace
