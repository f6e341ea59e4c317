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
// (planner/box_search.hpp) over boxes in LINK-ANGLE space phi_i = sum_{j>=i} c_j q_j (c_j q_j =
// phi_j - phi_{j+1}, phi_{N+1} = 0): endA is a sum of per-link terms, so every link-angle
// uncertainty enters once (the same boxes and position tests as the contact search below). The
// root box holds the chain sums of C(d) ∩ [lower, upper]; a box is excluded (and contracted) by:
//   1. bounds consistency of the chain: q_j = (phi_j - phi_{j+1}) / c_j within C(d) ∩ [lower, upper]
//      (forward and backward along the chain), and the axis slabs phi_1 in alpha + [-tol, tol] + 2 pi Z
//      (exact, Eq. 17; one slab meeting the box contracts phi_1 to it);
//   2. the natural interval extension X in l* + sum l_i [cos phi_i], Y in sum M_i l_i [sin phi_i]
//      (exact per-link sin/cos ranges, planner/interval.hpp);
//   3. the exact per-link support function along Frank-Wolfe directions towards the target (the
//      maximum of u_X l_i cos phi + u_Y M_i l_i sin phi over an interval: the amplitude when its
//      direction lies in the arc, else the larger end value), 6 directions per box;
//   4. the centred linear form endA(c) + sum_i G_i (phi_i - c_i) + e, G_i = (-l_i sin c_i, M_i l_i
//      cos c_i), per-link error min(Taylor r_i^2 / 2 max|cos|, interval width + r_i): B is
//      excluded when the axes, the target segment's normal or a generator normal separates it from
//      the target, and the same slabs contract every phi_i (hull consistency).
//   Tests 1-4 repeat while the box shrinks by >= 20 %. An undecided box is bisected along its widest
// link angle; a projected Gauss-Newton projection onto G inside C(d) from the box centre (every
// max(2, N/2) levels, and for boxes narrower than 1e-11) finds goal postures: a found posture settles
// the trial (d >= d*, d_hi decreases). (A joint-space engine with a sliced support dynamic
// programme was replaced by this one: measured on every shipped problem and the random chains of
// tests/test_lower_bound.cpp, it certifies the same gaps with fewer boxes, e.g. chain_41_link 261
// instead of 587 boxes at the same d_lo.)
// Floating point: every enclosure, slab and contraction is inflated outward by about 1e-11 relative
// to the magnitudes involved (l, the radii, the target) or 1e-12 relative to the summed angles, far
// above the rounding of the O(N) sums (N eps); sin/cos bounds by 1e-15 (planner/interval.hpp).
// d_hi starts from a projection of q_start onto G (or inverseKinematics() with restarts) followed by a
// local descent of the inf-norm (re-projection into shrinking cubes). Trials aim at a quarter of the
// gap: the first is (1 - relative_gap / 4) d_hi (typically the only one), then bisection; the result
// is certified when d_lo >= (1 - relative_gap) d_hi. Budget: max_boxes boxes over all trials, each
// trial at most half of what is left, so a trial that runs out leaves room for easier trials below
// it and an uncertified result still carries a useful proven d_lo. The box count makes the result
// identical on any machine (the optional max_seconds does not).
// Measured (Release, one core, relative_gap 0.5 %): homogeneous_12_link (N = 6) 35 boxes, < 1 ms;
// chain_41_link (N = 20) 623 boxes, 10 ms; the docking axis 2.5 rad off the free optimum of
// homogeneous_12_link: 3 boxes.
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
//
// Terminal rates (certifiedTimeLowerBoundWithContact). The bound above lets every joint arrive at
// max_rate, but at contact end A must move with the target: v_rel = J_v(q(T)) qdot(T) - v_T in the
// capture set C (SPEC §7; with a docking axis alpha, n = (cos alpha, sin alpha): v_rel . n in
// [v_min, v_max] and |v_rel . perp(n)| <= v_t,max, a rectangle; without: the disc |v_rel| <= v_max,
// the lower speed v_min dropped). Relaxation (every NLP constraint is kept or dropped: path joint
// limits, clearance, torque, the v_min annulus): each joint is an independent double integrator
// from rest, |qdot| <= v, |qddot| <= a, and
//   T_relax = inf { t : exists q in G (end A at the target at time t), qd with
//                   (q_j - q0_j, qd_j) in R(t) for all j, J_v(q) qd - v_T in C }.
// Reachable set R(t) of (displacement x, rate w) at time t from rest: |w| <= m = min(v, a t) and
// x_min(w, t) <= x <= x_max(w, t), x_min(w, t) = -x_max(-w, t), where x_max integrates the pointwise
// largest admissible rate profile u(s) = min(a s, w + a (t - s), v) (every admissible profile ending
// at w lies below all three): with p = (w + a t) / 2,
//   p <= v:  x_max = (2 p^2 - w^2) / (2 a)                              (triangular)
//   p >  v:  x_max = (2 v^2 - w^2) / (2 a) + v (t - (2 v - w) / a)        (trapezoidal).
// x_max is concave and nondecreasing in w (dx/dw = (a t - w) / (2 a), resp. (v - w) / a), so R(t) is
// convex and the rates compatible with a displacement interval [D_lo, D_hi] form the interval
// [w_lo, w_hi]: w_lo(D_lo) = the smallest w with x_max(w) >= D_lo (closed form a t - sqrt(2 a^2 t^2 -
// 4 a D) on the triangular branch, v - sqrt(2 a v t - v^2 - 2 a D) on the trapezoidal one, -m below
// x_max(-m)), w_hi(D_hi) = -w_lo(-D_hi); empty when D_lo > x_max(m) or D_hi < -x_max(m)
// (doubleIntegratorTerminalRates(), outward by ~sqrt(eps) near the reach limit). w_lo is convex and
// nondecreasing in D (the inverse of a concave increasing function), w_hi concave. Waiting at rest
// first shows R(t') within R(t) for t' <= t: infeasibility at t proves it for every earlier arrival.
// Method: stage 1 is certifiedTimeLowerBound(..., terminal rate max_rate) with the same options
// (T_dist, the floor; its witness starts the upper side). Stage 2: a witness of the relaxation, the
// distance witness improved by a random local descent of its arrival time over G (projection onto
// G; the arrival time of a posture: bisection on t of the exact point test, the 2-D distance from
// v_T + C to the zonotope J_v(q) prod [w_lo(d_j), w_hi(d_j)]). Stage 3: a best-first branch and bound
// (planner/box_search.hpp) over the same link-angle boxes as the distance trials (measured: at the
// homogeneous_12_link witness a q box of radius 0.04 rad bounds 9.4 % below its arrival time, a phi
// box 0.9 %). Per box (planner/link_box.hpp, planner/contact_box.hpp):
//   position: tests 1, 2 and 4 of the distance method (the support test 3 rarely excludes a box
//     that follows the goal manifold: left out), with q_j in the joint box within reach of the
//     threshold (UNcapped by the posture periods: a period copy has other displacements, hence other
//     rates) and, for a moving target, the target segment of the arrival times [max(t_min, T_dist), thr];
//   a PROVEN box bound lb, at least the parent's bound and the time for the smallest displacement
//     of the box: the aim (1 - 0.9 relative_gap) thr when the velocity test excludes the box at
//     the aim (no arrival by then; the box is never expanded), else the parent's bound, raised by
//     one probe (0.25 relative_gap thr above it) until every open bound has left the floor, and
//     bisected between there and the aim (to 0.25 relative_gap thr) only past 3/10 of the box
//     budget or when the budget ends the search (BoxSearch refines the open boxes then): a box
//     below the aim is expanded whatever its bound when the search certifies, so the bisection
//     only matters when the budget ends it. Velocity test at t, for a direction w:
//       (a) interval certificate: min over J in the enclosure of J_v over the box (exact per-link
//           sin/cos ranges) and qd in the box rate intervals of w . (J qd) (per-joint bilinear minima
//           over the four corners) above the support of v_T + C;
//       (b) centred certificate (second order): with w(phi) = w + (beta . dphi) perp(w), a_j(phi) =
//           w(phi) . J_j(phi) = a_j(c) + G_j . dphi + e_j (|e_j| <= c_j sum_{i<=j} (A_i r_i^2 / 2 +
//           tau_max A'_i r_i), per-link amplitudes A_i), a joint whose a_j keeps its sign over the box
//           contributes a_j(phi) w_lo(d_j) (or w_hi) >= a_j(c) (w_lo(d_c) + w_lo'(d_c)(d_j - d_c)) +
//           w_lo(d_c) G_j . dphi - remainders (convexity of w_lo: the tangent lies below), the others
//           their interval minimum; the capture support sigma_C(w(phi)) is bounded above likewise; the
//           resulting linear form in dphi is minimised over the box subject to endA(phi) on the target
//           (Lagrange multipliers lambda for the linearised position, weighted least squares + IRLS,
//           and lambda = 0; per-link position remainders). w: the maximiser of the exact point problem
//           at the box centre (the 2-D zonotope distance, exact by its breakpoints); beta = 0, then
//           beta keeping w(phi) perpendicular to J_k(phi) to first order for the "edge" joint k
//           (|w . J_k(c)| smallest: the nearest zonotope point lies on its edge, whose kink would
//           otherwise cost first order). Positive margin (after 1e-11 relative rounding pads) =
//           excluded.
//   Split: the widest link angle. Children start from the parent's bound; boxes reaching the
//   threshold thr (the best witness time) are dropped; box centres are projected onto G every
//   max(2, N/2) levels for witnesses. Result: min(thr, smallest open lb) (>= T_dist), certified when
//   it reaches (1 - relative_gap) thr; the search aims at 0.9 relative_gap (a margin, so that a
//   late better witness does not leave the bound at the edge of the gap). Budget: stage 1 as
//   certifiedTimeLowerBound; stage 3 at most max_contact_boxes boxes (deterministic); the box memory
//   is capped at 96 MB; the search also stops when its bound has not left T_dist after 20000 boxes.
// Measured (Release, one core, default options): homogeneous_12_link (N = 6) 3.0776 s (distance
// bound 2.3346 s), 26152 boxes, 0.93 G instructions (~0.1 s; 4.06 G before the aim, the coarse
// bounds and the O(G log G) zonotope distance), certified; NLP optimum 3.0932 s (gap 0.50 %).
// obstacles_12_link (axis) 3.9145 s (NLP 3.9350 s), 23408 boxes, 0.89 G instructions. five_link_odd,
// matunaga_four_link (N = 2): within 0.2 % of the NLP, < 10 boxes. Random N = 3..5 chains (static,
// axis, moving): 0.2-0.6 % below the NLP. N >= 10 little gain (chain_41_link, N = 20: no gain
// within the 20000-box no-progress limit, ~0.45 s; the distance bound 1.2310 s is returned).
// Caveat: the bound is for continuous-time limits; the transcription checks |qdot| <= v at the
// nodes only (between nodes it may exceed v by a h / 4, planner/collocation.hpp; plan() retimes).
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"
#include "planner/reachable_set.hpp"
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
  /// Boxes of the distance bound, over all trials (deterministic: the same result on any machine).
  /// Each trial may use half of what is left, so a trial that hits its share leaves room for
  /// easier trials below it: the result is then not certified, but `lower` is still proven.
  /// Default: ~4x what the hardest measured trial needs (homogeneous_12_link with a docking axis
  /// 2.5 rad off its free optimum: 5187 boxes; chain_41_link, N = 20: 587); ~30 s if exhausted at N = 20.
  std::size_t max_boxes = 40'000;
  /// Boxes of the contact search (certifiedTimeLowerBoundWithContact, stage 3; deterministic).
  /// Default: ~4x what the shipped N = 6 problems need to certify (~25000 boxes, ~0.4 s).
  std::size_t max_contact_boxes = 100'000;
  /// Optional wall-clock limit [s] on top of the box budgets (checked before every bisection; each
  /// distance trial may use half of the time left). It makes the tightness (never the soundness)
  /// of an uncertified result depend on the machine. >= 1e7 (the default): no limit.
  double max_seconds = 1e7;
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
  std::size_t support_programs = 0;  ///< always 0 (kept for compatibility: the joint-space support DP is gone)
  std::string message;     ///< what happened (gap, cap hit, unresolved box, ...)
};

