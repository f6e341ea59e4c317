// The planner's run-time modules (docs/architecture.md "The run-time modules"): no symdock binary
// links OMPL or Ipopt (libsymdock_ompl.so and libsymdock_ipopt.so do), and the modules need no
// symbol of the core; a process maps OMPL only once it runs a sampling planner (not for a certified
// straight motion) and Ipopt only once it makes an IpoptSolver (its BLAS preloaded), and loads each
// module once; a binary copied where a module is not (or is broken)
// refuses to plan with one line naming the module's path and dlerror(), exit 20, and nothing
// written, while the commands that do not plan work; the modules are found beside the binary
// (../lib/symdock), never through LD_LIBRARY_PATH.
#include "cli_runner.hpp"
#include "collocation_fixtures.hpp"

#include "planner/ipopt_module_detail.hpp"
#include "planner/ipopt_solver.hpp"
#include "planner/module_loader_detail.hpp"
#include "planner/ompl_module_detail.hpp"
#include "planner/sampling.hpp"
#include "problems/errors.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>
#include <link.h>
#include <nlohmann/json.hpp>

#include <algorithm>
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

/// A planner module: its name in errors, its file and the library only it links.
struct Module {
  const char* what;
  const char* file;
  const char* library;  ///< the start of the linked library's file name
  const char* symbol;
  const char* problem;  ///< a shipped problem whose plan needs the module
};
// Table 1's straight joint motion certifies, so its plan runs no sampling planner (sampling.hpp,
// "Straight first"); blocked_four_link's does not.
const Module kOmpl{"OMPL", symdock::ompl_module::kFile, "libompl", symdock::ompl_module::kSymbol, "blocked_four_link.yaml"};
const Module kIpopt{"Ipopt", symdock::ipopt_module::kFile, "libipopt", symdock::ipopt_module::kSymbol,
                    "matunaga_four_link.yaml"};
const Module kModules[] = {kOmpl, kIpopt};

using symdock::testing::lastLine;
using symdock::testing::needed;
using symdock::testing::shell;

/// The build tree's module folder (build/lib/symdock), as the loader of this test program finds it.
fs::path moduleFolder() {
  for (const fs::path& d : symdock::module_detail::moduleFolders()) {
    if (fs::exists(d / kOmpl.file)) return d;
  }
  ADD_FAILURE() << "no " << kOmpl.file << " in the loader's folders";
  return {};
}

/// The file names of this process's loaded objects, in the order they were loaded (dl_iterate_phdr).
std::vector<std::string> loadedObjects() {
  std::vector<std::string> names;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) {
        static_cast<std::vector<std::string>*>(data)->push_back(
            info->dlpi_name != nullptr ? fs::path(info->dlpi_name).filename().string() : std::string());
        return 0;
      },
      &names);
  return names;
}

/// How many loaded objects of this process are the file `name`.
int loadedCount(const std::string& name) {
  const std::vector<std::string> names = loadedObjects();
  return static_cast<int>(std::count(names.begin(), names.end(), name));
}

