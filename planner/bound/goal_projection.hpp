// symdock — the witness side of the certified lower bound (planner/bound/lower_bound.hpp;
// docs/physics.md §11.4): goal postures found by a projected Gauss-Newton projection onto the goal
// set G, and the local descent of their Chebyshev distance. Plain floating point: a posture found
// here only ever lowers an upper bound. Also the joint box of G with its infinite sides capped.
// Internal to the bound (not installed).
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"
#include "planner/bound/link_box.hpp"
#include "planner/bound/lower_bound.hpp"

#include <vector>

namespace symdock::lb {

inline bool allFinite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

/// The joint box of G with the infinite sides capped by the posture periods P_j = 2 pi / c_j
/// (lower_bound.hpp): lo, hi. Returns the first joint with an empty range, or -1.
int cappedJointBox(const SymmetricModel& model, const VecX& q_start, const GoalSet& goal, VecX& lo, VecX& hi);

/// Projections onto G ∩ [bounds] for a joint box (the capped box of G) and a target (GoalTarget,
/// passed per call: the contact search moves its segment with the arrival window).
class GoalProjector {
 public:
  GoalProjector(const SymmetricModel& model, const VecX& q0, const VecX& box_lo, const VecX& box_hi);

  /// ||q - q0||_inf.
  double distance(const VecX& q) const { return (q - q0_).cwiseAbs().maxCoeff(); }
  /// The bounds of the next projections: C(d) ∩ box, C(d) = { q : ||q - q0||_inf <= d } (d = +inf:
  /// the box).
  void restrictToCube(double d);
  /// Is q (inside the box) a goal posture within the witness tolerance (1e-12 max(1, l))?
  bool isGoal(const VecX& q, const GoalTarget& target);
  /// Projected Gauss-Newton from x onto G ∩ bounds (x is clamped first). True: x is a goal posture
  /// inside the bounds. Unknowns: q and, for a target segment, its parameter tau in [-1, 1]; rows:
  /// end A (2), and phi_1 while the axis is violated. Minimum-norm steps; a variable at a bound
  /// whose step points outwards is frozen (active set).
  bool project(VecX& x, int max_iterations, const GoalTarget& target);
  /// Local descent of ||g - q0||_inf over G by re-projection into shrinking cubes, down to cubes
  /// shrinking by 0.25 relative_gap.
  void descend(VecX& g, double& f, double relative_gap, const GoalTarget& target);
  int projections() const { return projections_; }  ///< project() calls so far

 private:
  const SymmetricModel& model_;
  VecX q0_, box_lo_, box_hi_;
  double scale_ = 0.0;     ///< the chain's magnitude (LinkBox::scale): weight of the axis row
  double feas_tol_ = 0.0;  ///< the witness tolerance [m]
  SymmetricData data_;
  VecX x_, step_, pb_lo_, pb_hi_;
  std::vector<char> frozen_;
  int projections_ = 0;
};

}  // namespace symdock::lb
