// symdock — the goal postures of the sampling stage (planner/sampling.hpp; docs/physics.md §9):
// inverse-kinematics solutions of the docking target that are valid (planner/structure_checker.hpp)
// and away from singular postures.
//
// Goal region: the target position (target.position, in the reference frame at t = 0, which is the
// reference frame of the symmetric model: under symmetric motion it does not rotate), plus, when
// target.docking_axis is set, the end link's outward direction (cos phi_1, sin phi_1) within
// target.axis_tolerance of the axis. Goal configurations are inverse-kinematics solutions inside the
// joint limits (inverseKinematicsBranches: all position-only branches filtered by the axis tolerance,
// plus solutions with end_angle = axis + {0, +-0.5, +-0.9} * tolerance), filtered by validity;
// when none of them is valid, the same again with the IK started from and pulled towards q_start
// (long chains: the IK's default start and random restarts curl them into self-collision).
//
// Goal postures keep a margin: sigma_min(J_v(g)) >= goal_singular_margin * l (l = total length). At
// the goal, and only there, the plan needs J_v: the capture-speed rows prescribe end A's velocity
// through J_v(q(T)) qdot(T) (collocation.hpp), and after T the tracker's pure feedback (Eq. 43,
// validation.hpp) must move end A in every direction to close the residual error, under a
// singularity guard that stops a flight at a near-singular sample. A singular goal would make both
// ill-posed; a margin of 1e-3 l removes only a thin band of the goal manifold.
#pragma once

#include "kinematics/types.hpp"
#include "planner/structure_checker.hpp"
#include "problems/problem.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace symdock {

/// Default goal singular margin: sigma_min(J_v(g)) >= 1e-3 x total length [m/rad] (file comment).
inline constexpr double kGoalSingularMargin = 1e-3;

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

/// Why q is not a valid goal configuration of the problem's target (the tests of
/// goalConfigurations: end A on target.position to 1e-9 x (1 + l), the docking axis within its
/// tolerance, valid, sigma_min(J_v) >= goal_singular_margin * l); empty when it is one.
std::string whyNotGoalConfiguration(const DockingProblem& problem, const StructureChecker& checker, const VecX& q,
                                    double goal_singular_margin = kGoalSingularMargin);

}  // namespace symdock
