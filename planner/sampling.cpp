// symdock — the sampling stage: planJointPath() and the moving target's goal region. See sampling.hpp.
#include "planner/sampling.hpp"

#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "planner/ompl/seeded_planners.hpp"
#include "planner/trajectory.hpp"

#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace symdock {

using namespace ompl_adapters;  // ob, og, the seeded adapters (planner/ompl/seeded_planners.hpp)

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string formatVec(const VecX& v) {
  std::ostringstream os;
  os.precision(4);
  os << "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v(i);
  os << ")";
  return os.str();
}

double elapsed(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// T(goals) of the file comment ("Moving target"): rest-to-rest time of the slowest joint to the
/// quickest goal configuration [s].
double arrivalTime(const JointSpec& joints, const VecX& q_start, const std::vector<VecX>& goals) {
  double best = kInf;
  for (const VecX& g : goals) {
    const double D = (g - q_start).cwiseAbs().maxCoeff();
    best = std::min(best, minimumJointTime(D, joints.max_rate, joints.max_accel, 0.0));
  }
  return best;
}

std::string formatPoint(const Vec2& p) {
  std::ostringstream os;
  os.precision(4);
  os << "(" << p.x() << ", " << p.y() << ")";
  return os.str();
}

}  // namespace

const std::vector<std::string>& plannerNames() {
  static const std::vector<std::string> names = {"RRTConnect", "RRT", "RRTstar", "BITstar", "PRM", "PRMstar"};
  return names;
}

const char* toString(SamplingResult::Status status) {
  switch (status) {
    case SamplingResult::Status::Solved: return "solved";
    case SamplingResult::Status::NoPath: return "no_path";
    case SamplingResult::Status::InfeasibleTarget: return "infeasible_target";
    case SamplingResult::Status::InvalidStart: return "invalid_start";
  }
  return "unknown";
}