/// Bounds d* = min_{g in G} ||g - q_start||_inf (file comment). Throws std::invalid_argument on size
/// mismatches, non-finite q_start / target / tolerances, negative tolerances, t_min > t_max (moving
/// target) or invalid options (relative_gap not in (0, 1), absolute_gap < 0, max_boxes = 0,
/// max_seconds <= 0). Allocates O(N) once per call and the box pool (no allocation per box once grown).
ChebyshevBound goalChebyshevDistance(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                     const ChebyshevBoundOptions& options = {});

struct TimeLowerBound {
  /// PROVEN lower bound on the arrival time T [s] of any trajectory within the limits from rest at
  /// q_start into G (+inf: G empty, or T_lo > t_max for a moving target).
  double time = 0.0;
  /// distance.certified of the last distance bound; with contact: the contact search met its gap
  /// (time >= (1 - relative_gap) upper).
  bool certified = false;
  ChebyshevBound distance;  ///< the last distance bound (arrival window [t_lo, t_max])
  int iterations = 0;       ///< distance bounds computed (1 for a static target)
  std::string message;
  // certifiedTimeLowerBoundWithContact() only:
  bool contact = false;         ///< the contact search ran (time >= distance_time)
  double distance_time = 0.0;   ///< the distance-only bound (terminal rate max_rate)
  double upper = std::numeric_limits<double>::infinity();  ///< best witness time of the relaxation [s]
  VecX witness;                 ///< its goal posture (empty: none)
  VecX witness_rates;           ///< terminal rates near it (reporting only: projected onto a disc enclosing C)
  std::size_t contact_boxes = 0;  ///< boxes of the contact search
};

