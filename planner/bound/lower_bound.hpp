// symdock — the certified lower bound on the docking time T over the whole goal set, for any number
// of joints N: the branch-and-bound computation behind the plan stage (planner/bound/time_bound.hpp).
// The mathematics, the methods and the soundness argument: docs/physics.md §11 (certified time
// lower bound).
//
// What is bounded: T of every trajectory of the relaxation of the planning NLP (each joint an
// independent double integrator from rest at q_start, |qdot_j| <= max_rate, |qddot_j| <= max_accel,
// arriving in the goal set G: joint box, end A in the target set, docking axis; with contact, also
// v_rel = J_v(q(T)) qdot(T) - v_T in the capture set C). Every NLP trajectory is one, so the bound
// holds for the NLP's T. Why it is sound: goalChebyshevDistance() proves that the cube of radius d_lo
// around q_start holds no goal posture (a box is excluded only by outward-rounded interval tests),
// and a joint needs at least minimumJointTime(d_lo, ...) to move by d_lo; the contact search excludes
// a link-angle box before time t only when no posture in it can have terminal rates in its joints'
// reachable-rate intervals at t with v_rel in C, and reachability at t implies it for every later t
// (so a fixed-time trial that excludes every posture within reach by t proves T >= t).
// The value is a proof whatever the status; `certified` only says the gap target was met. The box
// budgets make every result identical on any machine (the optional max_seconds does not). The
// limits hold in continuous time, as in the transcription (planner/collocation.hpp bounds the
// Hermite-Simpson rate between the knots too, and plan() retimes the rest of Ipopt's relaxation).
// Defined in distance_search.cpp (the distance bound) and contact_search.cpp (the contact bound).
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"
#include "problems/problem.hpp"

#include <atomic>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>

namespace symdock {

/// The goal set G (docs/physics.md §11.1).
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
  /// The default leaves a wide margin over what the shipped problems need (docs/benchmarks.md).
  std::size_t max_boxes = 40'000;
  /// Boxes of the contact search (goalSetTimeBoundWithContact, stage 3; deterministic). The default
  /// leaves a wide margin over what the shipped N = 6 problems need to certify.
  std::size_t max_contact_boxes = 100'000;
  /// The contact search's best-first stage stops when its bound has not left the distance bound
  /// after this many boxes (on small chains it leaves it long before; docs/benchmarks.md).
  std::size_t contact_stall_boxes = 20'000;
  /// Boxes of the fixed-time trials of the contact search (stage 4, over all trials; each trial at
  /// most an eighth of it; deterministic). 0: no trials.
  std::size_t max_trial_boxes = 16'000;
  /// Optional wall-clock limit [s] on top of the box budgets (checked before every bisection; each
  /// distance trial may use half of the time left). It makes the tightness (never the soundness)
  /// of an uncertified result depend on the machine. >= 1e7 (the default): no limit.
  double max_seconds = 1e7;
  /// Optional stop flag (a front end's Ctrl-C, problems/deadline.hpp): once it is true the searches
  /// end as when max_seconds has passed (checked before every bisection). nullptr: none.
  const std::atomic<bool>* stop = nullptr;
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
  std::string message;     ///< what happened (gap, cap hit, unresolved box, ...)
};

/// Bounds d* = min_{g in G} ||g - q_start||_inf (docs/physics.md §11.4): d_lo <= d* <= d_hi. Throws
/// std::invalid_argument on size mismatches, non-finite q_start / target / tolerances, negative
/// tolerances, t_min > t_max (moving target) or invalid options (relative_gap not in (0, 1), absolute_gap < 0, max_boxes = 0,
/// max_seconds <= 0). Allocates O(N) once per call and the box pool (no allocation per box once grown).
ChebyshevBound goalChebyshevDistance(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                     const ChebyshevBoundOptions& options = {});

/// The raw bound over a goal set (goalSetTimeBound, goalSetTimeBoundWithContact) with the proof's
/// diagnostics; the plan stage reports it as a DockingTimeBound (time_bound.hpp).
struct GoalSetTimeBound {
  /// PROVEN lower bound on the arrival time T [s] of any trajectory within the limits from rest at
  /// q_start into G (+inf: G empty, or T_lo > t_max for a moving target).
  double time = 0.0;
  /// distance.certified of the last distance bound; with contact: the contact search met its gap
  /// (time >= (1 - relative_gap) upper).
  bool certified = false;
  ChebyshevBound distance;  ///< the last distance bound (arrival window [t_lo, t_max])
  int iterations = 0;       ///< distance bounds computed (1 for a static target)
  std::string message;
  // goalSetTimeBoundWithContact() only:
  bool contact = false;         ///< the contact search ran (time >= distance_time)
  double distance_time = 0.0;   ///< the distance-only bound (terminal rate max_rate)
  double upper = std::numeric_limits<double>::infinity();  ///< best witness time of the relaxation [s]
  VecX witness;                 ///< its goal posture (empty: none)
  VecX witness_rates;           ///< terminal rates near it (reporting only: projected onto a disc enclosing C)
  std::size_t contact_boxes = 0;  ///< boxes of the contact search (best-first stage)
  std::size_t trial_boxes = 0;    ///< boxes of its fixed-time trials
};

