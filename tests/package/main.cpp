// A downstream program built against an installed symdock (find_package(symdock)): each check
// uses one part of the installed libraries and prints one line that tests/CMakeLists.txt expects.
//   consumer PROBLEM_YAML SCRATCH_DIR
#include <campaign/montecarlo.hpp>
#include <campaign/statistics.hpp>
#include <dynamics/multibody.hpp>
#include <dynamics/problem_setup.hpp>
#include <handoff/checksum.hpp>
#include <handoff/export.hpp>
#include <handoff/plan_directory.hpp>
#include <handoff/verify.hpp>
#include <kinematics/symmetric_model.hpp>
#include <planner/plan.hpp>
#include <planner/trajectory.hpp>
#include <problems/errors.hpp>
#include <problems/problem.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

namespace {

/// kinematics, dynamics, planner: closed forms of a homogeneous 4-link chain.
void checkKinematics() {
  symdock::ChainModel c;
  c.links.assign(4, symdock::Link{0.3, 1.0, 0.01, 0.5, 0.0});
  const auto m = symdock::makeSymmetricModel(c);
  const symdock::FloatingChain f(c);
  // M = (0.75, 0.25), b = (0.75 + 0.25) * 0.3 = 0.3. Rest-to-rest over 1 rad with a = 1 rad/s^2 and
  // v = 10 rad/s: triangular, T = 2 sqrt(D / a) = 2.
  std::printf("b = %.4f n = %d T = %.4f\n", m.ellipseB(), f.n, symdock::minimumJointTime(1.0, 10.0, 1.0, 0.0));
}

/// handoff: plan the problem, save its plan directory, export it to csv and verify it with the replay.
void checkHandoff(const std::string& problem_file, const std::filesystem::path& scratch) {
  const std::string bytes = symdock::readBytes(problem_file, symdock::kExitProblem);
  const symdock::DockingProblem problem = symdock::parseProblem(bytes, problem_file);
  symdock::PlanOptions options;
  options.objective = problem.planning.objective;
  options.validation.simulator = symdock::simulatorOptions(problem, symdock::Drive::Kinematic);
  const symdock::PlanResult result = symdock::plan(problem, options);
  if (result.status != symdock::PlanStatus::Planned) {
    std::printf("handoff: plan %s: %s\n", symdock::toString(result.status), result.message.c_str());
    return;
  }
  const std::filesystem::path dir = scratch / "plan";
  symdock::savePlanDirectory(dir, problem, bytes, result, symdock::planRunInfo(options));
  const symdock::ExportReport e = symdock::exportPlan(dir, "csv");
  const symdock::VerifyReport v = symdock::verifyExport(e.file, std::filesystem::path(problem_file));
  std::printf("handoff: %s planned, exported %d samples (csv, crc32 %s) and verified: replay %s\n", problem.name.c_str(),
              e.sample_count, v.crc32.c_str(), v.exitCode() == symdock::kExitSuccess ? "captured" : "missed");
}

/// campaign: a 10-run Monte Carlo of the problem (default dispersions) and the Wilson interval of
/// its tracker's docked rate.
void checkCampaign(const std::string& problem_file) {
  symdock::MonteCarloOptions options;
  options.problem = problem_file;
  options.runs = 10;
  options.jobs = 2;
  const symdock::MonteCarloResult r = symdock::montecarlo(options);
  const std::size_t docked = r.summary.methods[0].docked.count;
  const symdock::Interval w = symdock::wilsonInterval(docked, r.runs.size());
  std::printf("campaign: %zu of %zu runs, tracker docked %zu (95 %% Wilson [%.3f, %.3f])\n", r.runs.size(), r.planned,
              docked, w.low, w.high);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer PROBLEM_YAML SCRATCH_DIR\n");
    return 2;
  }
  try {
    checkKinematics();
    checkHandoff(argv[1], argv[2]);
    checkCampaign(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