/// T_lo = minimumJointTime(d_lo, max_rate, max_accel, terminal_rate) (file comment), iterated over
/// the arrival window for a moving target (goal.t_min is the first window start, goal.t_max its end).
/// terminal_rate bounds |qdot_j(T)| (max_rate when nothing better is known; 0 for rest-to-rest).
/// Throws like goalChebyshevDistance() and minimumJointTime().
TimeLowerBound certifiedTimeLowerBound(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                       double max_rate, double max_accel, double terminal_rate,
                                       const ChebyshevBoundOptions& options = {});

// doubleIntegratorMaxDisplacement(), doubleIntegratorTerminalRates(): planner/reachable_set.hpp.

/// The capture set C of v_rel = J_v(q(T)) qdot(T) - v_T: center + [-1, 1] g1 + [-1, 1] g2 + disc(radius).
struct CaptureSet {
  Vec2 center = Vec2::Zero();  ///< [m/s]
  Vec2 g1 = Vec2::Zero(), g2 = Vec2::Zero();  ///< zonotope generators [m/s]
  double radius = 0.0;         ///< [m/s], >= 0
};
/// The disc |v_rel| <= v_rel_max.
CaptureSet captureDisc(double v_rel_max);
/// The capture window of a problem as the NLP states it (planner/collocation.hpp): with a docking
/// axis the rectangle v_n in [capture_speed_min, capture_speed_max], |v_t| <= max_tangential_speed;
/// without, the disc |v_rel| <= capture_speed_max (the lower speed is dropped: a relaxation).
CaptureSet dockingCaptureSet(const DockingProblem& problem);

