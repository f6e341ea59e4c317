#include "planner/sampling.hpp"

#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "planner/trajectory.hpp"

#include <ompl/base/Planner.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/InformedStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace symdock {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Seeds for the random sources of one planning call, in their (deterministic) order of creation.
struct SeedSequence {
  explicit SeedSequence(std::uint64_t s) : base(s) {}
  std::uint32_t next() {
    const auto v = static_cast<std::uint32_t>(splitmix64(base ^ splitmix64(++counter)) & 0xFFFFFFFFULL);
    return v == 0 ? 1u : v;
  }
  std::uint64_t base;
  std::uint64_t counter = 0;
};

Eigen::Map<const VecX> stateVector(const ob::State* s, int N) {
  return {s->as<ob::RealVectorStateSpace::StateType>()->values, N};
}

/// The joint box. No default projection: none of the offered planners uses one, and OMPL's default
/// (RealVectorRandomLinearProjectionEvaluator) keeps an Eigen matrix that crosses the library
/// boundary: with -fsanitize=address Eigen's inline allocator (instantiated in this program) adds
/// its own alignment offset (EIGEN_MALLOC_ALREADY_ALIGNED = 0 under ASan) while libompl, built
/// without ASan, frees with std::free -> "free on address which was not malloc()-ed".
class JointSpace : public ob::RealVectorStateSpace {
 public:
  using ob::RealVectorStateSpace::RealVectorStateSpace;
  void registerProjections() override {}
};

/// Uniform sampler of the joint box with a locally seeded RNG.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/// Informed sampler by rejection over the (seeded) state sampler: no informed measure. Used for BIT*.
class SeededRejectionSampler : public ob::InformedSampler {
 public:
  SeededRejectionSampler(const ob::ProblemDefinitionPtr& pdef, unsigned int max_calls)
      : ob::InformedSampler(pdef, max_calls), base_(space_->allocStateSampler()) {}
  bool sampleUniform(ob::State* s, const ob::Cost& max_cost) override {
    for (unsigned i = 0; i < numIters_; ++i) {
      base_->sampleUniform(s);
      if (opt_->isCostBetterThan(heuristicSolnCost(s), max_cost)) return true;
    }
    return false;
  }
  bool sampleUniform(ob::State* s, const ob::Cost& min_cost, const ob::Cost& max_cost) override {
    for (unsigned i = 0; i < numIters_; ++i) {
      base_->sampleUniform(s);
      const ob::Cost c = heuristicSolnCost(s);
      if (opt_->isCostBetterThan(c, max_cost) && !opt_->isCostBetterThan(c, min_cost)) return true;
    }
    return false;
  }
  bool hasInformedMeasure() const override { return false; }
  double getInformedMeasure(const ob::Cost&) const override { return space_->getMeasure(); }

 private:
  ob::StateSamplerPtr base_;
};

class SeededPathLength : public ob::PathLengthOptimizationObjective {
 public:
  using ob::PathLengthOptimizationObjective::PathLengthOptimizationObjective;
  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& pdef,
                                                   unsigned int max_calls) const override {
    return std::make_shared<SeededRejectionSampler>(pdef, max_calls);
  }
};

/// A planner whose own RNG (goal bias, PRM expansion) is seeded locally.
template <class P>
class Seeded : public P {
 public:
  using P::P;
  void seedLocal(std::uint32_t s) { this->rng_.setLocalSeed(s); }
};

/// PRM / PRM* with a single-threaded, count-based solve() (file comment, "Reproducibility"). The
/// start/goal handling and the solution check mirror OMPL 1.5's PRM::solve() and checkForSolution();
/// the roadmap primitives (growRoadmap, expandRoadmap, addMilestone, maybeConstructSolution) are PRM's.
class SerialPRM : public og::PRM {
 public:
  SerialPRM(const ob::SpaceInformationPtr& si, bool star, std::uint32_t seed) : og::PRM(si, star) {
    if (star) {  // as og::PRMstar's constructor
      setName("PRMstar");
      params_.remove("max_nearest_neighbors");
    }
    rng_.setLocalSeed(seed);
  }

  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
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
      budget = 2 * kPrmRoundCalls;
      growRoadmap(round, work[0]);
      calls = 0;
      budget = kPrmRoundCalls;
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

 private:
  static constexpr std::size_t kBounceSteps = 5;  ///< magic::MAX_RANDOM_BOUNCE_STEPS of PRM.cpp
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, const ob::GoalPtr& goal, const ob::OptimizationObjectivePtr& obj,
                   std::uint32_t seed)
      : og::PathSimplifier(si, goal, obj) {
    rng_.setLocalSeed(seed);
  }
};

