// symdock campaign — the measurements both campaigns take of a flight on the true chain.
#pragma once

#include "kinematics/types.hpp"
#include "problems/problem.hpp"

#include <vector>

namespace symdock {

/// Certified lower bound of the true chain's clearance over a trace of joint points and joint
/// angles: the symmetric geometry's clearances at q = symmetricJoints(theta) minus the deviation
/// delta = max_k |P_k - P_k,sym(q)|, twice for self pairs (the bound of planner/validation.hpp);
/// +inf when the problem has no collision pairs. Obstacles and joint points in the reference frame
/// at t = 0 (initial_frame_angle 0). `points` and `theta` have one entry per trace point
/// (std::invalid_argument otherwise).
double traceClearance(const DockingProblem& problem, const std::vector<Points2>& points, const std::vector<VecX>& theta);

/// The contact normal speed v_n [m/s] lies inside the problem's capture window target.capture_speed.
bool inCaptureWindow(const DockingProblem& problem, double v_n);

}  // namespace symdock
