// symdock — validity of configurations and certified straight joint motions, the collision checker
// of the sampling stage (planner/sampling.hpp; docs/physics.md §9 configuration space and geometry).
//
// Configuration space: q in R^N (the symmetric joint vector; for an even chain the last coordinate
// is q_N itself, not phi_N), a box of the problem's joint limits. Geometry: planner/collision.hpp.
//
// A configuration is VALID when (1) it lies inside the joint limits and (2) every clearance pair is
// >= the required clearance (problem.planning.clearance), self pairs included. Singular postures of
// J_v are NOT invalid (docs/physics.md §9): the singular set (det(J_v J_v^T) = 0, §6) is a
// hypersurface of joint space, so any margin around it cuts joint space into disjoint regions, and
// for many targets the only inverse-kinematics branch inside the joint limits lies across it. A
// joint trajectory through a singular posture is feasible; end A's velocity loses one direction for
// an instant, which only the tracker's feedback has to survive (validation.hpp, damped feedback).
// Goal postures do keep a margin from it (planner/goal_postures.hpp).
//
// Continuous motion certification (StructureChecker::checkMotion). For the straight joint motion
// q -> q + dq, every point of the structure moves at most Lambda(dq) = sum_j lever_arm_j |dq_j|
// (collision.hpp, "Motion bound"), so an obstacle clearance drops by at most Lambda and a self
// clearance by at most 2 Lambda. Hence a valid q certifies every q' with Lambda(q' - q) <= r(q), the
// certified radius
//   r(q) = min(c_obs(q) - c_req, (c_self(q) - c_req) / 2)
// (r < 0: q is invalid). A segment [a, b] of the motion is certified when r(a) + r(b) >= Lambda(q_b -
// q_a) (the two balls cover it); otherwise it is bisected (left half first) until every piece is
// certified, a midpoint is invalid, or a piece is shorter than kMinCertifiedStep (then it is rejected:
// conservative). Joint limits hold along a straight segment between two points inside the box.
// A motion of a long chain can take thousands of bisections: with a Deadline (setDeadline), a
// motion check that finds it expired rejects the motion at once, so a sampling stage whose budget
// ended or whose stop was requested ends within one clearance evaluation (its result is then not
// used: planner/sampling.hpp SamplingOptions::deadline).
#pragma once

#include "kinematics/types.hpp"
#include "planner/collision.hpp"
#include "problems/deadline.hpp"
#include "problems/problem.hpp"

#include <memory>
#include <string>

namespace symdock {

/// Shortest motion piece [m of Lambda] the certifier bisects to before rejecting the motion.
inline constexpr double kMinCertifiedStep = 1e-9;

/// Validity of configurations and certified straight motions (file comment). Holds a
/// CollisionData: one checker per thread. No allocation in isValid(), certifiedRadius(), checkMotion().
class StructureChecker {
 public:
  /// Joint limits from problem.joints, clearance from problem.planning.clearance.
  explicit StructureChecker(const DockingProblem& problem);
  StructureChecker(std::shared_ptr<const CollisionModel> collision, VecX lower, VecX upper);

  int dimension() const { return collision_->model.N; }
  const CollisionModel& collision() const { return *collision_; }
  const VecX& lower() const { return lower_; }
  const VecX& upper() const { return upper_; }

  bool withinLimits(const RefVecConst& q) const;
  /// Smallest singular value of J_v at q [m/rad] (not part of validity; used for goal postures).
  double sigmaMin(const RefVecConst& q) const;
  /// r(q) of the file comment [m]; -infinity outside the joint limits; < 0 iff q is invalid.
  double certifiedRadius(const RefVecConst& q) const;
  bool isValid(const RefVecConst& q) const { return certifiedRadius(q) >= 0.0; }
  /// Certifies the straight motion q1 -> q2 (both ends included). On failure, *last_valid (if given)
  /// receives the fraction in [0, 1) up to which the motion is certified (0 when q1 is invalid).
  bool checkMotion(const RefVecConst& q1, const RefVecConst& q2, double* last_valid = nullptr) const;
  /// Motion checks reject every motion once `deadline` has expired (file comment); nullptr: never.
  /// The Deadline must outlive the checks.
  void setDeadline(const Deadline* deadline) { deadline_ = deadline && deadline->watched() ? deadline : nullptr; }
  /// "" when valid, otherwise e.g. "joint 2 outside its limits", "clearance -0.01 m < 0.02 m (link 3
  /// vs obstacle 1)". Allocates.
  std::string whyInvalid(const RefVecConst& q) const;

 private:
  std::shared_ptr<const CollisionModel> collision_;
  VecX lower_, upper_;
  mutable CollisionData data_;
  mutable VecX scratch_;
  const Deadline* deadline_ = nullptr;
};

}  // namespace symdock