class OmplValidity : public ob::StateValidityChecker {
 public:
  OmplValidity(const ob::SpaceInformationPtr& si, std::shared_ptr<const StructureChecker> c)
      : ob::StateValidityChecker(si), c_(std::move(c)) {}
  bool isValid(const ob::State* s) const override { return c_->isValid(stateVector(s, c_->dimension())); }
  double clearance(const ob::State* s) const override { return c_->certifiedRadius(stateVector(s, c_->dimension())); }

 private:
  std::shared_ptr<const StructureChecker> c_;
};

class OmplMotion : public ob::MotionValidator {
 public:
  OmplMotion(const ob::SpaceInformationPtr& si, std::shared_ptr<const StructureChecker> c)
      : ob::MotionValidator(si), c_(std::move(c)) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const int N = c_->dimension();
    const bool ok = c_->checkMotion(stateVector(s1, N), stateVector(s2, N));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last) const override {
    const int N = c_->dimension();
    double f = 1.0;
    const bool ok = c_->checkMotion(stateVector(s1, N), stateVector(s2, N), &f);
    if (ok) {
      ++valid_;
    } else {
      ++invalid_;
      last.second = f;
      if (last.first) si_->getStateSpace()->interpolate(s1, s2, f, last.first);
    }
    return ok;
  }

 private:
  std::shared_ptr<const StructureChecker> c_;
};

/// Silences OMPL's console while at least one quiet scope is open in the process. OMPL has one
/// output handler per process, so scopes on several threads overlap: a count under a mutex, the
/// first scope to open saves the handler and installs none, the last to close restores the saved
/// one (saving and restoring per scope would restore a handler too early, or leave OMPL silenced).
class QuietOmpl {
 public:
  explicit QuietOmpl(bool on) : on_(on) {
    if (!on_) return;
    Shared& s = shared();
    const std::lock_guard<std::mutex> lock(s.mutex);
    if (s.open++ == 0) {
      s.saved = ompl::msg::getOutputHandler();
      ompl::msg::noOutputHandler();
    }
  }
  ~QuietOmpl() {
    if (!on_) return;
    Shared& s = shared();
    const std::lock_guard<std::mutex> lock(s.mutex);
    if (--s.open == 0) ompl::msg::useOutputHandler(s.saved);
  }
  QuietOmpl(const QuietOmpl&) = delete;
  QuietOmpl& operator=(const QuietOmpl&) = delete;

 private:
  struct Shared {
    std::mutex mutex;
    int open = 0;                                ///< quiet scopes open now
    ompl::msg::OutputHandler* saved = nullptr;  ///< the handler before the first of them
  };
  static Shared& shared() {
    static Shared s;
    return s;
  }
  bool on_;
};

bool isOptimalPlanner(const std::string& name) {
  return name == "RRTstar" || name == "BITstar" || name == "PRM" || name == "PRMstar";
}

[[noreturn]] void throwUnknownPlanner(const std::string& name) {
  std::string list;
  for (const auto& n : plannerNames()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("planJointPath: unknown planner \"" + name + "\" (known: " + list + ")");
}

ob::PlannerPtr makePlanner(const std::string& name, const ob::SpaceInformationPtr& si, const SamplingOptions& o,
                           SeedSequence& seeds) {
  if (name == "RRTConnect") {
    auto p = std::make_shared<Seeded<og::RRTConnect>>(si);
    p->seedLocal(seeds.next());
    if (o.range > 0.0) p->setRange(o.range);
    return p;
  }
  if (name == "RRT") {
    auto p = std::make_shared<Seeded<og::RRT>>(si);
    p->seedLocal(seeds.next());
    if (o.range > 0.0) p->setRange(o.range);
    return p;
  }
  if (name == "RRTstar") {
    auto p = std::make_shared<Seeded<og::RRTstar>>(si);
    p->seedLocal(seeds.next());
    if (o.range > 0.0) p->setRange(o.range);
    return p;
  }
  if (name == "BITstar") return std::make_shared<og::BITstar>(si);
  if (name == "PRM") return std::make_shared<SerialPRM>(si, false, seeds.next());
  if (name == "PRMstar") return std::make_shared<SerialPRM>(si, true, seeds.next());
  throwUnknownPlanner(name);
}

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

// ---- StructureChecker ----------------------------------------------------------------------------

StructureChecker::StructureChecker(const DockingProblem& problem)
    : StructureChecker(std::make_shared<const CollisionModel>(problem),
                       VecX::Constant(halfCount(problem.chain.numLinks()), problem.joints.limit_min),
                       VecX::Constant(halfCount(problem.chain.numLinks()), problem.joints.limit_max)) {}

StructureChecker::StructureChecker(std::shared_ptr<const CollisionModel> collision, VecX lower, VecX upper)
    : collision_(std::move(collision)),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      data_(*collision_),
      scratch_(VecX::Zero(collision_->model.N)) {
  const int N = collision_->model.N;
  checkSize("StructureChecker: lower", lower_.size(), N);
  checkSize("StructureChecker: upper", upper_.size(), N);
  if ((lower_.array() > upper_.array()).any()) throw std::invalid_argument("StructureChecker: lower > upper");
}

bool StructureChecker::withinLimits(const RefVecConst& q) const {
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!(q(i) >= lower_(i) && q(i) <= upper_(i))) return false;  // NaN fails
  }
  return true;
}

