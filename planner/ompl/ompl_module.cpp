// symdock — the OMPL module libsymdock_ompl.so (planner/ompl_module_detail.hpp): one planning call
// of the sampling stage on OMPL, and the module's exported function. Links OMPL; uses no symbol of
// the core (the core's checker through OmplCallbacks).
#include "planner/ompl/seeded_planners.hpp"

#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <mutex>
#include <optional>

namespace symdock::ompl_adapters {

namespace {

using ompl_module::OmplAnswer;
using ompl_module::OmplCallbacks;
using ompl_module::OmplRequest;

double elapsed(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The planning call of planJointPath() (planner/sampling.hpp) from the goal region on: the
/// seeded joint space, the planner and its termination, the solve and the simplifier.
OmplAnswer planOnce(const OmplRequest& r, const OmplCallbacks& callbacks) {
  const int N = r.dimension;
  const auto n = static_cast<unsigned>(N);
  const QuietOmpl quiet(r.quiet);
  SeedSequence seeds(r.seed);
  auto space = std::make_shared<JointSpace>(n);
  ob::RealVectorBounds bounds(n);
  for (unsigned i = 0; i < n; ++i) {
    bounds.setLow(i, r.lower[i]);
    bounds.setHigh(i, r.upper[i]);
  }
  space->setBounds(bounds);
  space->setStateSamplerAllocator(
      [&seeds](const ob::StateSpace* s) -> ob::StateSamplerPtr { return std::make_shared<SeededSampler>(s, seeds.next()); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<OmplValidity>(si, callbacks));
  si->setMotionValidator(std::make_shared<OmplMotion>(si, callbacks));
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::State* s = si->allocState();
    setStateValues(s, r.start.data(), N);
    pdef->addStartState(s);
    si->freeState(s);
  }
  auto goal = std::make_shared<ob::GoalStates>(si);
  for (std::size_t g = 0; g * n < r.goals.size(); ++g) {
    ob::State* s = si->allocState();
    setStateValues(s, r.goals.data() + g * n, N);
    goal->addState(s);
    si->freeState(s);
  }
  pdef->setGoal(goal);
  auto objective = std::make_shared<SeededPathLength>(si);
  if (r.cost_threshold_set) objective->setCostThreshold(ob::Cost(r.cost_threshold));
  pdef->setOptimizationObjective(objective);

  ob::PlannerPtr planner = makePlanner(r.planner, si, r.range, r.prm_round_calls, seeds);
  planner->setProblemDefinition(pdef);
  planner->setup();
  OmplAnswer answer;
  answer.planner = planner->getName();

  std::optional<ob::IterationTerminationCondition> iterations;
  ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(r.time_limit);
  if (r.max_iterations > 0) {
    iterations.emplace(r.max_iterations);
    ptc = ob::plannerOrTerminationCondition(ptc, *iterations);
  }
  const OmplCallbacks* stop = r.watch_deadline ? &callbacks : nullptr;
  if (stop) {
    ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition([stop] { return stop->stopRequested(); }));
  }
  const auto t_solve = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(ptc);
  answer.planning_time = elapsed(t_solve);
  answer.status = status.asString();
  answer.exact = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (!answer.exact) return answer;

  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  if (r.simplify) {
    og::PathGeometric simplified(path);
    SeededSimplifier simplifier(si, goal, objective, seeds.next());
    if (stop) {
      // No forced first round (atLeastOnce = false): one round of shortcuts and B-spline smoothing
      // is many certified motion checks on a long chain.
      simplifier.simplify(simplified, ob::PlannerTerminationCondition([stop] { return stop->stopRequested(); }), false);
    } else {
      simplifier.simplifyMax(simplified);
    }
    if (simplified.check() && goal->isSatisfied(simplified.getStates().back())) path = simplified;
  }
  answer.path.reserve(path.getStateCount() * n);
  for (std::size_t k = 0; k < path.getStateCount(); ++k) {
    const double* v = stateValues(path.getState(static_cast<unsigned>(k)));
    answer.path.insert(answer.path.end(), v, v + N);
  }
  return answer;
}

class Module final : public ompl_module::OmplModule {
 public:
  int abi() const override { return ompl_module::kAbi; }
  OmplAnswer plan(const OmplRequest& request, const OmplCallbacks& callbacks) const override {
    return planOnce(request, callbacks);
  }
  bool setGlobalSeed(std::uint32_t seed) const override {
    static std::mutex mutex;
    static std::optional<std::uint32_t> set;
    const std::lock_guard<std::mutex> lock(mutex);
    if (set) return *set == seed;
    ompl::RNG::setSeed(seed);
    set = seed;
    return true;
  }
  void quietScope(bool open) const override { open ? QuietOmpl::open() : QuietOmpl::close(); }
};

}  // namespace

}  // namespace symdock::ompl_adapters

extern "C" const symdock::ompl_module::OmplModule* symdock_ompl_module_api() {
  static const symdock::ompl_adapters::Module module;
  return &module;
}
