// symdock — the sampling stage of the planner (docs/physics.md §9): a certified collision-free joint
// path q_start -> goal with OMPL, before the trajectory optimiser adds time, rates and contact.
// Validity and motion certification: planner/structure_checker.hpp; the goal postures:
// planner/goal_postures.hpp; the OMPL adapters (seeding, the serial PRM): planner/ompl/, compiled
// into the OMPL module libsymdock_ompl.so, which the first planning call loads
// (planner/ompl_module_detail.hpp, docs/architecture.md "The run-time modules"): the core does not
// link OMPL.
//
// Goal region: the valid goal configurations of the target (goalConfigurations), handed to the
// planner as an ompl::base::GoalStates. A target outside the symmetric workspace (insideWorkspace)
// is rejected before any inverse kinematics or sampling; no valid goal configuration ->
// InfeasibleTarget as well.
// Straight first (SamplingOptions::straight_first, the default): the goal configurations, nearest
// first, are tried for a certified straight joint motion from q_start before any planner runs; the
// first that certifies is the path (PathSource::StraightFirst; the shortest joint path to that goal),
// and neither the planner nor the OMPL module is loaded or run.
// The planner runs only when no straight motion certifies, or when straight_first is off.
// When the planner ends without a path (its time limit, or max_iterations) and straight_first is
// off, the straight joint motion from q_start to the nearest goal configuration whose continuous
// motion certifies (StructureChecker::checkMotion) is the path (PathSource::StraightFallback; not
// simplified): in 100 dimensions the sampler's steps rarely connect even where the direct motion is
// free. NoPath only when no such motion exists either.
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
// for a static target). The workspace and goal checks that make a target
// infeasible are those of the t = 0 position.
//
// Planners (SamplingOptions::planner): "RRTConnect" (default), "RRT", "RRTstar", "BITstar", "PRM",
// "PRMstar". All use path length in joint space (Euclidean, rad) as the objective. The asymptotically
// optimal ones (RRTstar, BITstar, PRM, PRMstar) would otherwise use the whole time limit: they get the
// cost threshold cost_threshold_factor * (straight-line distance from the start to the nearest goal
// configuration) and stop as soon as a path at least that good is found, or at time_limit.
//
// Reproducibility. Every random source of one planJointPath() call is seeded locally from
// options.seed (planner/ompl/seeded_planners.hpp), never from OMPL's process-wide seed generator.
// Same options + same problem -> the identical path, in the same process or another and on any
// thread, PROVIDED the planner stops by its own criterion (first solution for RRTConnect/RRT; the
// cost threshold for the optimal ones) or by options.max_iterations rather than by the wall clock.
// "PRM" and "PRMstar" run a single-threaded PRM whose rounds are counted in termination-condition
// calls (kPrmRoundCalls), not in time; OMPL's own PRM::solve() races a solution thread against the
// roadmap. No approximate solutions. setGlobalSeed() seeds OMPL's global generator once (see its
// comment) for the other OMPL objects a program may create.
#pragma once

#include "kinematics/types.hpp"
#include "planner/collision.hpp"
#include "planner/goal_postures.hpp"
#include "planner/structure_checker.hpp"
#include "problems/deadline.hpp"
#include "problems/problem.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

/// Termination-condition calls of one expandRoadmap() round of the serial PRM (growRoadmap: twice).
inline constexpr unsigned kPrmRoundCalls = 32;
/// Moving target: the arrival-time fixed point stops when estimate and time differ by at most this [s] ...
inline constexpr double kArrivalTimeTolerance = 1e-3;
/// ... or after this many goal-region evaluations.
inline constexpr int kMaxArrivalIterations = 12;