namespace {
/// sigma_min(J_v) from phi (Eq. 11): eigenvalues of the 2 x 2 Gram matrix J_v J_v^T.
double sigmaFromPhi(const SymmetricModel& m, const VecX& phi) {
  double sx = 0.0, sy = 0.0, g11 = 0.0, g22 = 0.0, g12 = 0.0;
  for (int j = 0; j < m.N; ++j) {
    sx += m.l(j) * std::sin(phi(j));
    sy += m.Ml(j) * std::cos(phi(j));
    const double jx = -m.c(j) * sx, jy = m.c(j) * sy;
    g11 += jx * jx;
    g22 += jy * jy;
    g12 += jx * jy;
  }
  if (m.N == 1) return std::sqrt(g11 + g22);
  const double mean = 0.5 * (g11 + g22), rad = std::hypot(0.5 * (g11 - g22), g12);
  return std::sqrt(std::max(0.0, mean - rad));
}
}  // namespace

double StructureChecker::sigmaMin(const RefVecConst& q) const {
  computeChainGeometry(*collision_, data_, q, false);
  return sigmaFromPhi(collision_->model, data_.phi);
}

double StructureChecker::certifiedRadius(const RefVecConst& q) const {
  checkSize("StructureChecker: q", q.size(), dimension());
  if (!withinLimits(q)) return -kInf;
  const ClearanceSummary s = clearanceSummary(*collision_, data_, q);
  const double c = collision_->clearance;
  return std::min(s.obstacle - c, 0.5 * (s.self - c));
}

bool StructureChecker::checkMotion(const RefVecConst& q1, const RefVecConst& q2, double* last_valid) const {
  checkSize("StructureChecker::checkMotion: q2", q2.size(), dimension());
  const double r1 = certifiedRadius(q1);
  if (r1 < 0.0) {
    if (last_valid) *last_valid = 0.0;
    return false;
  }
  const double r2 = certifiedRadius(q2);
  if (r2 < 0.0 && !last_valid) return false;
  double D = 0.0;  // Lambda(q2 - q1), collision.hpp "Motion bound"
  for (int j = 0; j < dimension(); ++j) D += collision_->lever_arm(j) * std::abs(q2(j) - q1(j));

  struct Piece {
    double a, b, ra, rb;
    int depth;
  };
  constexpr int kMaxDepth = 70;
  std::array<Piece, kMaxDepth + 4> stack;  // left-first bisection keeps <= depth + 2 pieces
  int top = 0;
  stack[static_cast<std::size_t>(top++)] = {0.0, 1.0, r1, r2, 0};
  while (top > 0) {
    const Piece p = stack[static_cast<std::size_t>(--top)];
    if (p.rb >= 0.0 && p.ra + p.rb >= (p.b - p.a) * D) continue;  // the two balls cover [a, b]
    bool fail = (p.b - p.a) * D < kMinCertifiedStep || p.depth >= kMaxDepth;
    double rm = -kInf;
    const double m = 0.5 * (p.a + p.b);
    if (!fail) {
      scratch_.noalias() = q1 + m * (q2 - q1);
      rm = certifiedRadius(scratch_);
      fail = rm < 0.0;
    }
    if (fail) {
      if (last_valid) *last_valid = p.a;
      return false;
    }
    stack[static_cast<std::size_t>(top++)] = {m, p.b, rm, p.rb, p.depth + 1};
    stack[static_cast<std::size_t>(top++)] = {p.a, m, p.ra, rm, p.depth + 1};
  }
  return true;
}

std::string StructureChecker::whyInvalid(const RefVecConst& q) const {
  checkSize("StructureChecker: q", q.size(), dimension());
  std::ostringstream os;
  for (int i = 0; i < dimension(); ++i) {
    if (!(q(i) >= lower_(i) && q(i) <= upper_(i))) {
      os << "joint " << i + 1 << " = " << q(i) << " rad outside its limits [" << lower_(i) << ", " << upper_(i) << "]";
      return os.str();
    }
  }
  int pair = -1;
  const double c = postureClearance(*collision_, data_, q, &pair);
  if (c < collision_->clearance) {
    os << "clearance " << c << " m < " << collision_->clearance << " m (" << describePair(*collision_, pair) << ")";
    return os.str();
  }
  return {};
}