/// The position of the file `name` among this process's loaded objects, -1 when it is not loaded.
int loadPosition(const std::string& name) {
  const std::vector<std::string> names = loadedObjects();
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

using symdock::testing::mapped;

TEST(PlannerModules, NoSymdockBinaryLinksOmplOrIpoptButTheirModulesDoWithoutCoreSymbols) {
  symdock::testing::expectNoCoreBinaryLoads(kBinary, {"libompl", "libipopt", "libdmumps", "libscotch", "libgfortran"});
  for (const Module& m : kModules) {
    SCOPED_TRACE(m.what);
    const fs::path module = moduleFolder() / m.file;
    EXPECT_NE(needed(module).find(std::string(m.library) + ".so"), std::string::npos) << needed(module);
    const RunResult symbols = shell("nm -D --defined-only '" + module.string() + "' | grep -c ' T '");
    EXPECT_EQ(symbols.out, "1\n") << "the module exports one function";
    const RunResult exported = shell("nm -D --defined-only '" + module.string() + "' | grep ' T '");
    EXPECT_NE(exported.out.find(m.symbol), std::string::npos) << exported.out;
    // Every symbol it uses comes from its libraries: none of the core's (static, not in the module).
    const RunResult undefined = shell("nm -DC --undefined-only '" + module.string() + "'");
    EXPECT_EQ(undefined.code, 0) << undefined.err;
    EXPECT_EQ(undefined.out.find("symdock"), std::string::npos) << undefined.out;
  }
}

TEST(PlannerModules, EachIsLoadedOnItsFirstUseOnlyAndOnce) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // a fresh process, which has loaded nothing yet
  EXPECT_EXIT(
      {
        using namespace symdock;
        const DockingProblem problem = loadProblem(kTable1.string());
        if (mapped(kOmpl.library) || loadedCount(kOmpl.file) != 0) std::exit(1);
        const VecX q0 = testing_fixtures::startPosture(problem);
        // The certified straight motion first: no planner, no OMPL.
        const SamplingResult straight = planJointPath(problem, q0);
        if (straight.status != SamplingResult::Status::Solved || mapped(kOmpl.library) || loadedCount(kOmpl.file) != 0) {
          std::exit(5);
        }
        SamplingOptions planner;
        planner.straight_first = false;
        const SamplingResult a = planJointPath(problem, q0, planner);
        const ompl_module::OmplModule* first = &ompl_module::omplModule();
        const SamplingResult b = planJointPath(problem, q0, planner);
        const bool once = loadedCount(kOmpl.file) == 1 && first == &ompl_module::omplModule();
        const bool same = a.status == SamplingResult::Status::Solved && a.path == b.path;
        if (!mapped(kOmpl.library) || !once || !same) std::exit(2);
        // Sampling loads no Ipopt; the first IpoptSolver does, once.
        if (mapped(kIpopt.library) || loadedCount(kIpopt.file) != 0) std::exit(3);
        { const IpoptSolver solver; }
        const ipopt_module::IpoptModule* ipopt = &ipopt_module::ipoptModule();
        const IpoptSolver again;
        const bool ipopt_once = loadedCount(kIpopt.file) == 1 && ipopt == &ipopt_module::ipoptModule();
        // The BLAS was preloaded (module_loader_detail.hpp): loaded before the module, and once.
        const bool preloaded = loadedCount(ipopt_module::kBlasSoname) == 1 &&
                               loadPosition(ipopt_module::kBlasSoname) < loadPosition(kIpopt.file);
        std::exit(mapped(kIpopt.library) && ipopt_once && preloaded ? 0 : 4);
      },
      ::testing::ExitedWithCode(0), "");
}

