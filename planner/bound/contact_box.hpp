// symdock — the velocity evaluator of the contact search (planner/bound/lower_bound.hpp;
// docs/physics.md §11.5 the contact search, §9 the capture window): on a link-angle box
// (planner/bound/link_box.hpp) and an arrival time t, the interval certificate (a) and the centred
// second-order certificate (b) that no goal posture in the box can be reached by t with
// J_v qd - v_T in the capture set, from the per-joint reachable rate intervals
// (planner/bound/reachable_set.hpp); the box bound (bisection on t); and the exact point test of one
// posture (the witness side, plain floating point). Internal to the bound (not installed).
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "planner/bound/link_box.hpp"
#include "planner/bound/lower_bound.hpp"

#include <vector>

namespace symdock::lb {

/// A breakpoint direction of zonotopeSeparation() and its sort key.
struct BreakDir {
  double key, x, y;
  int k;      ///< the generator
  int after;  ///< sign of w . g_k just counter-clockwise of this breakpoint (+1 or -1)
};

/// max over unit w of w . y0 - sum_k |w . g_k| (2-D): the signed distance from the origin to the
/// zonotope y0 + sum_k [-1, 1] g_k (positive outside), and the maximiser w_best. Exact up to
/// rounding (F is linear between the breakpoints w . g_k = 0). O(G log G); dirs is scratch.
double zonotopeSeparation(const Vec2& y0, const Vec2* g, int G, Vec2& w_best, std::vector<BreakDir>& dirs);

struct ContactSetup {
  double V = 0.0, A = 0.0;  ///< joint rate and acceleration limits
  Vec2 vT = Vec2::Zero();   ///< target velocity
  CaptureSet cap;           ///< v_rel window
  double t_floor = 0.0;     ///< proven lower bound on T (every box starts from it)
  double t_cap = kInf;      ///< initial drop threshold (no witness yet)
  bool moving = false;
  double t_win_lo = 0.0, t_win_hi = 0.0;  ///< arrival window of the target segment (moving)
};

/// Owns the link-angle box it evaluates (box(): its position tests, joint bounds and centre data).
class ContactBox {
 public:
  /// The goal's position (its target's position at t = 0), joint limits, position and axis
  /// tolerances from `goal`; the target segment mid + [-1, 1] half of the box's position tests.
  ContactBox(const SymmetricModel& model, const VecX& q0, const GoalSet& goal, const Vec2& mid, const Vec2& half,
             const ContactSetup& setup, double relative_gap);

  LinkBox& box() { return box_; }
  const LinkBox& box() const { return box_; }
  const ContactSetup& setup() const { return cs_; }
  /// The drop threshold: boxes whose bound reaches it need no proof (the best witness time).
  double threshold() const { return thr_; }
  void setThreshold(double t) { thr_ = t; }

