// symdock — the sampling stage: planJointPath() and the moving target's goal region. See sampling.hpp.
#include "planner/sampling.hpp"

#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "planner/module_loader_detail.hpp"
#include "planner/ompl_module_detail.hpp"
#include "planner/trajectory.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace symdock {

namespace {

/// The asymptotically optimal planners (RRTstar, BITstar, PRM, PRMstar): they get a cost threshold.
bool isOptimalPlanner(const std::string& name) {
  return name == "RRTstar" || name == "BITstar" || name == "PRM" || name == "PRMstar";
}

/// std::invalid_argument naming the known planners.
[[noreturn]] void throwUnknownPlanner(const std::string& name) {
  std::string list;
  for (const auto& n : plannerNames()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("planJointPath: unknown planner \"" + name + "\" (known: " + list + ")");
}

/// The OMPL module's view of the checker (planner/ompl_module_detail.hpp): validity, clearance and
/// certified motions of StructureChecker, and the deadline (null: none).
class CheckerCallbacks final : public ompl_module::OmplCallbacks {
 public:
  CheckerCallbacks(const StructureChecker& checker, const Deadline* deadline)
      : checker_(checker), deadline_(deadline), n_(checker.dimension()) {}
  bool isValid(const double* q) const override { return checker_.isValid(Eigen::Map<const VecX>(q, n_)); }
  double clearance(const double* q) const override { return checker_.certifiedRadius(Eigen::Map<const VecX>(q, n_)); }
  bool checkMotion(const double* a, const double* b, double* last_valid) const override {
    return checker_.checkMotion(Eigen::Map<const VecX>(a, n_), Eigen::Map<const VecX>(b, n_), last_valid);
  }
  bool stopRequested() const override { return deadline_ != nullptr && deadline_->expired(); }

 private:
  const StructureChecker& checker_;
  const Deadline* deadline_;
  int n_;
};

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

const char* toString(SamplingResult::PathSource source) {
  switch (source) {
    case SamplingResult::PathSource::StraightFirst: return "straight";
    case SamplingResult::PathSource::Planner: return "planner";
    case SamplingResult::PathSource::StraightFallback: return "straight_fallback";
  }
  return "unknown";
}

namespace {

/// The first of `goals` (nearest first) whose straight joint motion from q_start certifies, or null
/// (also once the deadline has expired: every motion check then fails).
const VecX* nearestStraightGoal(const StructureChecker& checker, const VecX& q_start, const std::vector<VecX>& goals,
                                const Deadline* deadline) {
  for (const VecX& g : goals) {
    if (deadline && deadline->expired()) return nullptr;
    if (checker.checkMotion(q_start, g)) return &g;
  }
  return nullptr;
}

/// The Solved result through `vertices` (start..goal, each segment certified): the waypoints,
/// interpolated at options.resolution on the segments, the length and the message.
SamplingResult finishPath(const VecX& q_start, const std::vector<VecX>& vertices, const SamplingOptions& options,
                          const std::string& moving_note, std::chrono::steady_clock::time_point t0,
                          SamplingResult result) {
  result.path.push_back(q_start);
  for (std::size_t k = 1; k < vertices.size(); ++k) {
    const VecX a = result.path.back(), b = vertices[k];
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
  switch (result.path_source) {
    case SamplingResult::PathSource::StraightFirst:
      os << "the certified straight motion to the nearest such goal (no planner run): ";
      break;
    case SamplingResult::PathSource::StraightFallback:
      os << "the straight motion (" << result.planner << " found no path within its limit): " << result.planner << ": ";
      break;
    case SamplingResult::PathSource::Planner:
      os << result.planner << ": ";
      break;
  }
  os << result.path.size() << " waypoints, joint path length " << result.path_length << " rad, "
     << result.goal_states << " goal configurations";
  if (result.path_source != SamplingResult::PathSource::StraightFirst) os << ", planner " << result.planning_time << " s";
  if (!moving_note.empty()) os << "; " << moving_note;
  result.status = SamplingResult::Status::Solved;
  result.message = os.str();
  result.time = elapsed(t0);
  return result;
}

}  // namespace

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

  const Deadline* deadline = options.deadline && options.deadline->watched() ? options.deadline : nullptr;
  // Straight first (file comment): the nearest goal whose straight motion certifies is the path, and
  // the planner is not run.
  if (options.straight_first) {
    if (const VecX* g = nearestStraightGoal(*checker, q_start, goals, deadline)) {
      result.path_source = SamplingResult::PathSource::StraightFirst;
      return finishPath(q_start, {q_start, *g}, options, moving_note, t0, std::move(result));
    }
  }
  ompl_module::OmplRequest request;
  request.dimension = N;
  request.lower.assign(checker->lower().data(), checker->lower().data() + N);
  request.upper.assign(checker->upper().data(), checker->upper().data() + N);
  request.start.assign(q_start.data(), q_start.data() + N);
  double lower_bound = kInf;
  for (const VecX& g : goals) {
    request.goals.insert(request.goals.end(), g.data(), g.data() + N);
    lower_bound = std::min(lower_bound, (g - q_start).norm());
  }
  request.planner = options.planner;
  request.seed = options.seed;
  request.time_limit = options.time_limit;
  request.max_iterations = options.max_iterations;
  if (isOptimalPlanner(options.planner)) {
    request.cost_threshold_set = true;
    request.cost_threshold = options.cost_threshold_factor * lower_bound;
  }
  request.range = options.range;
  request.simplify = options.simplify;
  request.quiet = options.quiet;
  request.watch_deadline = deadline != nullptr;
  request.prm_round_calls = kPrmRoundCalls;
  const CheckerCallbacks callbacks(*checker, deadline);
  const ompl_module::OmplAnswer answer = ompl_module::omplModule().plan(request, callbacks);
  result.planner = answer.planner;
  result.planning_time = answer.planning_time;
  // When the planner finds nothing, the straight joint motion to the nearest goal whose motion is
  // certified (high-dimensional chains, where the sampler's steps rarely connect).
  const VecX* straight = !answer.exact && !options.straight_first  // else tried above
                             ? nearestStraightGoal(*checker, q_start, goals, deadline)
                             : nullptr;
  if (!answer.exact && !straight) {
    std::ostringstream os;
    os << result.planner << " found no path within " << options.time_limit << " s";
    if (options.max_iterations > 0) os << " / " << options.max_iterations << " iterations";
    os << " (OMPL status: " << answer.status
       << "; " << goals.size() << " goal configurations)";
    if (!moving_note.empty()) os << "; " << moving_note;
    return finish(SamplingResult::Status::NoPath, os.str());
  }

  // The path's vertices: the planner's (simplified) path, or the straight motion.
  std::vector<VecX> vertices;
  if (straight) {
    vertices = {q_start, *straight};
    result.path_source = SamplingResult::PathSource::StraightFallback;
  } else {
    result.path_source = SamplingResult::PathSource::Planner;
    for (std::size_t k = 0; k * static_cast<std::size_t>(N) < answer.path.size(); ++k) {
      vertices.emplace_back(Eigen::Map<const VecX>(answer.path.data() + k * static_cast<std::size_t>(N), N));
    }
  }
  return finishPath(q_start, vertices, options, moving_note, t0, std::move(result));
}

bool setGlobalSeed(std::uint64_t seed) {
  auto s32 = static_cast<std::uint32_t>(seed & 0xFFFFFFFFULL);
  if (s32 == 0) s32 = 1;
  return ompl_module::omplModule().setGlobalSeed(s32);
}

namespace ompl_module {

const OmplModule& omplModule() {
  static const module_detail::CxxModule<OmplModule> m = module_detail::loadCxxModule<OmplModule>(kFile, kSymbol, "OMPL", kAbi);
  if (m.api == nullptr) throw module_detail::ModuleError(m.error);
  return *m.api;
}

}  // namespace ompl_module

}  // namespace symdock
