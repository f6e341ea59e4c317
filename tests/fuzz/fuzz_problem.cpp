// libFuzzer target: no problem file may end in an internal error, a hang or a crash.
//
// The input bytes are YAML text for parseProblem(text, "fuzz"). ProblemError is the expected
// rejection. A problem that validates then goes through the library calls behind the three
// commands, bounded so that one input takes seconds:
//   (a) `symdock workspace`: the symmetric model, the workspace summary, the inner ellipse, the
//       fold images, the initial Jacobian and singularity class, D and the inside tests;
//   (b) `symdock simulate`: simulateDocking() with at most kSimulatedTime of simulated time, with a
//       controller and drive chosen from the input's hash (all of them get covered);
//   (c) `symdock plan`: plan() with small sampling, Ipopt and collocation budgets.
// (b) and (c) run for chains of at most kMaxFuzzLinks links.
// Any other exception escaping is a finding (the CLI would exit 1, "internal error"): it is
// printed and the target aborts, so libFuzzer reports it and keeps the input. Sanitizer reports
// (ASan, UBSan) abort the same way. Statuses (timeout, singular, solver failure, no path, ...) are
// legitimate outcomes, not findings.
#include "dynamics/controllers.hpp"
#include "dynamics/problem_setup.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/singularity.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "planner/plan.hpp"
#include "problems/problem.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <string>
#include <string_view>

namespace {

using namespace symdock;

// Budgets: one valid input should take a few seconds under the sanitizers and the coverage
// instrumentation (10-20x slower than Release), well below run.sh's -timeout of 20 s.
constexpr double kSimulatedTime = 2.0;        ///< [s] cap of the closed-loop simulation ...
constexpr double kSimulatedSamples = 50.0;    ///< ... and at most this many samples of control.sampling_time
constexpr double kPlanHorizon = 20.0;         ///< [s] cap of planning.time_limit (the longest manoeuvre)
constexpr double kSamplingBudget = 0.2;       ///< [s] wall clock of the sampling planner
constexpr unsigned kSamplingIterations = 2000;
constexpr std::size_t kGoalStates = 4;        ///< IK goal configurations (each one an IK solve)
constexpr int kIpoptIterations = 15;
constexpr double kIpoptCpuTime = 1.0;         ///< [s]
constexpr int kNodes = 5;                     ///< collocation nodes
constexpr std::size_t kBoundBoxes = 2000;      ///< box budgets of the certified bound (plan.hpp PlanOptions::bound)
/// Stages (b) and (c) only up to this many links: the validator admits up to 101, and the bounded
/// stages grow with n (the 41-link seed: ~10 s here, most of it in the sampling stage's IK and path
/// simplification, which its time_limit does not bound). The test suite plans that problem.
constexpr int kMaxFuzzLinks = 24;

[[noreturn]] void finding(const char* stage, const char* what) {
  std::fprintf(stderr, "fuzz_problem: FINDING in %s: uncaught exception: %s\n", stage, what);
  std::fflush(stderr);
  std::abort();
}

/// SYMDOCK_FUZZ_VERBOSE set: each stage's wall-clock time on stderr (for slow inputs).
const bool kVerbose = std::getenv("SYMDOCK_FUZZ_VERBOSE") != nullptr;

template <class F>
void guarded(const char* stage, F&& f) {
  try {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    if (kVerbose) {
      std::fprintf(stderr, "fuzz_problem: %s %.3f s\n", stage,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  } catch (const std::exception& e) {
    finding(stage, e.what());
  } catch (...) {
    finding(stage, "(not a std::exception)");
  }
}

void workspaceSummary(const DockingProblem& problem) {
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const WorkspaceSummary ws = summarizeWorkspace(model);
  const Ellipse ellipse = innerEllipse(model);
  (void)ws;
  (void)workspaceBoundary(model, 400);
  (void)ellipsePolygon(ellipse, 720);
  for (const auto& pattern : foldPatterns(model, 16)) (void)foldImage(model, pattern, 600);
  VecX q(model.N);
  symmetricJoints(model.n_links, problem.initial.joints, q);
  VecX psi(problem.chain.numLinks());
  absoluteAngles(0.0, problem.initial.joints, psi);
  Points2 P;
  jointPositions(problem.chain, psi, P);
  (void)measuredFrame(problem.chain, P);
  (void)endA(model, q);
  SymmetricData data(model);
  computeJacobian(model, data, q);
  (void)jacobianDeterminant(data);
  (void)classifySingularity(model, q);
  const Vec2& target = problem.target.position;
  (void)dockingMeasure(model, target);
  (void)insideEllipse(model, target);
  (void)insideWorkspace(model, target);
}

void simulate(const DockingProblem& problem, std::size_t hash) {
  DockingTask task = dockingTask(problem);
  task.time_limit = std::min({task.time_limit, kSimulatedTime, kSimulatedSamples * task.sampling_time});
  task.trace_substeps = 8;  // as the CLI
  ControllerOptions co;
  const ControllerKind kinds[] = {ControllerKind::Symmetric, ControllerKind::Semisymmetric, ControllerKind::Conventional};
  co.kind = kinds[hash % 3];
  const Drive drive = (hash / 3) % 2 == 0 ? Drive::Kinematic : Drive::Torque;
  (void)simulateDocking(problem.chain, co, task, simulatorOptions(problem, drive));
}

void planBounded(DockingProblem problem, std::size_t hash) {
  problem.planning.time_limit = std::min(problem.planning.time_limit, kPlanHorizon);
  PlanOptions po;
  po.objective = problem.planning.objective;
  po.sampling.time_limit = kSamplingBudget;
  po.sampling.max_iterations = kSamplingIterations;
  po.sampling.max_goal_states = kGoalStates;
  po.ipopt.max_iter = kIpoptIterations;
  po.ipopt.max_cpu_time = kIpoptCpuTime;
  po.collocation.nodes = kNodes;
  po.bound.max_boxes = kBoundBoxes;
  po.bound.max_contact_boxes = kBoundBoxes;
  po.compare_resolved_rate = false;
  if (kVerbose) po.on_stage = [](int stage, const std::string& line) { std::fprintf(stderr, "  [%d/3] %s\n", stage, line.c_str()); };
  po.validation.simulator = simulatorOptions(problem, (hash / 6) % 2 == 0 ? Drive::Kinematic : Drive::Torque);
  (void)plan(problem, po);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  DockingProblem problem;
  try {
    problem = parseProblem(text, "fuzz");
  } catch (const ProblemError&) {
    return 0;  // the expected rejection: exit 3 in the CLI
  } catch (const std::exception& e) {
    finding("parseProblem", e.what());
  }
  const std::size_t hash = std::hash<std::string_view>{}(std::string_view(text));
  guarded("workspace", [&] { workspaceSummary(problem); });
  if (problem.chain.numLinks() > kMaxFuzzLinks) return 0;
  guarded("simulate", [&] { simulate(problem, hash); });
  guarded("plan", [&] { planBounded(problem, hash); });
  return 0;
}
