// symdock — the certified lower bound on T as a planner stage. See time_bound.hpp.
#include "planner/bound/time_bound.hpp"

#include "kinematics/inverse_kinematics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/trajectory.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace symdock {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// min over the postures g of max over joints of minimumJointTime(|g_j - q0_j|, v, a, V_j(g)) with
/// V_j(g) the terminal-rate bound of time_bound.hpp (0 for rest-to-rest; through J_v(g)^{-1} by the
/// largest end A speed for N <= 2 when J_v(g) is invertible; max_rate otherwise).
double enumeratedBound(const DockingProblem& problem, const SymmetricModel& model, const VecX& q0,
                       const std::vector<VecX>& goals, bool terminal_rest) {
  const JointSpec& js = problem.joints;
  const TargetSpec& tg = problem.target;
  const double vrel_max = tg.docking_axis ? std::hypot(tg.capture_speed_max, tg.max_tangential_speed) : tg.capture_speed_max;
  const double vA_max = tg.velocity.norm() + vrel_max;
  const int N = model.N;
  SymmetricData data(model);
  double best = kInf;
  for (const VecX& g : goals) {
    VecX vf = VecX::Constant(N, terminal_rest ? 0.0 : js.max_rate);
    if (!terminal_rest && N <= 2) {
      computeJacobian(model, data, g);
      if (N == 1) {
        const double nJ = data.J_v.col(0).norm();
        if (nJ > 0.0) vf(0) = std::min(vf(0), vA_max / nJ);
      } else {
        const Mat2 J = data.J_v;
        const double det = squareJacobianDeterminant(data);
        if (std::abs(det) > 1e-12) {  // rows of J^{-1} = [J11 -J01; -J10 J00] / det
          vf(0) = std::min(vf(0), std::hypot(J(1, 1), J(0, 1)) / std::abs(det) * vA_max);
          vf(1) = std::min(vf(1), std::hypot(J(1, 0), J(0, 0)) / std::abs(det) * vA_max);
        }
      }
    }
    double worst = 0.0;
    for (int j = 0; j < N; ++j) {
      worst = std::max(worst, minimumJointTime(std::abs(g(j) - q0(j)), js.max_rate, js.max_accel, vf(j)));
    }
    best = std::min(best, worst);
  }
  return best;
}
}  // namespace

const char* toString(DockingTimeBound::Status s) {
  switch (s) {
    case DockingTimeBound::Status::Certified: return "certified";
    case DockingTimeBound::Status::BudgetExhausted: return "budget_exhausted";
    case DockingTimeBound::Status::NoGoalPosture: return "no_goal_posture";
  }
  return "unknown";
}

bool boundNeedsProof(const DockingProblem& problem, const DockingTimeBoundOptions& options) {
  return !options.terminal_posture && (halfCount(problem.chain.numLinks()) > 2 || problem.target.velocity.norm() != 0.0);
}

DockingTimeBound dockingTimeBound(const DockingProblem& problem, const VecX& q_start, const DockingTimeBoundOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const int N = model.N;
  checkSize("dockingTimeBound: q_start", q_start.size(), N);
  if (options.terminal_posture) checkSize("dockingTimeBound: terminal_posture", options.terminal_posture->size(), N);
  const TargetSpec& tg = problem.target;
  const JointSpec& js = problem.joints;
  DockingTimeBound r;
  auto finish = [&](double value, DockingTimeBound::Status status, std::string scope) {
    r.value = value;
    r.status = std::isfinite(value) ? status : DockingTimeBound::Status::NoGoalPosture;
    r.scope = std::move(scope);
    r.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (options.terminal_posture) {
    return finish(enumeratedBound(problem, model, q_start, {*options.terminal_posture}, options.terminal_rest),
                  DockingTimeBound::Status::Certified, "the terminal posture");
  }
  if (!boundNeedsProof(problem, options)) {
    IkOptions ik;
    ik.lower = VecX::Constant(N, js.limit_min);
    ik.upper = VecX::Constant(N, js.limit_max);
    ik.seed = q_start;
    const std::vector<VecX> goals = inverseKinematicsBranches(model, tg.position, ik);
    return finish(enumeratedBound(problem, model, q_start, goals, options.terminal_rest), DockingTimeBound::Status::Certified,
                  goals.empty() ? "no goal posture inside the joint limits" : "every IK branch inside the joint limits");
  }
  // N > 2 (or a moving target): the goal set is a manifold; the branch-and-bound proof over all of
  // it (lower_bound.hpp): the Chebyshev distance, raised by the coupling of terminal posture and
  // rates through the capture window (rest-to-rest: every terminal rate 0).
  const GoalSet goal = dockingGoalSet(problem);
  const GoalSetTimeBound tb =
      options.terminal_rest
          ? goalSetTimeBound(model, q_start, goal, js.max_rate, js.max_accel, 0.0, options.search)
          : goalSetTimeBoundWithContact(model, q_start, goal, js.max_rate, js.max_accel, dockingCaptureSet(problem),
                                        options.search);
  r.boxes = tb.distance.boxes + tb.contact_boxes + tb.trial_boxes;
  if (tb.contact && tb.witness.size() == N && std::isfinite(tb.upper)) {
    r.witness = tb.witness;
    r.witness_time = tb.upper;
  }
  if (tb.distance.empty) return finish(kInf, DockingTimeBound::Status::NoGoalPosture, "no goal posture inside the joint limits");
  const double rel = tb.contact ? 1.0 - tb.time / tb.upper : 1.0 - tb.distance.lower / tb.distance.upper;
  char gap[96];
  std::snprintf(gap, sizeof gap, "%s gap %.2g %%", tb.contact ? "relaxation" : "distance", 100.0 * rel);
  return finish(tb.time, tb.certified ? DockingTimeBound::Status::Certified : DockingTimeBound::Status::BudgetExhausted,
                std::string("every goal posture inside the joint limits, by a branch-and-bound proof, ") +
                    (tb.certified ? gap : "proof budget exhausted"));
}

}  // namespace symdock
