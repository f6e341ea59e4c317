// symdock — a certified lower bound on the docking time T for any number of joints N (SPEC §2, §7).
//
// Goal set (SPEC §7, the terminal conditions of planner/collocation.hpp), in the symmetric joint
// space q in R^N:
//   G = { q : lower <= q <= upper,                                        (joint limits, a box)
//             endA(q) in S + [-e, e]^2,                                    (Eq. 2; e = position_tolerance)
//             cos(phi_1(q) - alpha) >= cos(axis_tolerance) if a docking axis alpha is given }
// with endA(q) = (l* + sum_i l_i cos phi_i, sum_i M_i l_i sin phi_i) (Eq. 2), phi_i = sum_{j>=i} c_j q_j
// (Eq. 7 corrected), phi_1 = c^T q (Eq. 17), and S the target positions over the admissible arrival
// times: S = { p_T + v_T t : t in [t_min, t_max] } (a point for a static target).
//
// Distance. d* = min over g in G of ||g - q_start||_inf (the Chebyshev distance). For N <= 2 G is
// finite (the IK branches); for N > 2 it is an (N-2)-dimensional manifold and d* is a global
// optimisation problem. goalChebyshevDistance() returns d_lo <= d* <= d_hi, where
//   d_hi = ||g - q_start||_inf of a goal posture g actually found (the witness: endA within 1e-12 m
//          times max(1, l) of S + [-e, e]^2, the axis and the limits exactly), and
//   d_lo is PROVEN: the cube C(d_lo) = { q : ||q - q_start||_inf <= d_lo } intersected with the joint
//          box contains no point of G.
// Method: bisection on d in [d_lo, d_hi]; each trial d is settled by a depth-first branch and bound
// over the box C(d) ∩ [lower, upper]. A sub-box B (centre c, radii r, phi_i - phi_i(c) in
// [-rho_i, rho_i], rho_i = sum_{j>=i} c_j r_j; the phi_i intervals are exact, phi is linear in q)
// is excluded by, in this order:
//   1. the axis condition, a union of slabs c^T q in alpha + [-tol, tol] + 2 pi Z (exact, Eq. 17);
//      it also contracts B (interval hull consistency) when one slab meets it;
//   2. per-link affine forms of Eq. 2: cos phi_i = cos phi_i(c) - sin phi_i(c) (phi_i - phi_i(c)) + e,
//      |e| <= rho_i^2 / 2 max|cos| over the interval (Taylor), or the interval's midpoint and
//      half-width, whichever error is smaller (sin likewise). The linear parts are a 2-D zonotope
//      endA(c) + sum_k G_k (q_k - c_k) (G = J_v(c) of Eq. 11 when every link is Taylor) plus an
//      error box; B is excluded when a separating direction exists among the generator normals
//      (exact for a 2-D zonotope), and with an axis among the facet normals of the 3-D zonotope
//      (G_k, c_k). The same slabs contract B on every coordinate; also the natural interval
//      extension X in l* + sum l_i [cos phi_i], Y in sum M_i l_i [sin phi_i];
//   3. the hull test, a support function by dynamic programming along the chain: for a direction u,
//      u . endA(q) = u_X l* + sum_i h_i(phi_i), h_i(phi) = u_X l_i cos phi + u_Y M_i l_i sin phi, and
//      phi_i = phi_{i+1} + c_i q_i, so V_N(phi) = h_N(phi), V_i(phi) = h_i(phi) + max over q_i in
//      [lo_i, hi_i] of V_{i+1}(phi - c_i q_i) is a one-variable recursion. On a grid of step delta
//      per phi_i (cell bound: centre value + |(u_X l_i, u_Y M_i l_i)| delta / 2, windows widened to
//      every touched cell, sliding maxima: O(cells)) V_1 bounds max u . endA over B for each cell
//      ("slice") of phi_1. A slice is settled when min over the target set of u . t exceeds its
//      bound (or it misses the axis slabs); B is excluded when every slice is. Directions: per-slice
//      Frank-Wolfe steps towards the target on the traced-back support points, at most 12 per box;
//      delta = max(relative_gap d / 40, 0.02 mean_k c_k (hi_k - lo_k)). Slicing by phi_1 makes this
//      a non-convex test: the image of a large cube is a curved band whose hull contains the target
//      (measured: without slices chain_41_link stalls at d_lo = 0.6 d_hi, with them it certifies);
//   An undecided box is bisected along its widest dimension scaled by its sensitivity (|G_k| plus
// the growth of the affine errors with r_k); a projected Gauss-Newton projection onto G inside C(d)
// from the box centre (every max(2, N/2) levels, and for boxes narrower than 1e-11) finds goal
// postures: a found posture settles the trial (d >= d*, d_hi decreases).
// Floating point: every enclosure, slab, contraction and DP cell is inflated outward by about
// 1e-11 relative to the magnitudes involved (l, the radii, the target) or 1e-12 relative to the
// summed angles, far above the rounding of the O(N) sums (N eps); sin/cos bounds by 1e-15.
// d_hi starts from a projection of q_start onto G (or inverseKinematics() with restarts) followed by a
// local descent of the inf-norm (re-projection into shrinking cubes). The first trial is
// (1 - relative_gap) d_hi (typically the only one), then bisection. Budget: each trial may use half
// of the boxes and of the time left, so a trial that runs out leaves room for easier trials below
// it and an uncertified result still carries a useful proven d_lo. No allocation per box: the DFS
// stack and the DP grids are reserved once (grid sizes are bounded by N^2 / 0.02 cells).
// Measured (Release, one core): homogeneous_12_link (N = 6) 41 boxes, 3 ms; chain_41_link (N = 20)
// 587 boxes, 0.4 s; both to the 0.5 % gap. Random folded chains with N ~ 20 can exhaust the default
// 10 s (then uncertified, gaps of ~5-20 % measured); N <= 8: typically < 0.3 s.
//
// Unbounded joints: an infinite side of the box is replaced by q_start,j +- the posture period
// P_j = 2 pi / c_j (and by +- P_j / 2 when both sides are infinite): every goal posture has a
// period-shifted copy at most that far away with the same endA and phi_1 mod 2 pi, so d* is unchanged.
//
// Time bound. Each joint is an independent double integrator with |qdot_j| <= v, |qddot_j| <= a
// (SPEC §7, the same limits for every joint), starting at rest; to move by D within time t with a
// final rate <= v_final it needs t >= minimumJointTime(D, v, a, v_final) (planner/trajectory.hpp),
// increasing in D. A trajectory arriving at T in G therefore has T >= minimumJointTime(d*, ...) >=
// minimumJointTime(d_lo, ...). For a moving target S depends on the arrival time: the bound is first
// computed with t in [0, t_max] and then re-computed with t in [T_lo, t_max] (sound: T >= T_lo is
// proven) until T_lo stops growing; T_lo > t_max proves infeasibility within t_max.
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"
#include "problems/problem.hpp"

