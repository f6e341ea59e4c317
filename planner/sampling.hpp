// symdock — the sampling stage of the planner (SPEC §7): a collision-free joint path q_start -> goal
// with OMPL, before the trajectory optimiser adds time, rates and contact.
//
// Configuration space: q in R^N (the symmetric joint vector; for an even chain the last coordinate
// is q_N itself, not phi_N), a box of the problem's joint limits. Geometry: planner/collision.hpp.
//
// A configuration is VALID when (1) it lies inside the joint limits and (2) every clearance pair is
// >= the required clearance (problem.planning.clearance), self pairs included. Singular postures of
// J_v are NOT invalid (SPEC §7): the singular set (det(J_v J_v^T) = 0, SPEC §4) is a hypersurface
// of joint space, so any margin around it cuts joint space into disjoint regions, and for many
// targets the only inverse-kinematics branch inside the joint limits lies across it. A joint
// trajectory through a singular posture is feasible; end A's velocity loses one direction for an
// instant, which only the tracker's feedback has to survive (validation.hpp, damped feedback).
//
// Goal postures keep a margin: sigma_min(J_v(g)) >= goal_singular_margin * l (SamplingOptions; l =
// total length). At the goal, and only there, the plan needs J_v: the capture-speed rows prescribe
// end A's velocity through J_v(q(T)) qdot(T) (collocation.hpp), and after T the tracker's pure
// feedback (Eq. 43, validation.hpp) must move end A in every direction to close the residual error,
// under a singularity guard that stops a flight at a near-singular sample. A singular goal would make
// both ill-posed; a margin of 1e-3 l removes only a thin band of the goal manifold.
//
// Continuous motion certification (StructureChecker::checkMotion). For the straight joint motion
// q -> q + dq, every point of the structure moves at most Lambda(dq) = sum_j lever_arm_j |dq_j|
// (collision.hpp, "Motion bound"), so an obstacle clearance drops by at most Lambda and a self
// clearance by at most 2 Lambda. Hence a valid q certifies every q' with Lambda(q' - q) <= r(q), the
// certified radius
//   r(q) = min(c_obs(q) - c_req, (c_self(q) - c_req) / 2)
// (r < 0: q is invalid). A segment [a, b] of the motion is certified when r(a) + r(b) >= Lambda(q_b -
// q_a) (the two balls cover it); otherwise it is bisected (left half first) until every piece is
// certified, a midpoint is invalid, or a piece is shorter than kMinCertifiedStep (then it is rejected:
// conservative). Joint limits hold along a straight segment between two points inside the box.
//
// Goal region: the target position (target.position, in the reference frame at t = 0, which is the
// reference frame of the symmetric model: under symmetric motion it does not rotate), plus, when
// target.docking_axis is set, the end link's outward direction (cos phi_1, sin phi_1) within
// target.axis_tolerance of the axis. Goal configurations are inverse-kinematics solutions inside the
// joint limits (inverseKinematicsBranches: all position-only branches filtered by the axis tolerance,
// plus solutions with end_angle = axis + {0, +-0.5, +-0.9} * tolerance), filtered by validity, as an
// ompl::base::GoalStates; they also keep the goal singular margin above. A target outside the
// symmetric workspace (insideWorkspace) is rejected
// before any inverse kinematics or sampling; no valid goal configuration -> InfeasibleTarget as well.
//
// Moving target (target.velocity != 0). Its position in that frame is p(t) = target.position +
// target.velocity * t, so the goal region is built at p(t_arr), the predicted position at an estimated
// arrival time t_arr. t_arr is the fixed point of t -> T(goals at p(t)), where T(goals) = min over the
// goal configurations g of minimumJointTime(max_j |g_j - q_start,j|, max_rate, max_accel, 0): each
// joint a double integrator with the problem's box limits, rest to rest (docking closes at a few cm/s,
// so the terminal joint rates are small), along the straight joint line, the slowest joint deciding
// (the same limits for every joint: the largest displacement is the slowest). It bounds from below
// the duration of any motion to those goals that starts and ends at rest, so the detour of the
// planned path is not in it; the optimiser still owns the timing (when it arrives later, its docking
// pose differs from p(t_arr) by velocity * delay, a small correction of a nearby goal region). The
// iteration starts at t = 0 and stops when |T - t| <= kArrivalTimeTolerance, after
// kMaxArrivalIterations, or when p(t) leaves the workspace (insideWorkspace) or has no valid goal
// configuration; then the iterate with the smallest |T - t| is used and the message says so. The
// time and position planned for are SamplingResult::goal_time / goal_position (0 and target.position
// for a static target, whose handling is unchanged). The workspace and goal checks that make a target
// infeasible are those of the t = 0 position.
//
// Planners (SamplingOptions::planner): "RRTConnect" (default), "RRT", "RRTstar", "BITstar", "PRM",
// "PRMstar". All use path length in joint space (Euclidean, rad) as the objective. The asymptotically
// optimal ones (RRTstar, BITstar, PRM, PRMstar) would otherwise use the whole time limit: they get the
// cost threshold cost_threshold_factor * (straight-line distance from the start to the nearest goal
// configuration) and stop as soon as a path at least that good is found, or at time_limit.
//
// Reproducibility. OMPL draws the seed of every ompl::RNG instance from one process-wide seed
// generator, so planning twice in one process with the same global seed does NOT repeat itself.
// Here every random source of one planJointPath() call is seeded locally from options.seed (splitmix64
// of seed and a per-call counter, ompl::RNG::setLocalSeed): the state samplers (a state sampler
// allocator on the state space, also used by the valid-state and informed samplers), the planner's
// own RNG (goal bias / PRM expansion) and the path simplifier's. BITstar samples through an informed
// sampler that the objective allocates: the objective here returns a rejection sampler over the
// seeded state sampler (no informed measure), so BIT* is seeded as well. Same options + same problem
// -> the identical path, in the same process or another, PROVIDED the planner stops by its own
// criterion (first solution for RRTConnect/RRT; the cost threshold for the optimal ones) or by
// options.max_iterations rather than by the wall clock, and single-threaded. OMPL's own PRM::solve()
// is not: it grows the roadmap while a second thread looks for a solution every millisecond, so the
// roadmap at termination (and the path) depend on thread timing. "PRM" and "PRMstar" therefore run
// a subclass of og::PRM (PRM(si, true) for the star strategy, named "PRMstar" as OMPL's) whose
// solve() is single-threaded: it alternates rounds of roadmap construction whose length is a count of
// termination-condition calls, not time (growRoadmap for 2 kPrmRoundCalls calls, then expandRoadmap
// for kPrmRoundCalls: PRM's 2:1 grow/expand ratio), with the check PRM's solution thread makes (goal
// states not yet in the roadmap, then maybeConstructSolution: a start-goal path of the same component
// by A*). It stops at the first check whose path meets the cost threshold (as OMPL's PRM does), else
// keeps the best path and continues until the outer termination condition, which is evaluated at
// every call inside a round as well (so options.max_iterations counts roughly roadmap iterations, as
// for the other planners, and a time limit interrupts a round). No approximate solutions.
// setGlobalSeed() seeds OMPL's global generator once (see its comment) for the other OMPL objects a
// program may create.
#pragma once