SamplingResult planJointPath(const DockingProblem& problem, const VecX& q_start, const SamplingOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const int N = halfCount(problem.chain.numLinks());
  checkSize("planJointPath: q_start", q_start.size(), N);
  if (!(options.time_limit > 0.0)) throw std::invalid_argument("planJointPath: time_limit must be > 0");
  if (std::find(plannerNames().begin(), plannerNames().end(), options.planner) == plannerNames().end()) {
    throwUnknownPlanner(options.planner);
  }
  if (options.max_goal_states == 0) throw std::invalid_argument("planJointPath: max_goal_states must be > 0");

  SamplingResult result;
  result.planner = options.planner;
  auto checker = std::make_shared<StructureChecker>(problem);
  checker->setDeadline(options.deadline);  // motion checks end when it expires (structure_checker.hpp)
  const SymmetricModel& model = checker->collision().model;
  const Vec2 target = problem.target.position;
  result.goal_position = target;
  auto finish = [&](SamplingResult::Status st, std::string msg) {
    result.status = st;
    result.message = std::move(msg);
    result.time = elapsed(t0);
    return result;
  };

  if (!insideWorkspace(model, target)) {
    std::ostringstream os;
    os << "target (" << target.x() << ", " << target.y() << ") m is outside the symmetric workspace of end A";
    return finish(SamplingResult::Status::InfeasibleTarget, os.str());
  }
  if (!checker->isValid(q_start)) {
    return finish(SamplingResult::Status::InvalidStart, "start " + formatVec(q_start) + " rad is invalid: " +
                                                            checker->whyInvalid(q_start));
  }
  if (options.goal_posture) {
    if (problem.target.velocity.x() != 0.0 || problem.target.velocity.y() != 0.0) {
      throw std::invalid_argument("planJointPath: goal_posture is for static targets only");
    }
    const std::string why = whyNotGoalConfiguration(problem, *checker, *options.goal_posture, options.goal_singular_margin);
    if (!why.empty()) return finish(SamplingResult::Status::InfeasibleTarget, "the goal posture is not a valid goal: " + why);
  }
  std::vector<VecX> goals = options.goal_posture ? std::vector<VecX>{*options.goal_posture}
                                                 : goalConfigurations(problem, *checker, q_start, options.max_goal_states,
                                                                      options.goal_singular_margin);
  if (goals.empty()) {
    return finish(SamplingResult::Status::InfeasibleTarget,
                  "no valid goal configuration: no inverse-kinematics solution of the target within the joint "
                  "limits (and docking-axis tolerance) is collision-free with the required clearance and away "
                  "from singular postures");
  }
  // Moving target: the goal region at the predicted position p(t_arr) (file comment). The t = 0 goals
  // above are the first iterate; a static target keeps them as they are.
  std::string moving_note;
  const Vec2 velocity = problem.target.velocity;
  if (velocity.x() != 0.0 || velocity.y() != 0.0) {
    double best_residual = kInf, t = 0.0;
    std::vector<VecX> at_t = goals;
    std::string stop;
    int evaluations = 1;
    bool converged = false;
    for (;;) {
      const double t_next = arrivalTime(problem.joints, q_start, at_t);
      const double residual = std::abs(t_next - t);
      if (residual < best_residual) {  // the most self-consistent valid iterate so far
        best_residual = residual;
        result.goal_time = t;
        result.goal_position = target + velocity * t;
        goals = at_t;
      }
      if (residual <= kArrivalTimeTolerance) {
        converged = true;
        break;
      }
      if (evaluations >= kMaxArrivalIterations) break;
      t = t_next;
      const Vec2 p = target + velocity * t;
      std::ostringstream os;
      os << "the predicted position " << formatPoint(p) << " m at t = " << t << " s ";
      if (!insideWorkspace(model, p)) {
        stop = os.str() + "is outside the symmetric workspace";
        break;
      }
      at_t = goalConfigurationsAt(problem, *checker, q_start, p, options.max_goal_states, options.goal_singular_margin);
      ++evaluations;
      if (at_t.empty()) {
        stop = os.str() + "has no valid goal configuration";
        break;
      }
    }
    std::ostringstream os;
    os << "moving target planned at " << formatPoint(result.goal_position) << " m, its position at t = "
       << result.goal_time << " s (estimated arrival";
    if (converged) {
      os << ", converged after " << evaluations << " goal regions)";
    } else if (!stop.empty()) {
      os << " not converged: " << stop << "; best valid estimate, |T - t| = " << best_residual << " s)";
    } else {
      os << " not converged after " << evaluations << " goal regions; best estimate, |T - t| = " << best_residual
         << " s)";
    }
    moving_note = os.str();
  }
  result.goal_states = goals.size();

  const QuietOmpl quiet(options.quiet);
  SeedSequence seeds(options.seed);
  auto space = std::make_shared<JointSpace>(static_cast<unsigned>(N));
  ob::RealVectorBounds bounds(static_cast<unsigned>(N));
  for (int i = 0; i < N; ++i) {
    bounds.setLow(static_cast<unsigned>(i), checker->lower()(i));
    bounds.setHigh(static_cast<unsigned>(i), checker->upper()(i));
  }
  space->setBounds(bounds);
  space->setStateSamplerAllocator(
      [&seeds](const ob::StateSpace* s) -> ob::StateSamplerPtr { return std::make_shared<SeededSampler>(s, seeds.next()); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<OmplValidity>(si, checker));
  si->setMotionValidator(std::make_shared<OmplMotion>(si, checker));
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::State* s = si->allocState();
    setStateVector(s, q_start);
    pdef->addStartState(s);
    si->freeState(s);
  }
  auto goal = std::make_shared<ob::GoalStates>(si);
  double lower_bound = kInf;
  for (const VecX& g : goals) {
    ob::State* s = si->allocState();
    setStateVector(s, g);
    goal->addState(s);
    si->freeState(s);
    lower_bound = std::min(lower_bound, (g - q_start).norm());
  }
  pdef->setGoal(goal);
  auto objective = std::make_shared<SeededPathLength>(si);
  if (isOptimalPlanner(options.planner)) objective->setCostThreshold(ob::Cost(options.cost_threshold_factor * lower_bound));
  pdef->setOptimizationObjective(objective);

  ob::PlannerPtr planner = makePlanner(options.planner, si, options, seeds);
  planner->setProblemDefinition(pdef);
  planner->setup();
  result.planner = planner->getName();

  std::optional<ob::IterationTerminationCondition> iterations;
  ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(options.time_limit);
  if (options.max_iterations > 0) {
    iterations.emplace(options.max_iterations);
    ptc = ob::plannerOrTerminationCondition(ptc, *iterations);
  }
  const Deadline* deadline = options.deadline && options.deadline->watched() ? options.deadline : nullptr;
  if (deadline) {
    ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition([deadline] { return deadline->expired(); }));
  }
  const auto t_solve = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(ptc);
  result.planning_time = elapsed(t_solve);
  // When the planner finds nothing, the straight joint motion to the nearest goal whose motion is
  // certified (high-dimensional chains, where the sampler's steps rarely connect).
  const VecX* straight = nullptr;
  if (status != ob::PlannerStatus::EXACT_SOLUTION && !(deadline && deadline->expired())) {
    for (const VecX& g : goals) {
      if (checker->checkMotion(q_start, g)) {
        straight = &g;
        break;
      }
    }
  }
  if (status != ob::PlannerStatus::EXACT_SOLUTION && !straight) {
    std::ostringstream os;
    os << result.planner << " found no path within " << options.time_limit << " s";
    if (options.max_iterations > 0) os << " / " << options.max_iterations << " iterations";
    os << " (OMPL status: " << status.asString()
       << "; " << goals.size() << " goal configurations)";
    if (!moving_note.empty()) os << "; " << moving_note;
    return finish(SamplingResult::Status::NoPath, os.str());
  }

  og::PathGeometric path(si);
  if (straight) {
    ob::State* s = si->allocState();
    setStateVector(s, q_start);
    path.append(s);  // copies the state
    setStateVector(s, *straight);
    path.append(s);
    si->freeState(s);
    result.straight_motion = true;
  } else {
    path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  }
  if (options.simplify && !straight) {
    og::PathGeometric simplified(path);
    SeededSimplifier simplifier(si, goal, objective, seeds.next());
    if (deadline) {
      // No forced first round (atLeastOnce = false): one round of shortcuts and B-spline smoothing
      // is many certified motion checks on a long chain.
      simplifier.simplify(simplified, ob::PlannerTerminationCondition([deadline] { return deadline->expired(); }), false);
    } else {
      simplifier.simplifyMax(simplified);
    }
    if (simplified.check() && goal->isSatisfied(simplified.getStates().back())) path = simplified;
  }
  // Waypoints, interpolated on the certified segments (sub-segments of certified motions).
  const auto q_of = [&](std::size_t k) -> VecX { return stateVector(path.getState(static_cast<unsigned>(k)), N); };
  result.path.push_back(q_start);
  for (std::size_t k = 1; k < path.getStateCount(); ++k) {
    const VecX a = result.path.back(), b = q_of(k);
    int pieces = 1;
    if (options.resolution > 0.0) {
      pieces = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / options.resolution)));
    }
    for (int i = 1; i < pieces; ++i) result.path.push_back(a + (b - a) * (static_cast<double>(i) / pieces));
    result.path.push_back(b);
  }
  for (std::size_t k = 1; k < result.path.size(); ++k) result.path_length += (result.path[k] - result.path[k - 1]).norm();
  result.goal = result.path.back();
  std::ostringstream os;
  if (straight) os << "the straight motion (" << result.planner << " found no path within its limit): ";
  os << result.planner << ": " << result.path.size() << " waypoints, joint path length " << result.path_length
     << " rad, " << goals.size() << " goal configurations, planner " << result.planning_time << " s";
  if (!moving_note.empty()) os << "; " << moving_note;
  return finish(SamplingResult::Status::Solved, os.str());
}

bool setGlobalSeed(std::uint64_t seed) {
  static std::mutex mutex;
  static std::optional<std::uint32_t> set;
  auto s32 = static_cast<std::uint32_t>(seed & 0xFFFFFFFFULL);
  if (s32 == 0) s32 = 1;
  const std::lock_guard<std::mutex> lock(mutex);
  if (set) return *set == s32;
  ompl::RNG::setSeed(s32);
  set = s32;
  return true;
}

}  // namespace symdock