#include <cstddef>
#include <limits>
#include <optional>
#include <string>

namespace symdock {

/// The goal set G of the file comment.
struct GoalSet {
  VecX lower, upper;  ///< joint box [rad] (size N; entries may be +-infinity; lower_j > upper_j: G empty)
  Vec2 position = Vec2::Zero();  ///< p_T [m], reference frame
  Vec2 velocity = Vec2::Zero();  ///< v_T [m/s]
  double t_min = 0.0, t_max = 0.0;  ///< arrival time window [s] (only used when v_T != 0)
  std::optional<double> axis;       ///< docking axis alpha [rad]: phi_1 within axis_tolerance of it
  double axis_tolerance = 0.0;      ///< [rad], >= 0 (>= pi: no constraint)
  double position_tolerance = 0.0;  ///< e [m] >= 0: end A anywhere in S + [-e, e]^2 (0: exactly on S)
};

/// The goal set of a problem file: limits [limit_min, limit_max] for every joint, the target
/// position, velocity, docking axis and its tolerance, t in [0, planning.time_limit].
GoalSet dockingGoalSet(const DockingProblem& problem);

struct ChebyshevBoundOptions {
  double relative_gap = 0.005;  ///< stop when d_lo >= (1 - relative_gap) d_hi
  double absolute_gap = 1e-9;   ///< ... or when d_hi - d_lo <= absolute_gap [rad]
  /// Total boxes over all trials. Each trial may use half of what is left, so a trial that hits
  /// its share leaves room for easier trials below it: the result is then not certified, but
  /// `lower` is still proven.
  std::size_t max_boxes = 2'000'000;
  /// Wall-clock limit [s] (checked every 16 boxes; each trial may use half of the time left),
  /// same effect as the box budget. It makes the tightness (never the soundness) of an uncertified
  /// result depend on the machine. >= 1e7: no limit.
  double max_seconds = 10.0;
};

struct ChebyshevBound {
  /// PROVEN lower bound on d* [rad] (always valid, also when certified is false; +inf: G is empty).
  double lower = 0.0;
  /// ||witness - q_start||_inf [rad] (+inf when no goal posture was found).
  double upper = std::numeric_limits<double>::infinity();
  VecX witness;            ///< the goal posture achieving `upper` (empty when none was found)
  bool certified = false;  ///< the gap target was met, or G was proven empty
  bool empty = false;      ///< G is proven empty (lower = +inf)
  std::size_t boxes = 0;   ///< boxes processed over all trials
  int trials = 0;          ///< bisection trials (exclusion proofs attempted)
  int projections = 0;     ///< local projections onto G attempted
  std::size_t support_programs = 0;  ///< support dynamic programmes run (hull tests)
  std::string message;     ///< what happened (gap, cap hit, unresolved box, ...)
};

/// Bounds d* = min_{g in G} ||g - q_start||_inf (file comment). Throws std::invalid_argument on size
/// mismatches, non-finite q_start / target / tolerances, negative tolerances, t_min > t_max (moving
/// target) or invalid options (relative_gap not in (0, 1), absolute_gap < 0, max_boxes = 0,
/// max_seconds <= 0). Allocates O(N^2) once per call; nothing per box.
ChebyshevBound goalChebyshevDistance(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                     const ChebyshevBoundOptions& options = {});

struct TimeLowerBound {
  /// PROVEN lower bound on the arrival time T [s] of any trajectory within the limits from rest at
  /// q_start into G (+inf: G empty, or T_lo > t_max for a moving target).
  double time = 0.0;
  bool certified = false;   ///< distance.certified of the last distance bound
  ChebyshevBound distance;  ///< the last distance bound (arrival window [t_lo, t_max])
  int iterations = 0;       ///< distance bounds computed (1 for a static target)
  std::string message;
};

/// T_lo = minimumJointTime(d_lo, max_rate, max_accel, terminal_rate) (file comment), iterated over
/// the arrival window for a moving target (goal.t_min is the first window start, goal.t_max its end).
/// terminal_rate bounds |qdot_j(T)| (max_rate when nothing better is known; 0 for rest-to-rest).
/// Throws like goalChebyshevDistance() and minimumJointTime().
TimeLowerBound certifiedTimeLowerBound(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                       double max_rate, double max_accel, double terminal_rate,
                                       const ChebyshevBoundOptions& options = {});

}  // namespace symdock
