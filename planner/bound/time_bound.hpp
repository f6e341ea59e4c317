// symdock — the certified lower bound on the docking time T as its own planner stage (docs/physics.md
// §11, certified time lower bound): plan() calls it once, for the time objective only; the
// trajectory optimiser knows nothing of it. It takes a DockingProblem, chooses the method and
// reports a status and a scope; the branch-and-bound computation it calls for a goal manifold is
// goalSetTimeBound / goalSetTimeBoundWithContact (planner/bound/lower_bound.hpp).
//
// What it bounds. Every trajectory of the NLP of planner/collocation.hpp (from rest at q_start, each
// joint a double integrator with |qdot| <= max_rate and |qddot| <= max_accel, arriving at T in the
// goal set with v_rel in the capture window) has T >= value. The capture window is the TARGET's own
// (target.capture_speed), i.e. the user's: a plan optimised in a narrower planned window
// (plan.hpp) is bounded by it as well, and the gap then includes the margin's cost.
//   - terminal_posture given: the goal set is that posture (tests with closed forms);
//   - N <= 2 and a static target: every inverse-kinematics branch inside the joint limits (a finite
//     set), each joint's terminal rate bounded through J_v(g)^{-1} by |v_T| + v_rel,max
//     (v_rel,max = hypot(v_max, v_t,max) with a docking axis, v_max without); exact over that set;
//   - otherwise (N > 2, or a moving target): the branch-and-bound proof over the whole goal manifold
//     (goalSetTimeBoundWithContact, or with terminal_rest the distance bound with terminal rate 0),
//     within a budget of BOXES, not wall time, so the value is the same on any machine.
// The value is a proof in every status; `status` says how tight it is meant to be:
//   certified        the finite goal set was enumerated, or the proof met its relative gap;
//   budget_exhausted the box budget ran out first: still a valid, looser bound;
//   no_goal_posture  the goal set is empty (value = +infinity).
// The limits hold in continuous time (lower_bound.hpp), as they do for the Hermite-Simpson
// transcription, whose rate rows bound |qdot| between the nodes; a trapezoidal NLP (rate linear
// between the nodes) is bounded the same way.
#pragma once

#include "kinematics/types.hpp"
#include "planner/bound/lower_bound.hpp"
#include "problems/problem.hpp"

#include <cstddef>
#include <limits>
#include <optional>
#include <string>

namespace symdock {

struct DockingTimeBoundOptions {
  std::optional<VecX> terminal_posture;  ///< the goal set is this posture (size N)
  bool terminal_rest = false;            ///< qdot(T) = 0 instead of the capture window
  /// Budgets of the branch-and-bound proof (max_boxes, max_contact_boxes; wall clock off by default).
  ChebyshevBoundOptions search;
};

/// The plan stage's result (PlanResult::bound).
struct DockingTimeBound {
  enum class Status { Certified, BudgetExhausted, NoGoalPosture };
  Status status = Status::NoGoalPosture;
  double value = 0.0;       ///< proven lower bound on T [s] (+inf: no goal posture)
  std::string scope;        ///< which goal set and method, with the proof's gap
  double time = 0.0;        ///< wall clock of the stage [s] (reporting only)
  std::size_t boxes = 0;    ///< boxes of the branch-and-bound proof (0 for the enumerated cases)
  /// The branch-and-bound proof's best witness of the relaxation: a goal posture (inside the joint
  /// limits, end A on the target, not checked for collisions or singularity) and the time the
  /// relaxation needs to reach it (>= value). Empty / +inf for the enumerated cases and when the
  /// proof found none.
  VecX witness;
  double witness_time = std::numeric_limits<double>::infinity();
};

/// "certified", "budget_exhausted", "no_goal_posture".
const char* toString(DockingTimeBound::Status s);

/// Whether dockingTimeBound runs the branch-and-bound proof (N > 2 or a moving target, and no
/// terminal posture), rather than a closed form over a finite goal set (microseconds).
bool boundNeedsProof(const DockingProblem& problem, const DockingTimeBoundOptions& options = {});

/// The stage (see above). q_start: the symmetric start posture (size N). Throws
/// std::invalid_argument on size mismatches and like the lower_bound.hpp functions.
DockingTimeBound dockingTimeBound(const DockingProblem& problem, const VecX& q_start,
                                  const DockingTimeBoundOptions& options = {});

}  // namespace symdock