struct SamplingOptions {
  /// One of plannerNames(): "RRTConnect", "RRT", "RRTstar", "BITstar", "PRM", "PRMstar"; anything else throws.
  std::string planner = "RRTConnect";
  std::uint64_t seed = 1;            ///< seeds every random source of the call (file comment)
  double time_limit = 5.0;           ///< planner wall-clock budget [s] > 0
  unsigned max_iterations = 0;       ///< > 0: also stop after this many termination checks (~iterations)
  /// Goal postures only: sigma_min(J_v(g)) >= goal_singular_margin * total length [m/rad]
  /// (goal_postures.hpp); the path itself may cross the singular set.
  double goal_singular_margin = kGoalSingularMargin;
  /// Plan to this goal posture only instead of the inverse-kinematics goal configurations (static
  /// targets; whyNotGoalConfiguration must accept it, else InfeasibleTarget naming why).
  std::optional<VecX> goal_posture;
  /// Optimal planners stop at a path no longer than this factor times the straight-line lower bound.
  double cost_threshold_factor = 1.5;
  double range = 0.0;                ///< planner step (RRT family) [rad]; 0: OMPL's default (0.2 x extent)
  bool simplify = true;              ///< PathSimplifier::simplifyMax (shortcuts + B-spline smoothing), certified
  /// A budget or stop request (problems/deadline.hpp) that also stops the planner, the simplifier
  /// and every motion check when it expires (the caller checks it: the result is then not used).
  /// Null: none.
  const Deadline* deadline = nullptr;
  /// Output resolution: consecutive waypoints differ by at most this in every joint [rad]; <= 0: no
  /// interpolation (the planner's / simplifier's vertices only).
  double resolution = 0.02;
  std::size_t max_goal_states = 32;  ///< valid IK goal configurations handed to the planner
  /// Silence OMPL's console output during the call. OMPL's output handler is process-wide: it stays
  /// silenced while any quiet call runs (a counted scope, safe on any number of threads), and the
  /// handler found by the first of them is restored when the last ends.
  bool quiet = true;
  /// Try the straight joint motion first (file comment, "Straight first"): when the motion from
  /// q_start to a goal configuration certifies, the nearest such goal's straight motion is the
  /// path and the planner (and the OMPL module) is not run.
  bool straight_first = true;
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
  /// Where the path comes from (file comment): the certified straight joint motion to the nearest
  /// goal configuration whose motion certifies, before any planner (StraightFirst) or after the
  /// planner found none (StraightFallback), or the planner's simplified path (Planner).
  enum class PathSource { StraightFirst, Planner, StraightFallback };
  PathSource path_source = PathSource::Planner;
  std::size_t goal_states = 0;  ///< number of valid goal configurations
  /// Time [s] at which the goal region's target position is predicted (file comment, "Moving target"):
  /// the estimated arrival time; 0 for a static target (and before the goal region is built).
  double goal_time = 0.0;
  /// The target position the goal region is built at [m]: target.position + target.velocity * goal_time.
  Vec2 goal_position = Vec2::Zero();
};

const char* toString(SamplingResult::Status status);
/// "straight" (StraightFirst), "planner", "straight_fallback": `plan --json`'s stages.sampling.path.
const char* toString(SamplingResult::PathSource source);
/// The names SamplingOptions::planner accepts, the default first.
const std::vector<std::string>& plannerNames();

/// Plans a certified collision-free joint path from q_start (size N) to the problem's target. Safe
/// on any number of threads at once (the random sources are seeded per call). Caller mistakes (size of q_start, unknown planner name, non-positive time_limit) throw
/// std::invalid_argument; every expected failure is a status with a message. The OMPL module that
/// cannot be loaded throws module_detail::ModuleError (exit 20, docs/exit-codes.md).
SamplingResult planJointPath(const DockingProblem& problem, const VecX& q_start, const SamplingOptions& options = {});

/// Seeds OMPL's process-wide generator (ompl::RNG::setSeed) the first time it is called, which must
/// happen before any OMPL planner or sampler exists (OMPL hands every new generator a seed drawn
/// from it; once it has, a new global seed no longer makes runs repeat). Thread-safe. Later calls with the
/// same seed return true and do nothing; a later call with a different seed changes nothing and
/// returns false (OMPL cannot be re-seeded deterministically once it has produced seeds).
/// planJointPath() does not depend on it (it seeds locally). Seeds are reduced to 32 bits (0 -> 1).
/// Loads the OMPL module (as planJointPath).
bool setGlobalSeed(std::uint64_t seed);

}  // namespace symdock