  /// Dual certificate for direction w (lower_bound.hpp (a)): min over J in the enclosure and qd in
  /// the rate box of w . (J qd), a sum of exact per-joint bilinear minima, exceeds the support of
  /// the capture set v_T + C in direction w. Outward rounding on every term.
  bool certificate(const Vec2& w) const;
  /// Is the posture q (exactly) compatible with arrival at time t: some rates in the per-joint
  /// terminal-rate intervals at its displacements with J_v(q) qd - v_T in the capture set? (Witness
  /// side: plain floating point.) Needs computeJacobian at q in the evaluator's own data first
  /// (pointTime, pointRates).
  bool pointFeasible(const VecX& q, double t);
  /// Terminal rates realising pointFeasible(q, t) (the nearest point of the rate zonotope to the
  /// capture set is not needed: any qd in the box with J qd - v_T in C; here the centred choice
  /// projected by a few alternating steps). Only for reporting.
  VecX pointRates(const VecX& q, double t);
  /// Smallest t (to 1e-10 relative) with pointFeasible(q, t), +inf beyond t_cap. The plain joint
  /// distance bound max_j minimumJointTime(|q_j - q0_j|, V, A, V) is where the search starts.
  /// t_improve: only a time below it is wanted; +inf (one test) when q is infeasible there.
  double pointTime(const VecX& q, double t_cap, double t_improve = kInf);
  /// Witness time of a goal posture q: pointTime for a static target; for a moving target the
  /// arrival time tau at which end A meets the target, if q can arrive by then (else +inf).
  /// t_improve as for pointTime (a result >= t_improve may come back as +inf).
  double witnessTime(const VecX& q, double t_cap, double t_improve = kInf);
  /// The box's joint bounds: the goal's joint box (NOT capped by the posture periods: a period
  /// copy has the same endA and J_v but other displacements, hence other rate intervals) within
  /// reach Dmax of q0, and the displacement bounds of every feasible posture.
  void setReach(double Dmax);
  /// Rate intervals of every joint over the box at time t (after box().test()). False: some joint
  /// cannot get there by t.
  bool rateIntervals(double t);
  /// The centred velocity test (lower_bound.hpp (b)): a PROVEN lower bound of
  ///   min over phi in the box with endA(phi) on the target of
  ///     sum_j min_{v in V_j(d_j(phi), t)} w(phi) . J_j(phi) v - sigma_C(w(phi)),
  /// w(phi) = w + (beta . dphi) perp(w), beta = 0 (k0 < 0) or keeping w(phi) . J_k0(phi) = 0 to first
  /// order. Positive: no arrival by t from the box. Uses the rate intervals at t.
  double smoothMargin(double t, const Vec2& w, int k0);
  /// Velocity test of the box at time t: interval certificate, then the centred one.
  bool velocityExcludes(double t);
  /// How much work evaluate() spends on the bound of a box below the aim: bisect it to 0.25
  /// relative_gap threshold(), one probe a tolerance above the parent's bound, or none (the parent's).
  enum class BoundWork { Bisect, Probe, None };
  /// Lower bound of the loaded box (contracted in place): false when excluded (no goal posture) or
  /// dropped (its bound reaches threshold()); else lb is PROVEN (no arrival before lb from the box)
  /// and split is the link angle to bisect. A box at or above aimTime() gets lb = max(parent, aim)
  /// (it is never expanded); below it, `work` says how far lb is refined, and *coarse (if given)
  /// whether a bisection could still raise it.
  bool evaluate(double parent_lb, double& lb, int& split, BoundWork work = BoundWork::Bisect, bool* coarse = nullptr);
  /// The level the best-first search aims at, (1 - 0.9 relative_gap) threshold(): it finishes when
  /// every open box's bound reaches it (0.9: a margin, so that a witness found late, which lowers
  /// the threshold, does not leave the bound at the edge of the gap).
  double aimTime() const { return (1.0 - 0.9 * relative_gap_) * thr_; }
  /// Moving target: the target segment of the arrival times [t_win_lo, min(t, t_win_hi)] (only
  /// arrivals before the bound being proven matter). No-op for a static target.
  void setWindow(double t);
  /// The proven bound of one link-angle box (testing hook): +inf when excluded, thr when dropped.
  double boxBound(const VecX& lo, const VecX& hi, double thr);

 private:
  LinkBox box_;
  ContactSetup cs_;
  double thr_ = kInf;
  Vec2 goal_position_;         ///< p_T (moving-target witness time)
  VecX goal_lo_, goal_hi_;     ///< the goal's joint limits (may be infinite)
  SymmetricData data_;         ///< the point tests' kinematics
  double relative_gap_;
  Vec2 w_last_ = Vec2(1.0, 0.0);
  std::vector<double> Dlo_, Dhi_;  ///< displacement bounds q - q0 of every feasible posture (setReach)
  std::vector<double> vlo_, vhi_, pvlo_, pvhi_;
  std::vector<Vec2> gens_;
  std::vector<BreakDir> ang_;
  std::vector<double> sP_, sa_, su_, ss_, sg_, sb_, sbeta_, sE1_, sE2_;  ///< the centred test
};

}  // namespace symdock::lb