/// The contact-aware bound (file comment, "Terminal rates"): T_lo >= the distance bound
/// certifiedTimeLowerBound(..., terminal_rate = max_rate, options) (stage 1, computed first with the
/// same options, so never below it), raised by the terminal-rate / capture-velocity branch and
/// bound in the rest of the budget. Sound for any trajectory from rest at q_start within the rate
/// and acceleration limits that arrives in G with v_rel in `capture`. Not for rest-to-rest (use
/// certifiedTimeLowerBound with terminal_rate 0). Throws like certifiedTimeLowerBound() and on a
/// non-finite capture set or a negative radius.
TimeLowerBound certifiedTimeLowerBoundWithContact(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                                  double max_rate, double max_accel, const CaptureSet& capture,
                                                  const ChebyshevBoundOptions& options = {});
/// The same with the disc |v_rel| <= v_rel_max.
TimeLowerBound certifiedTimeLowerBoundWithContact(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                                  double max_rate, double max_accel, double v_rel_max,
                                                  const ChebyshevBoundOptions& options = {});

/// Diagnostics and tests of the contact bound. relaxedArrivalTime: the smallest t (bisection to
/// 1e-10 relative; +inf beyond t_cap) at which the goal posture `posture` passes the relaxation's
/// point test (rates in the per-joint intervals with J_v qd - v_T in `capture`); an upper bound of
/// T_relax when posture is in G. contactBoxBound: the PROVEN bound of the link-angle box
/// [phi_lo, phi_hi] (phi_i = sum_{j>=i} c_j q_j) of the contact search with drop threshold t_cap:
/// no arrival before it from any goal posture in the box; +inf when the box is excluded (no goal
/// posture) or its bound reaches t_cap. Static target, or a moving one with arrivals in
/// [t_min, t_max]. Both throw like certifiedTimeLowerBoundWithContact() and on size mismatches.
double relaxedArrivalTime(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                          double max_accel, const CaptureSet& capture, const VecX& posture, double t_cap = 1e3);
double contactBoxBound(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                       double max_accel, const CaptureSet& capture, const VecX& phi_lo, const VecX& phi_hi, double t_cap);

}  // namespace symdock
