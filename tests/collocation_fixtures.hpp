// Shared fixtures of the collocation tests (test_collocation.cpp, test_collocation_hessian.cpp):
// shipped problems, their start and goal postures, warm starts and random evaluation points.
#pragma once

#include "kinematics/chain.hpp"
#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/collocation.hpp"
#include "planner/trajectory.hpp"
#include "problems/problem.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace symdock::testing_fixtures {

inline std::string problemPath(const std::string& name) { return std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml"; }

inline VecX startPosture(const DockingProblem& p) {
  const SymmetricModel model = makeSymmetricModel(p.chain);
  VecX q(model.N);
  symmetricJoints(model.n_links, p.initial.joints, q);
  return q;
}

/// A goal posture inside the joint limits (the IK branch closest to the start in joint space, with
/// the docking axis as end angle when given) and the straight-line warm start to it.
inline VecX goalPosture(const DockingProblem& p) {
  const SymmetricModel model = makeSymmetricModel(p.chain);
  const VecX q0 = startPosture(p);
  IkOptions ik;
  ik.lower = VecX::Constant(model.N, p.joints.limit_min);
  ik.upper = VecX::Constant(model.N, p.joints.limit_max);
  ik.seed = q0;
  if (p.target.docking_axis) ik.end_angle = *p.target.docking_axis;
  const std::vector<VecX> goals = inverseKinematicsBranches(model, p.target.position, ik);
  if (goals.empty()) throw std::runtime_error("no IK goal for " + p.name);
  const VecX* best = &goals.front();
  for (const VecX& g : goals) {
    if ((g - q0).lpNorm<Eigen::Infinity>() < (*best - q0).lpNorm<Eigen::Infinity>()) best = &g;
  }
  return *best;
}

inline Trajectory warmStart(const DockingProblem& p, const std::vector<VecX>& path, int nodes) {
  const int N = static_cast<int>(path.front().size());
  const PathProfile prof(path, VecX::Constant(N, p.joints.max_rate), VecX::Constant(N, p.joints.max_accel));
  return prof.sample(nodes);
}

inline Trajectory straightWarmStart(const DockingProblem& p, int nodes) {
  return warmStart(p, {startPosture(p), goalPosture(p)}, nodes);
}

/// A random point: each variable uniformly inside its bounds (fixed variables perturbed too, by
/// up to 0.1: the Jacobian must be right everywhere, not only on the feasible set).
inline VecX randomPoint(const CollocationProblem& nlp, std::mt19937_64& rng) {
  VecX lo(nlp.numVariables()), hi(nlp.numVariables());
  nlp.variableBounds(lo, hi);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  VecX x(nlp.numVariables());
  for (int i = 0; i < x.size(); ++i) {
    const double a = lo(i) == hi(i) ? lo(i) - 0.1 : std::max(lo(i), -3.0);
    const double b = lo(i) == hi(i) ? hi(i) + 0.1 : std::min(hi(i), 3.0);
    x(i) = a + (b - a) * U(rng);
  }
  // Keep T away from its lower bound so that h = T/(K-1) is representative.
  x(0) = 2.0 + 8.0 * U(rng);
  return x;
}

}  // namespace symdock::testing_fixtures