#include "kinematics/types.hpp"
#include "planner/collision.hpp"
#include "problems/problem.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace symdock {

/// Shortest motion piece [m of Lambda] the certifier bisects to before rejecting the motion.
inline constexpr double kMinCertifiedStep = 1e-9;
/// Termination-condition calls of one expandRoadmap() round of the serial PRM (growRoadmap: twice).
inline constexpr unsigned kPrmRoundCalls = 32;
/// Moving target: the arrival-time fixed point stops when estimate and time differ by at most this [s] ...
inline constexpr double kArrivalTimeTolerance = 1e-3;
/// ... or after this many goal-region evaluations.
inline constexpr int kMaxArrivalIterations = 12;
/// Default goal singular margin: sigma_min(J_v(g)) >= 1e-3 x total length [m/rad] (file comment).
inline constexpr double kGoalSingularMargin = 1e-3;

/// Validity of configurations and certified straight motions (see the file comment). Holds a
/// CollisionData: one checker per thread. No allocation in isValid(), certifiedRadius(), checkMotion().
class StructureChecker {
 public:
  /// Joint limits from problem.joints, clearance from problem.planning.clearance.
  explicit StructureChecker(const DockingProblem& problem);
  StructureChecker(std::shared_ptr<const CollisionModel> collision, VecX lower, VecX upper);

  int dimension() const { return collision_->model.N; }
  const CollisionModel& collision() const { return *collision_; }
  const VecX& lower() const { return lower_; }
  const VecX& upper() const { return upper_; }

  bool withinLimits(const RefVecConst& q) const;
  /// Smallest singular value of J_v at q [m/rad] (not part of validity; used for goal postures).
  double sigmaMin(const RefVecConst& q) const;
  /// r(q) of the file comment [m]; -infinity outside the joint limits; < 0 iff q is invalid.
  double certifiedRadius(const RefVecConst& q) const;
  bool isValid(const RefVecConst& q) const { return certifiedRadius(q) >= 0.0; }
  /// Certifies the straight motion q1 -> q2 (both ends included). On failure, *last_valid (if given)
  /// receives the fraction in [0, 1) up to which the motion is certified (0 when q1 is invalid).
  bool checkMotion(const RefVecConst& q1, const RefVecConst& q2, double* last_valid = nullptr) const;
  /// "" when valid, otherwise e.g. "joint 2 outside its limits", "clearance -0.01 m < 0.02 m (link 3
  /// vs obstacle 1)". Allocates.
  std::string whyInvalid(const RefVecConst& q) const;

