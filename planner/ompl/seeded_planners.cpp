#include "planner/ompl/seeded_planners.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <mutex>
#include <stdexcept>
#include <vector>

namespace symdock::ompl_adapters {

ob::PlannerStatus SerialPRM::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  auto* goal = dynamic_cast<ob::GoalSampleableRegion*>(pdef_->getGoal().get());
  if (goal == nullptr) return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  while (const ob::State* st = pis_.nextStart()) startM_.push_back(addMilestone(si_->cloneState(st)));
  if (startM_.empty()) return ob::PlannerStatus::INVALID_START;
  if (!goal->couldSample()) return ob::PlannerStatus::INVALID_GOAL;
  if (goal->maxSampleCount() > goalM_.size() || goalM_.empty()) {
    const ob::State* st = goalM_.empty() ? pis_.nextGoal(ptc) : pis_.nextGoal();
    if (st != nullptr) goalM_.push_back(addMilestone(si_->cloneState(st)));
    if (goalM_.empty()) return ob::PlannerStatus::INVALID_GOAL;
  }
  if (!sampler_) sampler_ = si_->allocValidStateSampler();
  if (!simpleSampler_) simpleSampler_ = si_->allocStateSampler();
  std::vector<ob::State*> work(kBounceSteps);
  si_->allocStates(work);

  // One round: the outer condition at every call (a time limit interrupts a round; an iteration
  // limit counts these calls), and a call budget: the same sequence of calls for the same seed.
  unsigned long calls = 0, budget = 0;
  const ob::PlannerTerminationCondition round([&] { return ptc() || ++calls > budget; });
  addedNewSolution_ = false;
  bestCost_ = opt_->infiniteCost();
  ob::PathPtr solution;
  for (;;) {
    // PRM::checkForSolution(): goal states not yet in the roadmap (all at once here), then the best
    // start-goal path; true when it meets the objective's cost threshold.
    while (goal->maxSampleCount() > goalM_.size()) {
      const ob::State* st = pis_.nextGoal();
      if (st == nullptr) break;
      goalM_.push_back(addMilestone(si_->cloneState(st)));
    }
    addedNewSolution_ = maybeConstructSolution(startM_, goalM_, solution);
    if (addedNewSolution_ || ptc()) break;
    calls = 0;
    budget = 2 * static_cast<unsigned long>(round_calls_);
    growRoadmap(round, work[0]);
    calls = 0;
    budget = round_calls_;
    expandRoadmap(round, work);
  }
  si_->freeStates(work);
  if (!solution) return ob::PlannerStatus::TIMEOUT;  // no approximate solutions (planJointPath: NoPath)
  ob::PlannerSolution psol(solution);
  psol.setPlannerName(getName());
  psol.setOptimized(opt_, bestCost_, addedNewSolution_);
  pdef_->addSolutionPath(psol);
  return ob::PlannerStatus::EXACT_SOLUTION;
}

namespace {
/// The state of every quiet scope in the process.
struct Shared {
  std::mutex mutex;
  int open = 0;                                ///< quiet scopes open now
  ompl::msg::OutputHandler* saved = nullptr;  ///< the handler before the first of them
};
Shared& shared() {
  static Shared s;
  return s;
}
}  // namespace

void QuietOmpl::open() {
  Shared& s = shared();
  const std::lock_guard<std::mutex> lock(s.mutex);
  if (s.open++ == 0) {
    s.saved = ompl::msg::getOutputHandler();
    ompl::msg::noOutputHandler();
  }
}

void QuietOmpl::close() {
  Shared& s = shared();
  const std::lock_guard<std::mutex> lock(s.mutex);
  if (--s.open == 0) ompl::msg::useOutputHandler(s.saved);
}

ob::PlannerPtr makePlanner(const std::string& name, const ob::SpaceInformationPtr& si, double range,
                           unsigned prm_round_calls, SeedSequence& seeds) {
  if (name == "RRTConnect") {
    auto p = std::make_shared<Seeded<og::RRTConnect>>(si);
    p->seedLocal(seeds.next());
    if (range > 0.0) p->setRange(range);
    return p;
  }
  if (name == "RRT") {
    auto p = std::make_shared<Seeded<og::RRT>>(si);
    p->seedLocal(seeds.next());
    if (range > 0.0) p->setRange(range);
    return p;
  }
  if (name == "RRTstar") {
    auto p = std::make_shared<Seeded<og::RRTstar>>(si);
    p->seedLocal(seeds.next());
    if (range > 0.0) p->setRange(range);
    return p;
  }
  if (name == "BITstar") return std::make_shared<og::BITstar>(si);
  if (name == "PRM") return std::make_shared<SerialPRM>(si, false, seeds.next(), prm_round_calls);
  if (name == "PRMstar") return std::make_shared<SerialPRM>(si, true, seeds.next(), prm_round_calls);
  throw std::invalid_argument("the OMPL module: unknown planner \"" + name + "\"");
}

}  // namespace symdock::ompl_adapters
