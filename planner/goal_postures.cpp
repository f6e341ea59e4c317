#include "planner/goal_postures.hpp"

#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace symdock {

std::vector<VecX> goalConfigurations(const DockingProblem& problem, const StructureChecker& checker,
                                     const VecX& q_start, std::size_t max_states, double goal_singular_margin) {
  return goalConfigurationsAt(problem, checker, q_start, problem.target.position, max_states, goal_singular_margin);
}

std::vector<VecX> goalConfigurationsAt(const DockingProblem& problem, const StructureChecker& checker,
                                       const VecX& q_start, const Vec2& target, std::size_t max_states,
                                       double goal_singular_margin) {
  const SymmetricModel& model = checker.collision().model;
  checkSize("goalConfigurations: q_start", q_start.size(), model.N);
  if (!std::isfinite(goal_singular_margin) || goal_singular_margin < 0.0) {
    throw std::invalid_argument("goalConfigurations: goal_singular_margin must be finite and >= 0, got " +
                                std::to_string(goal_singular_margin));
  }
  const double sigma_goal = goal_singular_margin * model.total_length;
  if (!insideWorkspace(model, target)) return {};
  IkOptions base;
  base.lower = checker.lower();
  base.upper = checker.upper();
  base.rng_seed = 1;
  const auto phi1 = [&](const VecX& q) { return model.c.dot(q); };

  const auto axis = problem.target.docking_axis;
  const double tol = problem.target.axis_tolerance;
  // The IK branches from `ik`'s start (and, with a docking axis, at end angles across its
  // tolerance), filtered by the axis, validity and the singular margin, without duplicates.
  std::vector<VecX> goals;
  const auto collect = [&](const IkOptions& ik) {
    std::vector<VecX> candidates;
    for (const VecX& q : inverseKinematicsBranches(model, target, ik, 16)) {
      if (!axis || std::abs(wrapAngle(phi1(q) - *axis)) <= tol) candidates.push_back(q);
    }
    if (axis) {
      for (double f : {0.0, 0.5, -0.5, 0.9, -0.9}) {
        IkOptions o = ik;
        o.end_angle = *axis + f * tol;
        for (const VecX& q : inverseKinematicsBranches(model, target, o, 16)) {
          if (std::abs(wrapAngle(phi1(q) - *axis)) <= tol) candidates.push_back(q);
        }
      }
    }
    for (const VecX& q : candidates) {
      if (!checker.isValid(q) || checker.sigmaMin(q) < sigma_goal) continue;
      const bool duplicate =
          std::any_of(goals.begin(), goals.end(), [&](const VecX& g) { return (g - q).cwiseAbs().maxCoeff() < 1e-6; });
      if (!duplicate) goals.push_back(q);
    }
  };
  collect(base);
  if (goals.empty()) {
    // Long chains: the default start (0.5 rad per joint) and the random restarts curl the chain
    // into itself (every branch of a 201-link chain self-collides); started from and pulled
    // towards q_start, which is valid, the solution stays close to it.
    IkOptions seeded = base;
    seeded.seed = q_start;
    collect(seeded);
  }
  std::stable_sort(goals.begin(), goals.end(), [&](const VecX& a, const VecX& b) {
    return (a - q_start).norm() < (b - q_start).norm();
  });
  if (goals.size() > max_states) goals.resize(max_states);
  return goals;
}

std::string whyNotGoalConfiguration(const DockingProblem& problem, const StructureChecker& checker, const VecX& q,
                                    double goal_singular_margin) {
  const SymmetricModel& model = checker.collision().model;
  if (q.size() != model.N) return "size " + std::to_string(q.size()) + ", expected " + std::to_string(model.N);
  const double miss = (endA(model, q) - problem.target.position).norm();
  if (!(miss <= 1e-9 * (1.0 + model.total_length))) return "end A is " + std::to_string(miss) + " m from the target";
  if (const auto axis = problem.target.docking_axis) {
    if (!(std::abs(wrapAngle(model.c.dot(q) - *axis)) <= problem.target.axis_tolerance)) {
      return "the end link is outside the docking-axis tolerance";
    }
  }
  if (!checker.isValid(q)) return checker.whyInvalid(q);
  if (checker.sigmaMin(q) < goal_singular_margin * model.total_length) return "too close to a singular posture";
  return {};
}

}  // namespace symdock
