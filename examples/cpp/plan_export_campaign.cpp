// Plans a docking, writes its plan directory, exports it for flight software, verifies the export
// by a replay on the true dynamics, and flies a small Monte Carlo campaign of the plan's tracker.
//   plan_export_campaign PROBLEM.yaml OUT_DIR
#include <campaign/montecarlo.hpp>
#include <handoff/checksum.hpp>
#include <handoff/export.hpp>
#include <handoff/plan_directory.hpp>
#include <handoff/verify.hpp>
#include <planner/plan.hpp>
#include <problems/errors.hpp>
#include <problems/problem.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s PROBLEM.yaml OUT_DIR\n", argv[0]);
    return symdock::kExitUsage;
  }
  try {
    const std::string bytes = symdock::readBytes(argv[1], symdock::kExitProblem);
    const symdock::DockingProblem problem = symdock::parseProblem(bytes, argv[1]);
    const symdock::PlanOptions options = symdock::planOptions(problem, symdock::PlanRequest{});
    const symdock::PlanResult r = symdock::plan(problem, options);
    if (r.status != symdock::PlanStatus::Planned) {
      std::fprintf(stderr, "%s: %s\n", symdock::toString(r.status), r.message.c_str());
      return symdock::planExitCode(r.status);
    }
    const std::filesystem::path dir = std::filesystem::path(argv[2]) / "plan";
    symdock::savePlanDirectory(dir, problem, bytes, r, symdock::planRunInfo(options));
    const symdock::ExportReport e = symdock::exportPlan(dir, "hdf5");
    const symdock::VerifyReport v = symdock::verifyExport(e.file, std::filesystem::path(argv[1]));
    std::printf("%s: T = %.4f s (certified bound %.4f s), %d samples in %s, crc32 %s, replay %s\n",
                problem.name.c_str(), r.optimization->duration, r.lowerBound().value_or(0.0), e.sample_count,
                e.file.c_str(), e.crc32.c_str(), v.exitCode() == symdock::kExitSuccess ? "captured" : "missed");

    symdock::MonteCarloOptions mc;
    mc.problem = argv[1];
    mc.runs = 20;
    mc.jobs = 2;
    const symdock::MonteCarloResult m = symdock::montecarlo(mc);
    const symdock::MethodSummary& tracker = m.summary.methods[0];  // kMontecarloMethodNames[0]: "tracker"
    std::printf("montecarlo: the tracker docked %zu of %zu dispersed true chains\n", tracker.docked.count, m.runs.size());
    return 0;
  } catch (const symdock::Error& err) {
    std::fprintf(stderr, "error: %s\n", err.what());
    return err.code();
  }
}
