// symdock — the reachable sets of one joint as a double integrator, |qdot| <= v, |qddot| <= a,
// starting at rest (docs/physics.md §11.2): the closed-form rate roots of the contact search. The
// public pieces (doubleIntegratorMaxDisplacement, doubleIntegratorTerminalRates) are declared in
// planner/bound/lower_bound.hpp. Internal to the bound (not installed).
#pragma once

#include "planner/bound/lower_bound.hpp"

namespace symdock {

namespace lb {

/// w_lo(D) at time t: the smallest v in [-m, m] with x_max(v, t) >= D (closed form, plain rounding);
/// +inf when D > x_max(m, t).
double rateLowerRoot(double D, double t, double V, double A);

/// w_lo(D) at time t and its slope (a subgradient: w_lo is convex). False when D is beyond
/// (1 - 1e-9) of the reach or the slope is ill-conditioned (near the square-root branch point).
bool rateLowerSlope(double D, double t, double V, double A, double& v, double& slope);

/// Rounding allowance of the closed-form rate roots at time t (sqrt of a few eps times the scale).
double rateRootError(double t, double V, double A, double scale);

}  // namespace lb

}  // namespace symdock
