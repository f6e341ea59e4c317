// symdock — the reachable sets of one joint as a double integrator (planner/lower_bound.hpp, "Terminal
// rates"; SPEC §7: |qdot| <= v, |qddot| <= a, starting at rest). R(t) = { (x, w) : |w| <= m = min(v,
// a t), x_min(w, t) <= x <= x_max(w, t) }, x_min(w, t) = -x_max(-w, t); x_max is concave and
// nondecreasing in w, so R(t) is convex and the rates compatible with a displacement interval form
// an interval [w_lo(D_lo), w_hi(D_hi)], w_lo convex nondecreasing, w_hi(D) = -w_lo(-D).
#pragma once

namespace symdock {

/// x_max(v, t): the largest displacement a double integrator (|qdot| <= max_rate, |qddot| <=
/// max_accel) starting at rest reaches at time t with final rate v (file comment, "Terminal
/// rates"); requires |v| <= min(max_rate, max_accel t). Plain floating point.
double doubleIntegratorMaxDisplacement(double v, double t, double max_rate, double max_accel);

/// The terminal rates v with (D, v) in R(t) for some displacement D in [D_lo, D_hi]: the interval
/// [v_lo, v_hi] (outward-rounded: by ~1e-15 relative, up to ~sqrt(eps) ~ 1e-7 near the reach limit
/// x_max(m), where the ends have a square-root branch point); false when it is (proven) empty.
bool doubleIntegratorTerminalRates(double D_lo, double D_hi, double t, double max_rate, double max_accel, double& v_lo,
                                   double& v_hi);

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