 private:
  std::shared_ptr<const CollisionModel> collision_;
  VecX lower_, upper_;
  mutable CollisionData data_;
  mutable VecX scratch_;
};

struct SamplingOptions {
  /// One of plannerNames(): "RRTConnect", "RRT", "RRTstar", "BITstar", "PRM", "PRMstar"; anything else throws.
  std::string planner = "RRTConnect";
  std::uint64_t seed = 1;            ///< seeds every random source of the call (file comment)
  double time_limit = 5.0;           ///< planner wall-clock budget [s] > 0
  unsigned max_iterations = 0;       ///< > 0: also stop after this many termination checks (~iterations)
  /// Goal postures only: sigma_min(J_v(g)) >= goal_singular_margin * total length [m/rad] (file
  /// comment); the path itself may cross the singular set.
  double goal_singular_margin = kGoalSingularMargin;
  /// Optimal planners stop at a path no longer than this factor times the straight-line lower bound.
  double cost_threshold_factor = 1.5;
  double range = 0.0;                ///< planner step (RRT family) [rad]; 0: OMPL's default (0.2 x extent)
  bool simplify = true;              ///< PathSimplifier::simplifyMax (shortcuts + B-spline smoothing), certified
  /// Output resolution: consecutive waypoints differ by at most this in every joint [rad]; <= 0: no
  /// interpolation (the planner's / simplifier's vertices only).
  double resolution = 0.02;
  std::size_t max_goal_states = 32;  ///< valid IK goal configurations handed to the planner
  /// Silence OMPL's console output during the call. OMPL's output handler is process-wide: it stays
  /// silenced while any quiet call runs (a counted scope, safe on any number of threads), and the
  /// handler found by the first of them is restored when the last ends.
  bool quiet = true;
};

struct SamplingResult {
  enum class Status { Solved, NoPath, InfeasibleTarget, InvalidStart };
  Status status = Status::NoPath;
  std::string message;
  std::vector<VecX> path;    ///< q waypoints, start..goal (empty unless Solved)
  double time = 0.0;         ///< wall-clock time of the whole call [s]
  double planning_time = 0.0;  ///< of which the planner's solve() [s]
  double path_length = 0.0;  ///< Euclidean joint-space length of `path` [rad]
  std::string planner;       ///< the planner's name as OMPL reports it (BITstar: "kBITstar")
  VecX goal;                 ///< the goal configuration reached (Solved), size N
  std::size_t goal_states = 0;  ///< number of valid goal configurations
  /// Time [s] at which the goal region's target position is predicted (file comment, "Moving target"):
  /// the estimated arrival time; 0 for a static target (and before the goal region is built).
  double goal_time = 0.0;
  /// The target position the goal region is built at [m]: target.position + target.velocity * goal_time.
  Vec2 goal_position = Vec2::Zero();
};

const char* toString(SamplingResult::Status status);
/// The names SamplingOptions::planner accepts, the default first.
const std::vector<std::string>& plannerNames();

/// The valid goal configurations of the problem's target (file comment), at most max_states, sorted
/// by their distance to q_start: valid postures with sigma_min(J_v) >= goal_singular_margin * l.
/// Empty when the target is outside the workspace or none qualifies.
std::vector<VecX> goalConfigurations(const DockingProblem& problem, const StructureChecker& checker,
                                     const VecX& q_start, std::size_t max_states = 32,
                                     double goal_singular_margin = kGoalSingularMargin);
/// The same for end A at `target` instead of problem.target.position (e.g. a moving target's predicted
/// position); the docking axis and its tolerance are still the problem's.
std::vector<VecX> goalConfigurationsAt(const DockingProblem& problem, const StructureChecker& checker,
                                       const VecX& q_start, const Vec2& target, std::size_t max_states = 32,
                                       double goal_singular_margin = kGoalSingularMargin);

/// Plans a certified collision-free joint path from q_start (size N) to the problem's target. Safe
/// on any number of threads at once (the random sources are seeded per call). Caller mistakes (size of q_start, unknown planner name, non-positive time_limit) throw
/// std::invalid_argument; every expected failure is a status with a message.
SamplingResult planJointPath(const DockingProblem& problem, const VecX& q_start, const SamplingOptions& options = {});

/// Seeds OMPL's process-wide generator (ompl::RNG::setSeed) the first time it is called, which must
/// happen before any OMPL planner or sampler exists (OMPL hands every new generator a seed drawn
/// from it; once it has, a new global seed no longer makes runs repeat). Thread-safe. Later calls with the
/// same seed return true and do nothing; a later call with a different seed changes nothing and
/// returns false (OMPL cannot be re-seeded deterministically once it has produced seeds).
/// planJointPath() does not depend on it (it seeds locally). Seeds are reduced to 32 bits (0 -> 1).
bool setGlobalSeed(std::uint64_t seed);

}  // namespace symdock