// A preload that cannot be loaded is skipped; the module loads.
TEST(PlannerModules, AMissingPreloadIsSkipped) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        const symdock::module_detail::LoadedModule m = symdock::module_detail::loadModule(
            kOmpl.file, kOmpl.symbol, kOmpl.what, {"libsymdock_no_such_library.so.7"});
        std::exit(m.entry != nullptr && m.error.empty() ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

/// A copy of symdock with every module but GetParam() beside it.
class PlannerModuleCopy : public ::testing::TestWithParam<Module> {
 protected:
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = symdock::testing::scratchDir("planner_modules", name.substr(0, name.find('/')) + "_" + GetParam().what);
    bin_ = dir_ / "bin" / "symdock";
    lib_ = dir_ / "lib" / "symdock";
    fs::create_directories(dir_ / "bin");
    fs::create_directories(lib_);
    fs::copy_file(kBinary, bin_);
    // Every module but the one under test beside the copy.
    for (const auto& e : fs::directory_iterator(moduleFolder())) {
      if (e.path().filename() != GetParam().file) fs::copy_file(e.path(), lib_ / e.path().filename());
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// The problem whose plan needs the module under test.
  static fs::path problem() { return fs::path(SYMDOCK_PROBLEMS_DIR) / GetParam().problem; }
  RunResult run(const std::string& args, const std::string& env = "") const {
    return shell(env + " '" + bin_.string() + "' " + args);
  }
  /// The one error line of a refused plan: exit 20, names `module` and dlerror's cause.
  void expectModuleError(const RunResult& r, const fs::path& module, const std::string& cause) const {
    EXPECT_EQ(r.code, symdock::kExitModule) << r.err;
    const std::string line = lastLine(r.err);
    EXPECT_EQ(line.rfind("symdock: error: ", 0), 0u) << r.err;
    EXPECT_NE(line.find(std::string("the ") + GetParam().what + " module " + module.string() + " cannot be loaded: "), std::string::npos)
        << r.err;
    EXPECT_NE(line.find(cause), std::string::npos) << r.err;
    EXPECT_EQ(lineCount(r.err.substr(r.err.find("symdock: error: "))), 1) << r.err;
  }

  fs::path dir_, bin_, lib_;
};

TEST_P(PlannerModuleCopy, WithoutTheModulePlanIsOneLineWithExit20AndTheOtherCommandsWork) {
  const fs::path module = lib_ / GetParam().file, out = dir_ / "plan";
  const std::string cause = module.string() + ": cannot open shared object file: No such file or directory";
  const RunResult p = run("plan '" + problem().string() + "' --out '" + out.string() + "'");
  expectModuleError(p, module, cause);
  EXPECT_NE(p.err.find("(searched " + (dir_ / "bin").string() + ", " + lib_.string() + ")"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(out));
  const RunResult j = run("plan '" + problem().string() + "' --json");
  EXPECT_EQ(j.code, symdock::kExitModule);
  const nlohmann::json error = nlohmann::json::parse(j.out);  // the one error object (docs/exit-codes.md)
  EXPECT_EQ(error["status"], "error");
  EXPECT_EQ(error["exit_code"], symdock::kExitModule);
  EXPECT_EQ("symdock: error: " + error["error"].get<std::string>(), lastLine(j.err));
  // Never through LD_LIBRARY_PATH: the build tree's module there is not used.
  expectModuleError(run("plan '" + problem().string() + "'", "LD_LIBRARY_PATH='" + moduleFolder().string() + "'"), module, cause);
  EXPECT_EQ(run("--version").code, 0);
  EXPECT_EQ(run("workspace '" + problem().string() + "'").code, 0);
  EXPECT_EQ(run("simulate '" + problem().string() + "'").code, 0);
  if (GetParam().file == kOmpl.file) {  // a plan whose straight motion certifies needs no OMPL
    const RunResult t1 = run("plan '" + kTable1.string() + "' --json");
    EXPECT_EQ(t1.code, 0) << t1.err;
  }
}

TEST_P(PlannerModuleCopy, ABrokenModuleIsNamedWithDlerror) {
  const fs::path module = lib_ / GetParam().file;
  std::ofstream(module) << std::string(200, 'x');  // longer than an ELF header
  expectModuleError(run("plan '" + problem().string() + "'"), module, module.string() + ": invalid ELF header");
  // A shared object without the module's function.
  fs::remove(module);
  const RunResult libm = shell("ldd '" + kBinary.string() + "' | awk '/libm\\.so/ {print $3}'");
  fs::copy_file(libm.out.substr(0, libm.out.find('\n')), module);
  expectModuleError(run("plan '" + problem().string() + "'"), module, std::string("undefined symbol: ") + GetParam().symbol);
}

TEST_P(PlannerModuleCopy, TheModuleBesideTheCopiedBinaryPlansAsTheBuildTreesDoes) {
  fs::copy_file(moduleFolder() / GetParam().file, lib_ / GetParam().file);
  const RunResult mine = run("plan '" + problem().string() + "' --json", "env -u LD_LIBRARY_PATH");
  ASSERT_EQ(mine.code, 0) << mine.err;
  const RunResult theirs = shell("'" + kBinary.string() + "' plan '" + problem().string() + "' --json");
  ASSERT_EQ(theirs.code, 0) << theirs.err;
  const nlohmann::json a = nlohmann::json::parse(mine.out), b = nlohmann::json::parse(theirs.out);
  EXPECT_EQ(a["duration"], b["duration"]);
  EXPECT_EQ(a["stages"]["sampling"]["path_length"], b["stages"]["sampling"]["path_length"]);
  EXPECT_EQ(a["stages"]["sampling"]["waypoints"], b["stages"]["sampling"]["waypoints"]);
  EXPECT_EQ(a["stages"]["optimization"]["iterations"], b["stages"]["optimization"]["iterations"]);
}

INSTANTIATE_TEST_SUITE_P(Each, PlannerModuleCopy, ::testing::ValuesIn(kModules),
                         [](const ::testing::TestParamInfo<Module>& i) { return std::string(i.param.what); });

}  // namespace