// ---- goals and planning --------------------------------------------------------------------------

const char* toString(SamplingResult::Status status) {
  switch (status) {
    case SamplingResult::Status::Solved: return "solved";
    case SamplingResult::Status::NoPath: return "no_path";
    case SamplingResult::Status::InfeasibleTarget: return "infeasible_target";
    case SamplingResult::Status::InvalidStart: return "invalid_start";
  }
  return "unknown";
}

std::vector<VecX> goalConfigurations(const DockingProblem& problem, const StructureChecker& checker,
                                     const VecX& q_start, std::size_t max_states, double goal_singular_margin) {
  return goalConfigurationsAt(problem, checker, q_start, problem.target.position, max_states, goal_singular_margin);
}

std::vector<VecX> goalConfigurationsAt(const DockingProblem& problem, const StructureChecker& checker,
                                       const VecX& q_start, const Vec2& target, std::size_t max_states,
                                       double goal_singular_margin) {
  const SymmetricModel& model = checker.collision().model;
  checkSize("goalConfigurations: q_start", q_start.size(), model.N);
  if (!std::isfinite(goal_singular_margin) || goal_singular_margin < 0.0) {
    throw std::invalid_argument("goalConfigurations: goal_singular_margin must be finite and >= 0, got " +
                                std::to_string(goal_singular_margin));
  }
  const double sigma_goal = goal_singular_margin * model.total_length;
  if (!insideWorkspace(model, target)) return {};
  IkOptions base;
  base.lower = checker.lower();
  base.upper = checker.upper();
  base.rng_seed = 1;
  const auto phi1 = [&](const VecX& q) { return model.c.dot(q); };

  std::vector<VecX> candidates;
  const auto axis = problem.target.docking_axis;
  const double tol = problem.target.axis_tolerance;
  for (const VecX& q : inverseKinematicsBranches(model, target, base, 16)) {
    if (!axis || std::abs(wrapAngle(phi1(q) - *axis)) <= tol) candidates.push_back(q);
  }
  if (axis) {
    for (double f : {0.0, 0.5, -0.5, 0.9, -0.9}) {
      IkOptions o = base;
      o.end_angle = *axis + f * tol;
      for (const VecX& q : inverseKinematicsBranches(model, target, o, 16)) {
        if (std::abs(wrapAngle(phi1(q) - *axis)) <= tol) candidates.push_back(q);
      }
    }
  }
  std::vector<VecX> goals;
  for (const VecX& q : candidates) {
    if (!checker.isValid(q) || checker.sigmaMin(q) < sigma_goal) continue;
    const bool duplicate =
        std::any_of(goals.begin(), goals.end(), [&](const VecX& g) { return (g - q).cwiseAbs().maxCoeff() < 1e-6; });
    if (!duplicate) goals.push_back(q);
  }
  std::stable_sort(goals.begin(), goals.end(), [&](const VecX& a, const VecX& b) {
    return (a - q_start).norm() < (b - q_start).norm();
  });
  if (goals.size() > max_states) goals.resize(max_states);
  return goals;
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
  std::vector<VecX> goals = goalConfigurations(problem, *checker, q_start, options.max_goal_states, options.goal_singular_margin);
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
    for (int i = 0; i < N; ++i) s->as<ob::RealVectorStateSpace::StateType>()->values[i] = q_start(i);
    pdef->addStartState(s);
    si->freeState(s);
  }
  auto goal = std::make_shared<ob::GoalStates>(si);
  double lower_bound = kInf;
  for (const VecX& g : goals) {
    ob::State* s = si->allocState();
    for (int i = 0; i < N; ++i) s->as<ob::RealVectorStateSpace::StateType>()->values[i] = g(i);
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
  const auto t_solve = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(ptc);
  result.planning_time = elapsed(t_solve);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    std::ostringstream os;
    os << result.planner << " found no path within " << options.time_limit << " s";
    if (options.max_iterations > 0) os << " / " << options.max_iterations << " iterations";
    os << " (OMPL status: " << status.asString()
       << "; " << goals.size() << " goal configurations)";
    if (!moving_note.empty()) os << "; " << moving_note;
    return finish(SamplingResult::Status::NoPath, os.str());
  }

  og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
  if (options.simplify) {
    og::PathGeometric simplified(path);
    SeededSimplifier simplifier(si, goal, objective, seeds.next());
    simplifier.simplifyMax(simplified);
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