/// The distance bound T_lo = minimumJointTime(d_lo, max_rate, max_accel, terminal_rate)
/// (docs/physics.md §11.4), iterated over the arrival window for a moving target (goal.t_min is the
/// first window start, goal.t_max its end: the window is re-started at T_lo until it stops growing).
/// terminal_rate bounds |qdot_j(T)| (max_rate when nothing better is known; 0 for rest-to-rest).
/// Throws like goalChebyshevDistance() and minimumJointTime().
GoalSetTimeBound goalSetTimeBound(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                                  double max_accel, double terminal_rate, const ChebyshevBoundOptions& options = {});

/// x_max(v, t): the largest displacement a double integrator (|qdot| <= max_rate, |qddot| <=
/// max_accel) starting at rest reaches at time t with final rate v (docs/physics.md §11.2);
/// requires |v| <= min(max_rate, max_accel t). Plain floating point.
double doubleIntegratorMaxDisplacement(double v, double t, double max_rate, double max_accel);

/// The terminal rates v with (D, v) in the reachable set R(t) for some displacement D in
/// [D_lo, D_hi] (docs/physics.md §11.2): the interval [v_lo, v_hi] (outward-rounded: by ~1e-15
/// relative, up to ~sqrt(eps) ~ 1e-7 near the reach limit x_max(m), where the ends have a
/// square-root branch point); false when it is (proven) empty.
bool doubleIntegratorTerminalRates(double D_lo, double D_hi, double t, double max_rate, double max_accel, double& v_lo,
                                   double& v_hi);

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

/// The contact bound (docs/physics.md §11.5): T_lo >= the distance bound goalSetTimeBound(...,
/// terminal_rate = max_rate, options) (stage 1, computed first with the same options, so never
/// below it), raised by a witness of the relaxation (stage 2), the best-first branch and bound
/// over terminal postures and rates (stage 3) in its own box budget, and, when stage 3 did not
/// certify, fixed-time trials (stage 4: each proves that no arrival by t exists, by a depth-first
/// branch and bound over the postures within reach by t) in theirs. Sound for any trajectory from
/// rest at q_start within the rate and acceleration limits that arrives in G with v_rel in
/// `capture`. Not for rest-to-rest (use goalSetTimeBound with terminal_rate 0). Throws like
/// goalSetTimeBound() and on a non-finite capture set or a negative radius.
GoalSetTimeBound goalSetTimeBoundWithContact(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                             double max_rate, double max_accel, const CaptureSet& capture,
                                             const ChebyshevBoundOptions& options = {});
/// The same with the disc |v_rel| <= v_rel_max.
GoalSetTimeBound goalSetTimeBoundWithContact(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal,
                                             double max_rate, double max_accel, double v_rel_max,
                                             const ChebyshevBoundOptions& options = {});

/// Diagnostics and tests of the contact bound. relaxedArrivalTime: the smallest t (bisection to
/// 1e-10 relative; +inf beyond t_cap) at which the goal posture `posture` passes the relaxation's
/// point test (rates in the per-joint intervals with J_v qd - v_T in `capture`); an upper bound of
/// T_relax when posture is in G. contactBoxBound: the PROVEN bound of the link-angle box
/// [phi_lo, phi_hi] (phi_i = sum_{j>=i} c_j q_j) of the contact search with drop threshold t_cap:
/// no arrival before it from any goal posture in the box; +inf when the box is excluded (no goal
/// posture) or its bound reaches t_cap. Static target, or a moving one with arrivals in
/// [t_min, t_max]. Both throw like goalSetTimeBoundWithContact() and on size mismatches.
double relaxedArrivalTime(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                          double max_accel, const CaptureSet& capture, const VecX& posture, double t_cap = 1e3);
double contactBoxBound(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, double max_rate,
                       double max_accel, const CaptureSet& capture, const VecX& phi_lo, const VecX& phi_hi, double t_cap);

}  // namespace symdock
